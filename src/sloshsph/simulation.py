"""The time loop: stepping, probe sampling, snapshots, timers, progress and the output folder.

Output folder of a run::

    config.toml     the fully resolved case (run it again to reproduce)
    probes.csv      time [s] + one column per probe, every output.probe_interval
    forces.csv      time [s] + Fx, Fy [N/m], Mz [N·m/m] of the fluid on the tank and each baffle
    impacts.csv     one row per pressure impact (peak, time, rise time, impulse, threshold)
    summary.json    counts, timings, leaks, probe maxima, status
    snapshots.h5    particle snapshots every time.output_interval
    particles.png   particles coloured by pressure at a few times
    probes.png      probe histories
"""

from __future__ import annotations

import math
import platform
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import __version__
from .config import Case, case_to_toml
from .engine import Engine
from .integrators import (INTEGRATORS, _advance_density, _drift, _kick, _leapfrog_finish,
                          _leapfrog_predict, _symplectic_density)
from .io import SnapshotWriter, atomic_write_text, read_snapshots, write_json, write_probes_csv
from .probes import ForceSet, ProbeSet, impacts
from .state import FLUID


class RunFailed(RuntimeError):
    """The simulation blew up; the message says which check failed, when and what to try."""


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
        s = self.engine.state
        if np.isfinite(self.rim):
            above = (s.kind == FLUID) & (self.engine.to_tank_frame(s.x)[:, 1] > self.rim)
            self.spilled[s.pid[above]] = True

    def counts(self) -> tuple[int, int]:
        """(leaked, spilled) fluid particles now outside the tank."""
        e = self.engine
        s = e.state
        fluid = s.kind == FLUID
        outside = ~e.tank.contains(e.to_tank_frame(s.x[fluid]), margin=-e.case.first_layer_offset())
        spilled = self.spilled[s.pid[fluid]]
        return int(np.count_nonzero(outside & ~spilled)), int(np.count_nonzero(outside & spilled))


def _warm_up(engine: Engine, probes: ProbeSet) -> float:
    """Compile (or load from cache) every Numba kernel without changing the state [s]."""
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
    return time.perf_counter() - start


