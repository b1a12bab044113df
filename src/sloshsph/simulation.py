"""The time loop: stepping, probe sampling, snapshots, timers, progress and the output folder.

Output folder of a run::

    config.toml     the fully resolved case (run it again to reproduce)
    probes.csv      time [s] + one column per probe, every output.probe_interval
    forces.csv      time [s] + Fx, Fy [N/m], Mz [N·m/m] of the fluid on the tank and each baffle
    impacts.csv     one row per pressure impact (peak, time, rise time, impulse, threshold)
    summary.json    counts, timings, leaks, probe maxima, status
    snapshots.h5    particle snapshots every time.output_interval
    particles.png   particles coloured by pressure at a few times (velocity.png: by speed)
    probes.png      probe histories, impacts marked, reference data
    particles.pvd   ParaView series of vtk/particles_*.vtp (outline.pvd: tank and baffles)
    report.html     summary, figures and configuration in one file
    checkpoints/    the newest checkpoints (sloshsph run --resume OUT)
"""

from __future__ import annotations

import gc
import math
import platform
import signal
import time
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import NamedTuple

import numba
import numpy as np
from numba import njit, prange
from numba.core import event as numba_event

from . import __version__
from .checkpoint import CheckpointError, config_digest, latest_checkpoint, write_checkpoint
from .config import Case, case_to_toml
from .engine import Engine
from .integrators import (INTEGRATORS, _advance_density, _drift, _kick, _leapfrog_finish,
                          _leapfrog_predict, _symplectic_density)
from .io import SnapshotWriter, atomic_write_text, read_probes_csv, read_snapshots, write_json, write_probes_csv
from .probes import ForceSet, ProbeSet, impacts
from .motion import tank_frame_point
from .state import FLUID


class RunFailed(RuntimeError):
    """The simulation blew up; the message says which check failed, when and what to try."""


# the engine's per-particle arrays a checkpoint keeps (the rates the next step starts from)
ENGINE_ARRAYS = ("acc", "drho", "dx_xsph", "mu_max", "c", "wall_acc")


def stable_time_step(case: Case) -> float:
    """Largest fixed Δt accepted for a case [s]: min(0.4·h/c0, 0.4·sqrt(h/g), 0.125·h²/ν)."""
    h = min(case.smoothing_length(), case.boundary_smoothing_length())
    limit = 0.4 * h / case.sound_speed()
    g = math.hypot(*case.fluid.gravity_vector())
    if g > 0:
        limit = min(limit, 0.4 * math.sqrt(h / g))
    if case.fluid.viscosity > 0 and case.sph.laminar_viscosity:
        limit = min(limit, 0.125 * h * h / case.fluid.viscosity)
    return limit


@dataclass
class RunResult:
    out_dir: Path | None
    summary: dict
    times: list[float] = field(default_factory=list)
    probes: dict[str, np.ndarray] = field(default_factory=dict)
    engine: Engine | None = None
    forces: dict = field(default_factory=dict)
    impacts: dict = field(default_factory=dict)


class LeakCounter:
    """Counts fluid particles that went through a wall, apart from those spilled over a rim.

    A particle has leaked when it lies outside the tank grown by the distance of the first
    wall layer (it passed the wall particles themselves).  In an open tank, particles seen
    above the rim are marked as spilled: they may land outside without having leaked.
    """

    def __init__(self, engine: Engine):
        self.engine = engine
        self.rim = float(engine.tank.upper[1]) if not engine.tank.roof else np.inf
        self.spilled = np.zeros(engine.state.n, bool)  # indexed by original particle id

    def update(self) -> None:
        e = self.engine
        if np.isfinite(self.rim):
            mark_above(e.state.x, e.state.kind, e.state.pid, self.rim, *e.frame(), self.spilled)

    def _outside(self) -> tuple[np.ndarray, np.ndarray]:
        """(indices of fluid particles outside the tank grown by the first wall layer, whether
        each was seen above the rim)."""
        e = self.engine
        s = e.state
        mask = e.tank.fluid_outside(s.x, s.kind, e.case.first_layer_offset(), e.frame())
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
        s = self.engine.state
        k = leaked[0]
        return int(leaked.size), f"particle {int(s.pid[k])} at ({s.x[k, 0]:.4g}, {s.x[k, 1]:.4g}) m"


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


