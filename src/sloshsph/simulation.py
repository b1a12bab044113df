"""The time loop: it orchestrates cadences — steps, probe and force samples, snapshots,
blow-up checks, checkpoints, progress — and nothing else.

:func:`simulate` builds the parts of a case (:func:`build_parts`: engine, integrator and its
state, probes, forces, leak counter), makes sure every kernel is loaded from Numba's cache
(:func:`ready`), restores a checkpoint when resuming, and steps to the end time.  It returns a
:class:`Simulation`: the parts in their final state, the histories and the status.  Writing
the output folder from it is the outputs' business (:mod:`sloshsph.api`); during the run the
loop writes only checkpoints and, through the ``snapshots`` writer it is given, snapshots.

A snapshot writer is anything with ``write(t, particles, kinematics, pivot)``, ``flush()``,
``close()`` and a ``count`` of snapshots written (:class:`sloshsph.io.SnapshotWriter`).
"""

from __future__ import annotations

import gc
import json
import math
import signal
import time
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import NamedTuple

import numpy as np
from numba import njit, prange

from . import __version__, kernel_cache
from .checkpoint import config_digest, latest_checkpoint, write_checkpoint
from .config import case_to_toml
from .engine import Engine, Rates
from .errors import CheckpointError, RunFailed
from .frames import tank_frame_point
from .integrators import INTEGRATORS, IntegratorOptions, state_fields
from .probes import ForceSet, ProbeSet
from .setup import Case
from .state import FLUID, Particles


MOTION_COLUMNS = ("x", "y", "theta", "vx", "vy", "omega")  # motion.csv: m, m, deg, m/s, m/s, deg/s
# 3D: m, deg (roll, pitch, yaw), m/s, deg/s (ω in the laboratory frame)
MOTION_COLUMNS_3D = ("x", "y", "z", "roll", "pitch", "yaw", "vx", "vy", "vz", "wx", "wy", "wz")


def motion_columns(dim: int) -> tuple[str, ...]:
    """The columns of motion.csv in ``dim`` dimensions."""
    return MOTION_COLUMNS if dim == 2 else MOTION_COLUMNS_3D


class LeakCounter:
    """Counts fluid particles that went through a wall, apart from those spilled over a rim.

    A particle has leaked when it lies outside the tank grown by the distance of the first
    wall layer (it passed the wall particles themselves).  In an open tank, particles seen
    above the rim are marked as spilled: they may land outside without having leaked.
    """

    def __init__(self, engine: Engine):
        self.engine = engine
        self.rim = float(engine.tank.upper[-1]) if not engine.tank.roof else np.inf
        self.spilled = np.zeros(engine.particles.n, bool)  # indexed by original particle id

    def update(self) -> None:
        e = self.engine
        if not np.isfinite(self.rim):
            return
        s = e.particles
        if s.dim == 3:  # 3D: the fluid's tank-frame heights, with NumPy
            fluid = np.nonzero(s.kind == FLUID)[0]
            above = fluid[e.to_tank_frame(s.x[fluid])[:, 2] > self.rim]
            self.spilled[s.pid[above]] = True
            return
        mark_above(s.x, s.kind, s.pid, self.rim, *e.frame(), self.spilled)

    def _outside(self) -> tuple[np.ndarray, np.ndarray]:
        """(indices of fluid particles outside the tank grown by the first wall layer, whether
        each was seen above the rim)."""
        e = self.engine
        s = e.particles
        grow = e.params.walls.first_offset
        if s.dim == 3:
            fluid = np.nonzero(s.kind == FLUID)[0]
            outside = fluid[~e.tank.contains(e.to_tank_frame(s.x[fluid]), margin=-grow)]
            return outside, self.spilled[s.pid[outside]]
        mask = e.tank.fluid_outside(s.x, s.kind, grow, e.frame())
        outside = np.nonzero(mask)[0]
        return outside, self.spilled[s.pid[outside]]

    def counts(self) -> tuple[int, int]:
        """(leaked, spilled) fluid particles now outside the tank."""
        outside, spilled = self._outside()
        return int(np.count_nonzero(~spilled)), int(np.count_nonzero(spilled))

    def leaked(self) -> tuple[int, str]:
        """(count, "particle ID at (x, y) m" of the first) of the fluid particles that leaked."""
        outside, spilled = self._outside()
        leaked = outside[~spilled]
        if not leaked.size:
            return 0, ""
        s = self.engine.particles
        k = leaked[0]
        return int(leaked.size), f"particle {int(s.pid[k])} at ({_point(s.x[k])}) m"