def run(case: Case, out_dir: str | Path | None = None, progress: bool | None = None,
        console=None) -> RunResult:
    """Run a case to ``case.time.end``; write the output folder if ``out_dir`` is given.

    Raises :class:`RunFailed` after writing everything gathered so far when the run blows up.
    """
    out = Path(out_dir) if out_dir is not None else None
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        atomic_write_text(out / "config.toml", case_to_toml(case))
    show = case.output.progress if progress is None else progress

    engine = Engine(case)
    integrator = INTEGRATORS[case.time.integrator](engine)
    probes = ProbeSet(engine)
    forces = ForceSet(engine) if case.output.forces else None
    compile_seconds = _warm_up(engine, probes)
    if forces is not None:
        forces.sample()

    writer = None
    if out is not None and case.output.snapshots:
        writer = SnapshotWriter(out / "snapshots.h5", {"case": case.case.name, "version": __version__})

    t, steps = 0.0, 0
    end = case.time.end
    next_probe, next_snap = 0.0, 0.0
    times: list[float] = []
    rows: list[list[float]] = []
    force_rows: list[list[float]] = []
    status, error = "completed", None
    dt_min, dt_max = math.inf, 0.0
    leaks = LeakCounter(engine)
    bar = _Progress(end, engine.state.n, console) if show else None
    wall_start = time.perf_counter()
    try:
        while True:
            if t >= next_probe - 1e-12:
                engine.grid.build(engine.state.x)
                times.append(t)
                rows.append(probes.sample())
                if forces is not None:
                    force_rows.append(forces.sample())
                next_probe += case.output.probe_interval
            if writer is not None and t >= next_snap - 1e-12:
                writer.write(t, engine.state, engine.kin, engine.pivot)
                next_snap += case.time.output_interval
            if t >= end - 1e-12:
                break
            dt = integrator.step(t)
            if dt <= 0.0 or not math.isfinite(dt):
                raise RunFailed(f"time step collapsed to {dt:g} s at t = {t:.5g} s; the flow has "
                                "blown up: try a larger sound speed or a smaller time.cfl")
            t += dt
            steps += 1
            dt_min, dt_max = min(dt_min, dt), max(dt_max, dt)
            if steps % 20 == 0:
                leaks.update()
                problem = engine.check_health()
                if problem:
                    raise RunFailed(f"blow-up at t = {t:.5g} s after {steps} steps: {problem}; try "
                                    "a smaller time.dt or time.cfl, or a larger fluid.sound_speed")
            if bar is not None and steps % 10 == 0:
                bar.update(t, steps)
    except RunFailed as err:
        status, error = "failed", str(err)
    except KeyboardInterrupt:
        status, error = "interrupted", f"interrupted by the user at t = {t:.5g} s"
    finally:
        wall = time.perf_counter() - wall_start
        if bar is not None:
            bar.close()
        if writer is not None:
            writer.close()

    s = engine.state
    leaked, spilled = leaks.counts()
    probe_data = {"time": np.asarray(times)}
    values = np.asarray(rows, float).reshape(len(times), len(probes.names))
    for k, name in enumerate(probes.names):
        probe_data[name] = values[:, k]
    summary = {
        "case": case.case.name,
        "status": status,
        "error": error,
        "version": __version__,
        "platform": f"{platform.python_implementation()} {platform.python_version()} on "
                    f"{platform.system()} {platform.machine()}",
        "particles_fluid": s.n_fluid,
        "particles_boundary": s.n_wall,
        "boundary": case.sph.boundary,
        "kernel": case.sph.kernel,
        "integrator": case.time.integrator,
        "simulated_seconds": t,
        "steps": steps,
        "dt_min": dt_min if steps else None,
        "dt_max": dt_max if steps else None,
        "wall_seconds": wall,
        "compile_seconds": compile_seconds,
        "particle_steps_per_second": s.n * steps / wall if wall > 0 and steps else 0.0,
        "leaked_particles": leaked,
        "spilled_particles": spilled,
        "probe_max": {name: float(np.max(values[:, k])) if len(times) else None
                      for k, name in enumerate(probes.names)},
        "probe_max_time": {name: float(times[int(np.argmax(values[:, k]))]) if len(times) else None
                           for k, name in enumerate(probes.names)},
    }
    threshold = impact_threshold(case)
    events = {name: impacts(probe_data["time"], probe_data[name], threshold, case.output.impact_separation)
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
        if case.output.plots:
            write_plots(out, case, engine, probe_data, events)
        write_json(out / "summary.json", summary)
    if status == "failed":
        raise RunFailed(error)
    return result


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


def write_plots(out: Path, case: Case, engine: Engine, probe_data: dict, events: dict | None = None) -> None:
    from .plots import plot_probes, plot_snapshots
    from .reference import probe_references

    if (out / "snapshots.h5").exists():
        plot_snapshots(out / "particles.png", read_snapshots(out / "snapshots.h5"), case,
                       engine.tank.vertices)
    if case.probe:
        plot_probes(out / "probes.png", probe_data, case, probe_references(case), events)


class _Progress:
    """A rich progress bar over simulated time with particle-steps per second."""

    def __init__(self, end: float, n: int, console=None):
        from rich.progress import (BarColumn, Progress, TextColumn, TimeElapsedColumn,
                                   TimeRemainingColumn)

        self.n = n
        self.start = time.perf_counter()
        self.progress = Progress(TextColumn("[bold]t = {task.fields[t]:.4f} s"), BarColumn(),
                                 TextColumn("{task.percentage:>5.1f} %"),
                                 TextColumn("{task.fields[steps]} steps"),
                                 TextColumn("{task.fields[rate]} particle-steps/s"),
                                 TimeElapsedColumn(), TimeRemainingColumn(), console=console,
                                 transient=False)
        self.progress.start()
        self.task = self.progress.add_task("run", total=end, t=0.0, steps=0, rate="-")

    def update(self, t: float, steps: int) -> None:
        elapsed = time.perf_counter() - self.start
        rate = f"{self.n * steps / elapsed:.3g}" if elapsed > 0 else "-"
        self.progress.update(self.task, completed=t, t=t, steps=steps, rate=rate)

    def close(self) -> None:
        self.progress.stop()