def _warm_up(engine: Engine, probes: ProbeSet, leaks: LeakCounter | None = None,
             forces: ForceSet | None = None) -> float:
    """Compile (or load from cache) every Numba kernel of the time loop without changing the
    state [s]; with ``leaks``, those of the blow-up and leak checks too; with ``forces``, the
    wall forces'."""
    start = time.perf_counter()
    s = engine.state
    engine.evaluate()
    _kick(s.v, s.v, engine.acc, 0.0, s.kind)
    _drift(s.x, s.x, s.v, engine.dx_xsph, 0.0, s.kind)
    _advance_density(s.rho, s.rho, engine.drho, s.h, s.h, 0.0, s.kind,
                     engine.boundary.dynamic_density, engine.rho0, False)
    if isinstance(engine.integrator, INTEGRATORS["leapfrog"]):
        lf = engine.integrator
        dyn = engine.boundary.dynamic_density
        _leapfrog_predict(s.v, s.rho, s.h, lf.v_half, lf.rho_half, lf.h_half, engine.acc, engine.drho,
                          0.0, s.kind, dyn, engine.rho0, False)
        _leapfrog_finish(s.x, s.v, s.rho, s.h, s.v, s.rho, s.h, engine.acc, engine.drho,
                         engine.dx_xsph, 0.0, 0.0, s.kind, dyn, engine.rho0, False)
    if isinstance(engine.integrator, INTEGRATORS["symplectic"]):
        _symplectic_density(s.rho, s.rho, np.zeros_like(s.rho), s.h, s.h, 0.0, s.kind,
                            engine.boundary.dynamic_density, engine.rho0, False)
    engine.time_step()
    engine.check_health()
    probes.sample()
    if leaks is not None:
        engine.escaped()
        leaks.counts()
        if np.isfinite(leaks.rim):
            leaks.update()  # the fluid starts inside the tank: marks nothing
    if forces is not None:
        forces.sample()
    return time.perf_counter() - start


class _WouldCompile(Exception):
    """Raised by :func:`_refuse_compiling` where Numba was about to compile a kernel."""


class _CompileRefusal(numba_event.Listener):
    def on_start(self, event):
        raise _WouldCompile(getattr(getattr(event.data.get("dispatcher"), "py_func", None), "__qualname__", "?"))

    def on_end(self, event):
        pass


def _refuse_compiling():
    """Context in which a kernel that Numba would compile (not found in memory or in its cache)
    raises :class:`_WouldCompile` instead (Numba's event API, ``numba:compile``)."""
    return numba_event.install_listener("numba:compile", _CompileRefusal())


class _Parts(NamedTuple):
    """The engine and what the time loop samples."""

    engine: Engine
    integrator: object
    probes: ProbeSet
    forces: ForceSet | None
    leaks: LeakCounter


def _parts(case: Case, warm: bool = True) -> _Parts:
    """The parts built from the case (the initial state), their kernels compiled or loaded
    (:func:`_warm_up`) when ``warm``."""
    engine = Engine(case)
    parts = _Parts(engine, INTEGRATORS[case.time.integrator](engine), ProbeSet(engine),
                   ForceSet(engine) if case.output.forces else None, LeakCounter(engine))
    if warm:
        _warm_up(parts.engine, parts.probes, parts.leaks, parts.forces)
    return parts


def _loaded_parts(case: Case) -> _Parts | None:
    """:func:`_parts` with every kernel found in memory or in Numba's cache; None (the state
    freed) where one would have to be compiled."""
    try:
        with _refuse_compiling():  # the set-up's kernels too: this process compiles none
            return _parts(case)
    except _WouldCompile:
        pass
    gc.collect()  # once the traceback is gone: the engine and its integrator refer to each other
    return None