def _point(x) -> str:
    return ", ".join(f"{v:.4g}" for v in x)


@njit(cache=True, parallel=True)
def mark_above(x, kind, pid, rim, moves, px, py, dx, dy, theta, spilled):
    """spilled[pid] = True for the fluid particles above the rim height (tank frame; the tank
    at rest when not ``moves``)."""
    c = math.cos(theta)
    s = math.sin(theta)
    for i in prange(x.shape[0]):
        if kind[i] != FLUID:
            continue
        y = tank_frame_point(x[i, 0], x[i, 1], px, py, dx, dy, c, s)[1] if moves else x[i, 1]
        if y > rim:
            spilled[pid[i]] = True


# --------------------------------------------------------------------------------------------
# the parts of a run and their kernels
# --------------------------------------------------------------------------------------------
class Parts(NamedTuple):
    """The engine and what the time loop steps and samples."""

    engine: Engine
    integrator: object
    state: object  # the integrator's state
    probes: ProbeSet
    forces: ForceSet | None
    leaks: LeakCounter


def build_parts(case: Case) -> Parts:
    """The parts of a case in their initial state (kernels not yet loaded)."""
    engine = Engine(case)
    d = case.derived
    integrator = INTEGRATORS[case.time.integrator](
        IntegratorOptions(evolve_walls=d.treatment.evolves_density, density_floor=d.rho0,
                          variable_h=case.sph.variable_h))
    return Parts(engine, integrator, integrator.init(engine.particles), ProbeSet(engine),
                 ForceSet(engine) if case.output.forces else None, LeakCounter(engine))


class _Replay:
    """The engine as an integrator's system that evaluates the rates once and then hands the
    same rates back: the warm-up's steps with Δt = 0 compile every sub-step's kernel with one
    evaluation (as many as a first step of the run makes of its own)."""

    def __init__(self, engine: Engine):
        self.engine = engine
        self.evaluated = False

    def rates(self, t, follow=()):
        if not self.evaluated:
            self.engine.rates(t, follow)
            self.evaluated = True
        return self.engine.last_rates()

    def time_step(self) -> float:
        return self.engine.time_step()

    def last_rates(self):
        return self.engine.last_rates()


def warm_up(parts: Parts) -> Parts:
    """Compile (or load from the cache) every kernel of the time loop without changing the
    particles: two integrator steps with Δt = 0 (every update adds 0), the time step, the
    blow-up and leak checks, the probes and the forces.  Returns the parts with the integrator
    state as before a first step (the warm-up's steps marked it as started; its arrays are
    reused: no second set of them)."""
    engine, integrator = parts.engine, parts.integrator
    replay = _Replay(engine)
    state = parts.state
    for _ in range(2):  # the leap-frog's predictor runs from its second step on
        integrator.step(state, engine.particles, replay, 0.0, dt=0.0)
    engine.time_step()
    engine.check_health()
    parts.probes.sample()
    engine.escaped()
    parts.leaks.counts()
    if np.isfinite(parts.leaks.rim):
        parts.leaks.update()  # the fluid starts inside the tank: marks nothing
    if parts.forces is not None:
        parts.forces.sample()
    return parts._replace(state=state.restarted())


def _loaded_parts(case: Case) -> Parts | None:
    """:func:`build_parts` and :func:`warm_up` with every kernel found in memory or in Numba's
    cache; None (the state freed) where one would have to be compiled."""
    try:
        with kernel_cache.refuse_compiling():  # the set-up's kernels too: this process compiles none
            return warm_up(build_parts(case))
    except kernel_cache.WouldCompile:
        pass
    gc.collect()  # once the traceback is gone, the aborted parts are freed
    return None