def _ready(case: Case, console=None) -> tuple[_Parts, float]:
    """:func:`_parts` with every kernel of the time loop loaded, and the seconds that took.

    The time loop runs kernels loaded from Numba's cache, also on the first run: a process that
    has just compiled the parallel kernels computes differently in the last bits from one that
    loads them (same state, README "Long runs"), and a sloshing flow amplifies that (Kishev's
    tank with a baffle, 4 s: left-wall peak 1 450 against 1 492 Pa).  So where a kernel is not
    in the cache, a child process (``python -m sloshsph.warm``) builds the same case and
    compiles them into the cache, and this process builds its state anew (the aborted warm-up
    may have re-sorted it) and loads them.  Where the child fails, or the cache does not keep
    them, they are compiled here, as before.  (The set-up's kernels give the same initial state
    either way — positions, density, pressure and sound speed of ``benchmark-dam-break``
    compared bitwise — but are held to the same rule.)"""
    start = time.perf_counter()
    parts = _loaded_parts(case)
    if parts is None:
        if console is not None:
            console.print("compiling the kernels (not in the cache yet; later runs load them) …",
                          highlight=False)
        failure = _compile_in_child(case)
        parts = _loaded_parts(case)
        if parts is None:
            if console is not None:
                from rich.markup import escape

                why = failure or f"Numba's cache ({numba.config.CACHE_DIR or 'next to the sources'}) did not keep them"
                console.print(f"[yellow]this run compiles the kernels itself ({escape(why)}); its last bits may "
                              "differ from a run that loads them[/]", highlight=False)
            parts = _parts(case)
    return parts, time.perf_counter() - start


def _compile_in_child(case: Case) -> str | None:
    """Compile the time loop's kernels for ``case`` into Numba's cache in a child process;
    None when done, else why not (one line)."""
    import subprocess
    import sys
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "case.toml"
        path.write_text(case_to_toml(case))
        try:
            done = subprocess.run([sys.executable, "-m", "sloshsph.warm", str(path)],
                                  capture_output=True, text=True)
        except OSError as err:
            return f"no child process: {err}"
    if done.returncode == 0:
        return None
    lines = done.stderr.strip().splitlines()
    return "the compiling process failed" + (f": {lines[-1]}" if lines else f" (exit {done.returncode})")


@dataclass
class _Loop:
    """The time loop's own state (what a checkpoint keeps besides the arrays)."""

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

    SCALARS = ("t", "steps", "next_probe", "next_snap", "next_checkpoint", "dt_min", "dt_max",
               "wall_before", "compile_seconds", "dropped", "spilled_out", "resumed_at")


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


def _checkpoint_arrays(engine: Engine, integrator, leaks: "LeakCounter", loop: _Loop,
                       probes: ProbeSet, forces) -> dict[str, np.ndarray]:
    s = engine.state
    arrays = {f"state.{f.name}": getattr(s, f.name) for f in fields(s)}
    for name in ENGINE_ARRAYS:
        arrays[f"engine.{name}"] = getattr(engine, name)
    if engine.extrapolate_walls:
        arrays["engine.v_visc"] = engine.v_visc
    for name in integrator.per_particle:
        arrays[f"integrator.{name}"] = getattr(integrator, name)
    arrays["leaks.spilled"] = leaks.spilled
    arrays["probes.times"] = np.asarray(loop.times, float)
    arrays["probes.rows"] = np.asarray(loop.rows, float).reshape(len(loop.times), len(probes.names))
    if forces is not None:
        arrays["forces.rows"] = np.asarray(loop.force_rows, float).reshape(len(loop.force_rows), len(forces.names))
    return arrays


def _checkpoint_meta(engine: Engine, integrator, loop: _Loop, wall: float, snapshots: int,
                     digest: str) -> dict:
    meta = {name: getattr(loop, name) for name in _Loop.SCALARS}
    meta = {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in meta.items()}
    meta["wall_before"] = loop.wall_before + wall
    meta.update(config=digest, version=__version__, snapshots=snapshots, n=engine.state.n,
                steps_since_sort=engine.steps_since_sort, kin_time=engine.kin_time,
                grid_radius=engine.grid.size * engine.grid.reach, grid_cells=[engine.grid.ncx, engine.grid.ncy],
                integrator=type(integrator).__name__,
                integrator_scalars={k: getattr(integrator, k) for k in ("dt_prev", "started")
                                    if hasattr(integrator, k)})
    return meta


def _restore(engine: Engine, integrator, leaks: "LeakCounter", loop: _Loop, meta: dict,
             arrays: dict[str, np.ndarray], probes: ProbeSet, forces) -> None:
    """Put a checkpoint's state back (after the warm-up, which evaluates the rates)."""
    s = engine.state
    for f in fields(s):
        setattr(s, f.name, np.ascontiguousarray(arrays[f"state.{f.name}"]))
    for name in ENGINE_ARRAYS:
        setattr(engine, name, np.ascontiguousarray(arrays[f"engine.{name}"]))
    engine.v_visc = np.ascontiguousarray(arrays["engine.v_visc"]) if engine.extrapolate_walls else s.v
    n = s.n
    engine._pair_work = np.zeros((n, 2))
    if engine.summation:
        engine._rho_work = np.zeros(n)
    for name in integrator.per_particle:
        setattr(integrator, name, np.ascontiguousarray(arrays[f"integrator.{name}"]))
    if hasattr(integrator, "h_half") and not integrator.variable_h:
        integrator.h_half = s.h
    for key, value in meta["integrator_scalars"].items():
        setattr(integrator, key, value)
    engine.steps_since_sort = int(meta["steps_since_sort"])
    if abs(meta["grid_radius"] - engine.grid.size * engine.grid.reach) > 1e-12 * meta["grid_radius"]:
        engine.grid = engine._make_grid(radius=meta["grid_radius"] / engine.grid.reach)
    engine.grid.build(s.x)
    engine.kin_time = float(meta["kin_time"])
    if engine.motion.moves:
        engine.kin = engine.motion.at(engine.kin_time)
    leaks.spilled = np.array(arrays["leaks.spilled"], bool)
    for name in _Loop.SCALARS:
        value = meta[name]
        setattr(loop, name, math.inf if value is None and name in ("dt_min", "next_checkpoint") else value)
    loop.times = [float(v) for v in arrays["probes.times"]]
    loop.rows = [list(r) for r in arrays["probes.rows"]]
    loop.force_rows = [list(r) for r in arrays["forces.rows"]] if forces is not None else []
    loop.resumed_at = [*loop.resumed_at, loop.t]