def ready(case: Case, console=None) -> tuple[Parts, float]:
    """The parts of a case with every kernel of the time loop loaded, and the seconds that took.

    The time loop runs kernels loaded from Numba's cache, also on the first run, because a process
    that has just compiled the parallel kernels computes differently in the last bits from one
    that loads them, and a sloshing flow amplifies that (the docs' "Design" page, "Kernel cache").
    So where a kernel is not in the cache, a child process (``python -m sloshsph.warm``) compiles
    the same case into the cache and this process loads them; where that fails they are compiled
    here.  :func:`~sloshsph.kernel_cache.compile_lock` lets one process compile into a cache at a
    time, so a study's workers started together compile once.
    """
    start = time.perf_counter()
    parts = _loaded_parts(case)
    if parts is None:
        def waiting():
            if console is not None:
                console.print("waiting for another run compiling into the kernel cache …", highlight=False)

        failure = None
        with kernel_cache.compile_lock(waiting):  # runs started together compile once
            parts = _loaded_parts(case)  # what the other run compiled, if it was these
            if parts is None:
                if console is not None:
                    console.print("compiling the kernels (not in the cache yet; later runs load them) …",
                                  highlight=False)
                failure = kernel_cache.compile_in_child(case_to_toml(case))
                parts = _loaded_parts(case)
        if parts is None:
            if console is not None:
                from rich.markup import escape

                why = failure or f"Numba's cache ({kernel_cache.cache_folder()}) did not keep them"
                console.print(f"[yellow]this run compiles the kernels itself ({escape(why)}); its last bits may "
                              "differ from a run that loads them[/]", highlight=False)
            parts = warm_up(build_parts(case))
    return parts, time.perf_counter() - start


# --------------------------------------------------------------------------------------------
# the loop's own state, checkpoints
# --------------------------------------------------------------------------------------------
@dataclass
class Loop:
    """The time loop's own state (what a checkpoint keeps besides the arrays) and the
    histories it gathers: ``times`` [s], ``rows`` (one probe row per time), ``force_rows``."""

    t: float = 0.0
    steps: int = 0
    next_probe: float = 0.0
    next_snap: float = 0.0
    next_checkpoint: float = math.inf
    dt_min: float = math.inf
    dt_max: float = 0.0
    wall_before: float = 0.0        # wall seconds of the segments before a resume
    compile_seconds: float = 0.0
    dropped: int = 0                # escaped particles removed (output.drop_escaped)
    spilled_out: int = 0            # spilled over the rim and fallen out of the box: removed
    resumed_at: list = field(default_factory=list)
    times: list = field(default_factory=list)
    rows: list = field(default_factory=list)
    force_rows: list = field(default_factory=list)
    motion_rows: list = field(default_factory=list)  # x, y, theta, vx, vy, omega per probe time
    pre: list = field(default_factory=list)  # the last sample before the next probe time: [t, probes, forces, motion]
    last_dt: float = 0.0            # the last step's dt (whether the next step passes a probe time)

    SCALARS = ("t", "steps", "next_probe", "next_snap", "next_checkpoint", "dt_min", "dt_max",
               "wall_before", "compile_seconds", "dropped", "spilled_out", "resumed_at", "last_dt")


def resume_digest(case: Case) -> str:
    """What a checkpoint's configuration must match for ``--resume``: the resolved case
    without its end time (a resumed run may go on longer)."""
    data = case.model_dump()
    data["time"] = {k: v for k, v in data["time"].items() if k != "end"}
    return config_digest(json.dumps(data, sort_keys=True, default=str))


def checkpoint_arrays(parts: Parts, loop: Loop) -> dict[str, np.ndarray]:
    """Every array of a checkpoint, by the field names of the objects that own them."""
    engine = parts.engine
    arrays = {f"particles.{f.name}": getattr(engine.particles, f.name) for f in fields(engine.particles)}
    arrays.update({f"rates.{name}": getattr(engine.rates_now, name) for name in Rates.PER_PARTICLE})
    state_arrays, _ = state_fields(parts.state)
    own = engine.particles.arrays()
    arrays.update({f"integrator.{name}": a for name, a in state_arrays.items() if not any(a is b for b in own)})
    arrays["leaks.spilled"] = parts.leaks.spilled
    arrays["probes.times"] = np.asarray(loop.times, float)
    arrays["probes.rows"] = np.asarray(loop.rows, float).reshape(len(loop.times), len(parts.probes.names))
    if parts.forces is not None:
        arrays["forces.rows"] = np.asarray(loop.force_rows, float).reshape(len(loop.force_rows),
                                                                            len(parts.forces.names))
    columns = motion_columns(engine.params.dim)
    arrays["motion.rows"] = np.asarray(loop.motion_rows, float).reshape(len(loop.motion_rows), len(columns))
    arrays["probes.reading"] = parts.probes.reading
    arrays["probes.pre"] = np.asarray(loop.pre, float)
    arrays.update({f"motion.{name}": a for name, a in engine.motion.state().items()})
    if engine.pairs is not None and engine.pairs.grid is not None:
        arrays["pairs.x_build"] = engine.pairs.state()[1]
    return arrays


def checkpoint_meta(parts: Parts, loop: Loop, wall: float, snapshots: int, digest: str,
                    run_id: str | None = None) -> dict:
    meta = {name: getattr(loop, name) for name in Loop.SCALARS}
    meta = {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in meta.items()}
    meta["wall_before"] = loop.wall_before + wall
    engine = parts.engine
    _, scalars = state_fields(parts.state)
    meta.update(config=digest, run_id=run_id, version=__version__, snapshots=snapshots, n=engine.particles.n,
                steps_since_sort=engine.steps_since_sort, kin_time=engine.kin_time,
                grid_radius=engine.grid.size * engine.grid.reach, grid_cells=list(engine.grid.counts),
                grid_origin=list(engine.grid.origin),
                integrator=parts.integrator.name, integrator_scalars=scalars)
    if engine.pairs is not None and engine.pairs.grid is not None:
        meta["pair_list"] = engine.pairs.state()[0]
    return meta


def restore(parts: Parts, loop: Loop, meta: dict, arrays: dict[str, np.ndarray]) -> Parts:
    """Put a checkpoint's state back (after the warm-up); returns the parts with the restored
    integrator state."""
    engine = parts.engine
    if meta.get("integrator") != parts.integrator.name:
        raise CheckpointError(f"--resume: the checkpoint was written by the {meta.get('integrator')} integrator")
    dim = arrays["particles.x"].shape[1]
    blank = {"ghost": np.zeros((0, dim))}  # fields older checkpoints lack, empty as for the cases that need none
    particles = Particles(**{f.name: np.ascontiguousarray(arrays.get(f"particles.{f.name}", blank.get(f.name)))
                             for f in fields(Particles)})
    rates = Rates(**{name: np.ascontiguousarray(arrays[f"rates.{name}"]) for name in Rates.PER_PARTICLE})
    engine.motion.restore({name: arrays[f"motion.{name}"] for name in engine.motion.state()})
    pair_list = (meta["pair_list"], np.ascontiguousarray(arrays["pairs.x_build"])) \
        if "pair_list" in meta and "pairs.x_build" in arrays else None
    engine.adopt(particles, rates, meta["steps_since_sort"], meta["kin_time"], meta["grid_radius"],
                 meta.get("grid_origin"), meta.get("grid_cells"), pair_list)
    state = parts.integrator.init(particles)
    for name in state.PER_PARTICLE + state.DOF:
        key = f"integrator.{name}"
        if key in arrays:
            setattr(state, name, np.ascontiguousarray(arrays[key]))
    state.relink(particles)
    for key, value in meta["integrator_scalars"].items():
        setattr(state, key, value)
    parts.leaks.spilled = np.array(arrays["leaks.spilled"], bool)
    for name in Loop.SCALARS:
        value = meta.get(name, getattr(loop, name))  # a key older checkpoints lack: its default
        setattr(loop, name, math.inf if value is None and name in ("dt_min", "next_checkpoint") else value)
    loop.times = [float(v) for v in arrays["probes.times"]]
    loop.rows = [list(r) for r in arrays["probes.rows"]]
    loop.force_rows = [list(r) for r in arrays["forces.rows"]] if parts.forces is not None else []
    # a checkpoint of a version before motion.csv has no motion rows: the prescribed motion's are
    # sampled again from its law
    loop.motion_rows = [list(r) for r in arrays["motion.rows"]] if "motion.rows" in arrays else \
        [engine.motion.sample(t) for t in loop.times]
    if "probes.reading" in arrays:
        parts.probes.reading = np.array(arrays["probes.reading"], float)
    loop.pre = [float(v) for v in arrays.get("probes.pre", ())]
    loop.resumed_at = [*loop.resumed_at, loop.t]
    return parts._replace(state=state)