def run(case: Case, out_dir: str | Path | None = None, progress: bool | None = None,
        console=None, resume: bool = False) -> RunResult:
    """Run a case to ``case.time.end``; write the output folder if ``out_dir`` is given.

    ``resume``: continue the run in ``out_dir`` from its newest checkpoint (the case must be
    the one in its ``config.toml``).  Raises :class:`RunFailed` after writing everything
    gathered so far when the run blows up; an interrupted run (SIGINT/SIGTERM) writes a
    checkpoint and its outputs and returns with status "interrupted".
    """
    out = Path(out_dir) if out_dir is not None else None
    config_text = case_to_toml(case)
    digest = config_digest(config_text)
    checkpoint = None
    if resume:
        if out is None:
            raise CheckpointError("--resume needs the run's output folder")
        path, meta, arrays = latest_checkpoint(out)
        if meta.get("config") != digest:
            raise CheckpointError(f"--resume: the checkpoint {path.name} belongs to another configuration "
                                  f"than {out / 'config.toml'}")
        checkpoint = (meta, arrays)
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        atomic_write_text(out / "config.toml", config_text)
    show = case.output.progress if progress is None else progress
    output = case.output

    loop = _Loop()
    (engine, integrator, probes, forces, leaks), loop.compile_seconds = _ready(case, console)
    if checkpoint is not None:
        _restore(engine, integrator, leaks, loop, *checkpoint, probes, forces)
    elif output.checkpoint_interval > 0:
        loop.next_checkpoint = output.checkpoint_interval

    writer = None
    if out is not None and output.snapshots:
        writer = SnapshotWriter(out / "snapshots.h5", {"case": case.case.name, "version": __version__},
                                keep_first=checkpoint[0]["snapshots"] if checkpoint else None)

    end = case.time.end
    status, error = "completed", None
    last_checkpoint = None
    bar = _Progress(end, engine.state.n, console, start=loop.t, steps=loop.steps) if show else None
    wall_start = time.perf_counter()
    last_checkpoint_wall = wall_start

    def save_checkpoint():
        nonlocal last_checkpoint, last_checkpoint_wall
        if out is None:
            return
        if writer is not None:
            writer.file.flush()
        meta = _checkpoint_meta(engine, integrator, loop, time.perf_counter() - wall_start,
                                writer.count if writer is not None else 0, digest)
        last_checkpoint = write_checkpoint(out, meta, _checkpoint_arrays(engine, integrator, leaks, loop,
                                                                         probes, forces), output.checkpoint_keep)
        last_checkpoint_wall = time.perf_counter()

    try:
        with _StopRequest() as stop:
            while True:
                t = loop.t
                if t >= loop.next_probe - 1e-12:
                    engine.grid.build(engine.state.x)
                    loop.times.append(t)
                    loop.rows.append(probes.sample())
                    if forces is not None:
                        loop.force_rows.append(forces.sample())
                    loop.next_probe += output.probe_interval
                if writer is not None and t >= loop.next_snap - 1e-12:
                    writer.write(t, engine.state, engine.kin, engine.pivot)
                    loop.next_snap += case.time.output_interval
                if t >= end - 1e-12:
                    break
                dt = integrator.step(t)
                if dt <= 0.0 or not math.isfinite(dt):
                    raise RunFailed(f"time step collapsed to {dt:g} s at t = {t:.5g} s; the flow has "
                                    "blown up: try a larger sound speed or a smaller time.cfl")
                loop.t = t + dt
                loop.steps += 1
                loop.dt_min, loop.dt_max = min(loop.dt_min, dt), max(loop.dt_max, dt)
                if loop.steps % 20 == 0:
                    _check(engine, leaks, loop)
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
    except RunFailed as err:
        status, error = "failed", str(err)
    except KeyboardInterrupt:
        status, error = "interrupted", f"interrupted at t = {loop.t:.5g} s"
    finally:
        wall = time.perf_counter() - wall_start
        if bar is not None:
            bar.close()
        if writer is not None:
            writer.close()

    t, steps = loop.t, loop.steps
    times, rows, force_rows = loop.times, loop.rows, loop.force_rows
    s = engine.state
    leaked, spilled = leaks.counts()
    probe_data = {"time": np.asarray(times)}
    values = np.asarray(rows, float).reshape(len(times), len(probes.names))
    for k, name in enumerate(probes.names):
        probe_data[name] = values[:, k]
    wall_total = loop.wall_before + wall
    summary = {
        "case": case.case.name,
        "status": status,
        "error": error,
        "version": __version__,
        "platform": f"{platform.python_implementation()} {platform.python_version()} on "
                    f"{platform.system()} {platform.machine()}",
        "versions": _versions(),
        "threads": numba.get_num_threads(),
        "particles_fluid": s.n_fluid,
        "particles_boundary": s.n_wall,
        "boundary": case.sph.boundary,
        "kernel": case.sph.kernel,
        "integrator": case.time.integrator,
        "simulated_seconds": t,
        "steps": steps,
        "dt_min": loop.dt_min if steps else None,
        "dt_max": loop.dt_max if steps else None,
        "wall_seconds": wall_total,
        "compile_seconds": loop.compile_seconds,
        "particle_steps_per_second": s.n * steps / wall_total if wall_total > 0 and steps else 0.0,
        "leaked_particles": leaked,
        "spilled_particles": spilled + loop.spilled_out,
        "dropped_particles": loop.dropped,
        "probe_max": {name: float(np.max(values[:, k])) if len(times) else None
                      for k, name in enumerate(probes.names)},
        "probe_max_time": {name: float(times[int(np.argmax(values[:, k]))]) if len(times) else None
                           for k, name in enumerate(probes.names)},
        "resumed_at": loop.resumed_at,
    }
    if last_checkpoint is not None or (out is not None and (out / "checkpoints").is_dir()):
        newest = sorted((out / "checkpoints").glob("checkpoint-*.npz"))
        summary["checkpoint"] = str(newest[-1].relative_to(out)) if newest else None
    if writer is not None and writer.lost:
        summary["snapshots_lost_before"] = loop.resumed_at[-1]
    threshold = impact_threshold(case)
    events = {name: impacts(probe_data["time"], probe_data[name], threshold, output.impact_separation)
              for probe, name in zip(case.probe, probes.names) if probe.type == "pressure"}
    summary["impact_threshold"] = threshold
    summary["impacts"] = {name: len(ev) for name, ev in events.items()}
    if forces is not None and force_rows:
        f = np.asarray(force_rows)
        summary["force_max"] = {name: float(np.max(np.abs(f[:, k]))) for k, name in enumerate(forces.names)}
    result = RunResult(out, summary, times, probe_data, engine)
    result.forces = ({"time": np.asarray(times), **{n: np.asarray(force_rows)[:, k]
                                                   for k, n in enumerate(forces.names)}}
                     if forces is not None and force_rows else {})
    result.impacts = events
    if out is not None:
        write_probes_csv(out / "probes.csv", probes.names, times, rows)
        if forces is not None:
            write_probes_csv(out / "forces.csv", forces.names, times, force_rows)
        write_impacts_csv(out / "impacts.csv", events, threshold)
        if output.plots:
            write_plots(out, case, engine.tank.vertices, probe_data, events)
        if output.vtk and writer is not None:
            from .export import write_vtk

            write_vtk(out, case)
        write_json(out / "summary.json", summary)
        if output.report:
            from .export import write_report

            write_report(out)
    if status == "failed":
        raise RunFailed(error)
    return result