def record_probe_times(loop: Loop, now: list, interval: float, probes: int, forces: int) -> None:
    """Append the probe, force and motion rows of every probe time passed by the last step,
    each at its exact time k·interval, linearly interpolated in time between the sample before
    it (``loop.pre``) and ``now`` (both [t, probes…, forces…, motion…]); the run's first
    sample, at t = 0, is taken as it is."""
    t = now[0]
    current = np.asarray(now[1:], float)
    previous = np.asarray(loop.pre[1:], float) if loop.pre else current
    t0 = loop.pre[0] if loop.pre else t
    while loop.next_probe <= t + 1e-12:
        target = loop.next_probe
        w = 1.0 if t - t0 <= 1e-15 or abs(t - target) <= 1e-12 else (target - t0) / (t - t0)
        row = (previous + w * (current - previous)).tolist()
        loop.times.append(target)
        loop.rows.append(row[:probes])
        if forces:
            loop.force_rows.append(row[probes:probes + forces])
        loop.motion_rows.append(row[probes + forces:])
        loop.next_probe = (round(target / interval) + 1) * interval


class _StopRequest:
    """SIGINT / SIGTERM during a run: finish the step, write a checkpoint and the outputs, stop.
    A second signal interrupts at once (the last checkpoint stays)."""

    def __init__(self):
        self.signum = None
        self.previous = {}

    def __enter__(self):
        for sig in (signal.SIGINT, signal.SIGTERM):
            try:
                self.previous[sig] = signal.signal(sig, self._handler)
            except ValueError:  # not the main thread (a Dask worker): no handler
                pass
        return self

    def _handler(self, signum, frame):
        if self.signum is not None:
            raise KeyboardInterrupt
        self.signum = signum

    def __exit__(self, *exc):
        for sig, handler in self.previous.items():
            signal.signal(sig, handler)
        return False


# --------------------------------------------------------------------------------------------
# the loop
# --------------------------------------------------------------------------------------------
@dataclass
class Simulation:
    """What :func:`simulate` hands to the outputs: the case, its parts in their final state,
    the loop (histories and counters), status ("completed", "failed", "interrupted") and
    error, the wall seconds of this segment, the newest checkpoint written, and whether the
    snapshots of the run before a resume were lost."""

    case: Case
    parts: Parts
    loop: Loop
    status: str
    error: str | None
    wall: float
    checkpoint: Path | None
    snapshots_lost: bool = False