def _check(engine: Engine, leaks: "LeakCounter", loop: _Loop) -> None:
    """The blow-up checks (called every 20 steps; leaks every 200); raises :class:`RunFailed`
    with a diagnosis."""
    out = engine.case.output
    at = f"at t = {loop.t:.5g} s after {loop.steps} steps"
    problem = engine.check_health()
    if problem:
        raise RunFailed(f"blow-up {at}: {problem}; try a smaller time.dt or time.cfl, or a larger "
                        "fluid.sound_speed")
    leaks.update()
    escaped = engine.escaped()
    if escaped.size:
        s = engine.state
        gone = leaks.spilled[s.pid[escaped]]
        if np.any(gone):  # spilled over the rim of an open tank and fallen out of the box: lost water
            engine.remove_particles(escaped[gone])
            loop.spilled_out += int(np.count_nonzero(gone))
            escaped = engine.escaped()
    if escaped.size:
        s = engine.state
        listed = ", ".join(f"particle {int(s.pid[k])} at ({s.x[k, 0]:.4g}, {s.x[k, 1]:.4g}) m" for k in escaped[:5])
        more = f" and {escaped.size - 5} more" if escaped.size > 5 else ""
        where = (f"{escaped.size} fluid particle(s) left the simulation box "
                 f"[{engine.box()[0]:.4g}, {engine.box()[1]:.4g}] × [{engine.box()[2]:.4g}, {engine.box()[3]:.4g}] m "
                 f"({listed}{more}")
        if not out.drop_escaped or not np.all(np.isfinite(s.x[escaped])):
            raise RunFailed(f"blow-up {at}: {where}); try a smaller time.cfl, a larger fluid.sound_speed, "
                            "more wall layers (particles.boundary_layers), or output.drop_escaped = true "
                            "to remove such particles and go on")
        engine.remove_particles(escaped)
        loop.dropped += int(escaped.size)
    if loop.steps % 200:
        return  # the leak count (a point-in-polygon test of every particle) every 200 steps
    leaked, where = leaks.leaked()
    n_fluid = max(engine.state.n_fluid, 1)
    if leaked > out.max_leaked_fraction * n_fluid:
        raise RunFailed(f"{leaked} fluid particles crossed a wall {at} (more than output.max_leaked_fraction = "
                        f"{out.max_leaked_fraction:g} of {n_fluid}; first: {where}); try more wall layers "
                        "(particles.boundary_layers), another sph.boundary, or a smaller time.cfl")


def _versions() -> dict[str, str]:
    import h5py

    return {"python": platform.python_version(), "numpy": np.__version__, "numba": numba.__version__,
            "h5py": h5py.__version__}


def impact_threshold(case: Case) -> float:
    """Impact threshold [Pa]: given, or ρ0·g·H (H the highest fill), ρ0·U² without gravity."""
    if case.output.impact_threshold != "auto":
        return float(case.output.impact_threshold)
    g = math.hypot(*case.fluid.gravity_vector())
    if g > 0:
        return case.fluid.density * g * case.max_fluid_height()
    u = case.sound_speed() / 10.0
    return case.fluid.density * u * u


def write_impacts_csv(path: Path, events: dict, threshold: float) -> None:
    """One row per impact: probe, threshold [Pa], start [s], time of peak [s], peak [Pa],
    rise time [s], duration [s], pressure impulse [Pa·s] (Peregrine 2003)."""
    lines = ["probe,threshold,start,time,peak,rise_time,duration,impulse"]
    for name, evs in events.items():
        for ev in evs:
            lines.append(f"{name},{threshold:.6g},{ev['start']:.6f},{ev['time']:.6f},{ev['peak']:.6g},"
                         f"{ev['rise_time']:.6f},{ev['duration']:.6f},{ev['impulse']:.6g}")
    atomic_write_text(path, "\n".join(lines) + "\n")


def write_plots(out: Path, case: Case, outline: np.ndarray, probe_data: dict, events: dict | None = None) -> list[Path]:
    """particles.png (by pressure), velocity.png (by speed), probes.png (histories, impacts
    marked, reference data where the case has them); the paths written."""
    from .plots import plot_probes, plot_snapshots
    from .reference import probe_references

    written = []
    if (out / "snapshots.h5").exists():
        snapshots = read_snapshots(out / "snapshots.h5")
        plot_snapshots(out / "particles.png", snapshots, case, outline)
        plot_snapshots(out / "velocity.png", snapshots, case, outline, field="speed")
        written += [out / "particles.png", out / "velocity.png"]
    if case.probe:
        plot_probes(out / "probes.png", probe_data, case, probe_references(case), events)
        written.append(out / "probes.png")
    return written


def redraw(out: Path, case: Case) -> list[Path]:
    """The figures of a run folder from its files (``sloshsph plot``)."""
    from .geometry import build_tank

    probe_data = read_probes_csv(out / "probes.csv") if (out / "probes.csv").is_file() else {"time": np.zeros(0)}
    threshold = impact_threshold(case)
    events = {p.name: impacts(probe_data["time"], probe_data[p.name], threshold, case.output.impact_separation)
              for p in case.probe if p.type == "pressure" and p.name in probe_data}
    return write_plots(out, case, build_tank(case).vertices, probe_data, events)


class _Progress:
    """A rich progress bar over simulated time with particle-steps per second."""

    def __init__(self, end: float, n: int, console=None, start: float = 0.0, steps: int = 0):
        from rich.progress import (BarColumn, Progress, TextColumn, TimeElapsedColumn,
                                   TimeRemainingColumn)

        self.n = n
        self.start = time.perf_counter()
        from rich.console import Console

        # the whole line is ~115 columns with a 40-column bar; in a narrower terminal (80
        # columns) the bar shrinks and the step count goes, so that the times stay readable
        wide = (console or Console()).width >= 110
        columns = [TextColumn("[bold]t = {task.fields[t]:.4f} s"), BarColumn(bar_width=40 if wide else 10),
                   TextColumn("{task.percentage:>5.1f} %")]
        if wide:
            columns.append(TextColumn("{task.fields[steps]} steps"))
        columns += [TextColumn("{task.fields[rate]} particle-steps/s"), TimeElapsedColumn(), TimeRemainingColumn()]
        self.progress = Progress(*columns, console=console, transient=False)
        self.progress.start()
        self.task = self.progress.add_task("run", total=end, completed=start, t=start, steps=steps, rate="-")
        self.steps0 = steps  # a resumed run's rate counts its own steps

    def update(self, t: float, steps: int) -> None:
        elapsed = time.perf_counter() - self.start
        rate = f"{self.n * (steps - self.steps0) / elapsed:.3g}" if elapsed > 0 else "-"
        self.progress.update(self.task, completed=t, t=t, steps=steps, rate=rate)

    def close(self) -> None:
        self.progress.stop()