def simulate(case: Case, out: Path | None = None, progress: bool | None = None, console=None,
             resume: bool = False, snapshots=None, on_start=None, governor=None,
             run_id: str | None = None) -> Simulation:
    """Run a case to ``case.time.end``.  ``out``: where checkpoints go (None: none);
    ``resume``: continue from the newest checkpoint in ``out`` (the case must be its own);
    ``snapshots``: a factory ``(keep_first) -> writer`` of the snapshot writer (module
    docstring; None: no snapshots); ``on_start()``: called once the checkpoint to resume from
    is found and checked, before anything is built (the caller writes its folder then);
    ``governor``: a :class:`sloshsph.threads.ThreadGovernor` that adapts the thread count to the
    free cores as the run goes (None: the count stays as it is); ``run_id``: the run's id
    (:mod:`sloshsph.run_folder`), written into each checkpoint; a resume takes only checkpoints
    carrying it (None: any).
    An interrupt (SIGINT/SIGTERM) or a blow-up ends the run with a checkpoint where possible
    and the status says so; nothing is raised for them.  A resumed run may have a later end time
    than the run it continues (the checkpoint's configuration is compared without it): it goes
    on to the new end."""
    digest = resume_digest(case)
    checkpoint = None
    if resume:
        if out is None:
            raise CheckpointError("--resume needs the run's output folder")
        path, meta, arrays = latest_checkpoint(out, run_id)
        if meta.get("config") != digest:
            raise CheckpointError(f"--resume: the checkpoint {path.name} belongs to another configuration "
                                  f"than {out / 'config.toml'}")
        # a completed run's last checkpoint lies up to a step past its end: resuming it only
        # writes the outputs again; an end before the checkpoint would go back in time
        if meta["t"] > case.time.end + (meta.get("dt_max") or 0.0) + 1e-12:
            raise CheckpointError(f"--end-time: {case.time.end:g} s is before the run's checkpoint at t = "
                                  f"{meta['t']:.6g} s; give a later end time")
        checkpoint = (meta, arrays)
    if on_start is not None:
        on_start()
    output = case.output
    show = output.progress if progress is None else progress
    loop = Loop()
    parts, loop.compile_seconds = ready(case, console)
    if governor is not None:
        governor.start()
    if checkpoint is not None:
        parts = restore(parts, loop, *checkpoint)
    elif output.checkpoint_interval > 0:
        loop.next_checkpoint = output.checkpoint_interval
    writer = snapshots(checkpoint[0]["snapshots"] if checkpoint else None) if snapshots is not None else None

    engine, integrator, probes, forces, leaks = parts.engine, parts.integrator, parts.probes, parts.forces, parts.leaks
    state = parts.state
    end = case.time.end
    status, error = "completed", None
    last_checkpoint = None
    bar = Progress(end, engine.particles.n, console, start=loop.t, steps=loop.steps) if show else None
    wall_start = time.perf_counter()
    last_checkpoint_wall = wall_start

    last_checkpoint_step = -1

    def save_checkpoint():
        nonlocal last_checkpoint, last_checkpoint_wall, last_checkpoint_step
        if out is None:
            return
        last_checkpoint_step = loop.steps
        if writer is not None:
            writer.flush()
        current = parts._replace(state=state)
        meta = checkpoint_meta(current, loop, time.perf_counter() - wall_start,
                               writer.count if writer is not None else 0, digest, run_id)
        last_checkpoint = write_checkpoint(out, meta, checkpoint_arrays(current, loop), output.checkpoint_keep)
        last_checkpoint_wall = time.perf_counter()

    try:
        with _StopRequest() as stop:
            while True:
                t = loop.t
                due = t >= loop.next_probe - 1e-12
                # the step about to be taken is expected to pass the next probe time: a sample
                # now brackets it (the step's dt is not known before it is taken)
                before = not due and t + 1.5 * loop.last_dt >= loop.next_probe
                if due or before or (writer is not None and t >= loop.next_snap - 1e-12):
                    # the last evaluation placed the walls where the tank was at its start: put them
                    # where it is now, with the fluid (idempotent: the next step places them here too)
                    engine.place_walls(t)
                if due or before:
                    engine.grid.build(engine.particles.x)
                    now_row = [t, *probes.sample(), *(forces.sample() if forces is not None else ()),
                               *engine.motion.sample(t)]
                    if due:
                        record_probe_times(loop, now_row, output.probe_interval, len(probes.names),
                                           len(forces.names) if forces is not None else 0)
                    loop.pre = now_row
                if writer is not None and t >= loop.next_snap - 1e-12:
                    writer.write(t, engine.particles, engine.kin, engine.pivot)
                    loop.next_snap += case.time.output_interval
                if t >= end - 1e-12:
                    break
                dt = integrator.step(state, engine.particles, engine, t)
                if dt <= 0.0 or not math.isfinite(dt):
                    raise RunFailed(f"time step collapsed to {dt:g} s at t = {t:.5g} s; the flow has "
                                    "blown up: try a larger sound speed or a smaller time.cfl")
                loop.last_dt = dt
                loop.t = t + dt
                loop.steps += 1
                if len(probes.filtered):  # transducers with a bandwidth read at every step
                    engine.place_walls(loop.t)
                    engine.grid.build(engine.particles.x)
                    probes.filter_step(dt)
                if governor is not None:
                    governor.tick()
                loop.dt_min, loop.dt_max = min(loop.dt_min, dt), max(loop.dt_max, dt)
                if loop.steps % 20 == 0:
                    _check(engine, leaks, loop, state)
                if bar is not None and loop.steps % 10 == 0:
                    bar.update(loop.t, loop.steps)
                now = time.perf_counter()
                if stop.signum is not None:
                    save_checkpoint()
                    name = signal.Signals(stop.signum).name
                    status, error = "interrupted", f"interrupted ({name}) at t = {loop.t:.5g} s"
                    break
                if loop.t >= loop.next_checkpoint - 1e-12 or (
                        output.checkpoint_wall_interval > 0 and now - last_checkpoint_wall >= output.checkpoint_wall_interval):
                    save_checkpoint()
                    while loop.next_checkpoint <= loop.t + 1e-12:
                        loop.next_checkpoint += output.checkpoint_interval
        if status == "completed" and output.final_checkpoint and last_checkpoint_step != loop.steps:
            save_checkpoint()  # what `sloshsph run --resume OUT --end-time T` extends
    except RunFailed as err:
        status, error = "failed", str(err)
    except OSError as err:  # a checkpoint or snapshot that cannot be written (disk full, read-only)
        status, error = "failed", f"cannot write {err.filename or out} ({err.strerror or err})"
    except KeyboardInterrupt:
        status, error = "interrupted", f"interrupted at t = {loop.t:.5g} s"
    finally:
        wall = time.perf_counter() - wall_start
        if bar is not None:
            bar.close()
        if writer is not None:
            writer.close()
    return Simulation(case, parts._replace(state=state), loop, status, error, wall, last_checkpoint,
                      snapshots_lost=bool(writer is not None and getattr(writer, "lost", False)))


def _check(engine: Engine, leaks: LeakCounter, loop: Loop, state) -> None:
    """The blow-up checks (called every 20 steps; leaks every 200); raises :class:`RunFailed`
    with a diagnosis.  Removing particles takes them out of the integrator ``state`` too."""
    out = engine.case.output
    at = f"at t = {loop.t:.5g} s after {loop.steps} steps"
    problem = engine.check_health()
    if problem:
        raise RunFailed(f"blow-up {at}: {problem}; try a smaller time.dt or time.cfl, or a larger "
                        "fluid.sound_speed")
    leaks.update()
    escaped = engine.escaped()
    if escaped.size:
        s = engine.particles
        gone = leaks.spilled[s.pid[escaped]]
        if np.any(gone):  # spilled over the rim of an open tank and fallen out of the box: lost water
            engine.remove_particles(escaped[gone], states=(state,))
            loop.spilled_out += int(np.count_nonzero(gone))
            escaped = engine.escaped()
    if escaped.size:
        s = engine.particles
        listed = ", ".join(f"particle {int(s.pid[k])} at ({_point(s.x[k])}) m" for k in escaped[:5])
        more = f" and {escaped.size - 5} more" if escaped.size > 5 else ""
        lower, upper = engine.box()
        extent = " × ".join(f"[{lo:.4g}, {hi:.4g}]" for lo, hi in zip(lower, upper))
        where = f"{escaped.size} fluid particle(s) left the simulation box {extent} m ({listed}{more}"
        if not out.drop_escaped or not np.all(np.isfinite(s.x[escaped])):
            raise RunFailed(f"blow-up {at}: {where}); try a smaller time.cfl, a larger fluid.sound_speed, "
                            "more wall layers (particles.boundary_layers), or output.drop_escaped = true "
                            "to remove such particles and go on")
        engine.remove_particles(escaped, states=(state,))
        loop.dropped += int(escaped.size)
    if loop.steps % 200:
        return  # the leak count (a point-in-polygon test of every particle) every 200 steps
    leaked, where = leaks.leaked()
    n_fluid = max(engine.particles.n_fluid, 1)
    if leaked > out.max_leaked_fraction * n_fluid:
        raise RunFailed(f"{leaked} fluid particles crossed a wall {at} (more than output.max_leaked_fraction = "
                        f"{out.max_leaked_fraction:g} of {n_fluid}; first: {where}); try more wall layers "
                        "(particles.boundary_layers), another sph.boundary, or a smaller time.cfl")


class Progress:
    """A rich progress bar over simulated time with particle-steps per second."""

    def __init__(self, end: float, n: int, console=None, start: float = 0.0, steps: int = 0):
        from rich.console import Console
        from rich.progress import BarColumn, Progress as RichProgress, TextColumn, TimeElapsedColumn, \
            TimeRemainingColumn

        self.n = n
        self.start = time.perf_counter()
        # the whole line is ~115 columns with a 40-column bar; in a narrower terminal (80
        # columns) the bar shrinks and the step count goes, so that the times stay readable
        wide = (console or Console()).width >= 110
        columns = [TextColumn("[bold]t = {task.fields[t]:.4f} s"), BarColumn(bar_width=40 if wide else 10),
                   TextColumn("{task.percentage:>5.1f} %")]
        if wide:
            columns.append(TextColumn("{task.fields[steps]} steps"))
        columns += [TextColumn("{task.fields[rate]} particle-steps/s"), TimeElapsedColumn(), TimeRemainingColumn()]
        self.progress = RichProgress(*columns, console=console, transient=False)
        self.progress.start()
        self.task = self.progress.add_task("run", total=end, completed=start, t=start, steps=steps, rate="-")
        self.steps0 = steps  # a resumed run's rate counts its own steps

    def update(self, t: float, steps: int) -> None:
        elapsed = time.perf_counter() - self.start
        rate = f"{self.n * (steps - self.steps0) / elapsed:.3g}" if elapsed > 0 else "-"
        self.progress.update(self.task, completed=t, t=t, steps=steps, rate=rate)

    def close(self) -> None:
        self.progress.stop()
