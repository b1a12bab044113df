"""``summary.json``: what a run did, in numbers (its keys are a public interface: other tools
read them — keep them, add rather than rename).

The load maxima (``probe_max``, ``probe_max_time``, ``force_max``) and the impacts count from
``loads_from`` [s] on (``output.loads_from``; by default the first acoustic period, when a
weakly-compressible start rings), which the summary states."""

from __future__ import annotations

import math
import platform

import numba
import numpy as np

from . import __version__
from .analytic import damping_ratio
from .panels import max_dynamic_force, pressure_columns
from .setup import body_names
from .probes import impacts
from .simulation import motion_columns


def versions() -> dict[str, str]:
    import h5py

    return {"python": platform.python_version(), "numpy": np.__version__, "numba": numba.__version__,
            "h5py": h5py.__version__}


def probe_series(sim) -> dict[str, np.ndarray]:
    """The probe histories of a run: ``time`` [s] and one array per probe (SI units)."""
    times, names = sim.loop.times, sim.parts.probes.names
    data = {"time": np.asarray(times, float)}
    values = np.asarray(sim.loop.rows, float).reshape(len(times), len(names))
    for k, name in enumerate(names):
        data[name] = values[:, k]
    return data


def force_series(sim) -> dict[str, np.ndarray]:
    """The force histories: ``time`` and ``<body>_fx``, ``_fy`` [N/m], ``_mz`` [N·m/m]; empty
    without forces."""
    forces, rows = sim.parts.forces, sim.loop.force_rows
    if forces is None or not rows:
        return {}
    values = np.asarray(rows, float)
    return {"time": np.asarray(sim.loop.times, float), **{n: values[:, k] for k, n in enumerate(forces.names)}}


def motion_series(sim) -> dict[str, np.ndarray]:
    """The tank's motion at the probe times: ``time`` [s], ``x``, ``y`` [m], ``theta`` [deg],
    ``vx``, ``vy`` [m/s], ``omega`` [deg/s] (motion.csv)."""
    columns = motion_columns(sim.parts.engine.params.dim)
    values = np.asarray(sim.loop.motion_rows, float).reshape(len(sim.loop.motion_rows), len(columns))
    return {"time": np.asarray(sim.loop.times, float)[:len(values)],
            **{name: values[:, k] for k, name in enumerate(columns)}}


def motion_summary(sim, loads_from: float) -> dict:
    """``max_abs_x``, ``max_abs_y`` [m], ``max_abs_theta`` [deg] of the tank's motion from
    ``loads_from`` on, and for a structure's free decay ``damping_ratio`` (logarithmic
    decrement of its DOF that starts displaced, after its release)."""
    data = motion_series(sim)
    keep = data["time"] >= loads_from - 1e-12
    out = {f"max_abs_{name}": float(np.max(np.abs(data[name][keep]))) if keep.any() else None
           for name in (("x", "y", "theta") if "theta" in data else ("x", "y", "z", "roll", "pitch", "yaw"))}
    motion = sim.parts.engine.motion
    if motion.coupled and motion.free_decay():
        moved = [dof for dof in motion.dofs if dof.initial or dof.initial_velocity] or motion.dofs
        dof = moved[0]
        after = data["time"] >= dof.release - 1e-12
        name = motion_columns(sim.parts.engine.params.dim)[dof.axis]
        sign = -1.0 if (dof.initial or dof.initial_velocity) < 0 else 1.0
        out["damping_ratio"] = damping_ratio(data["time"][after], sign * data[name][after])
    return out


def impact_events(case, probe_data: dict) -> dict[str, list[dict]]:
    """Every pressure transducer's impacts (:func:`sloshsph.probes.impacts`) whose peak comes
    at or after ``output.loads_from`` (the start-up's acoustic ringing is not an impact)."""
    start = case.derived.loads_from
    return {name: [ev for ev in impacts(probe_data["time"], probe_data[name], case.derived.impact_threshold,
                                        case.output.impact_separation)
                   if ev["time"] >= start - 1e-12]
            for name in pressure_columns(case) if name in probe_data}


def run_warnings(sim) -> list[str]:
    """What a user should look at before trusting the run's numbers, one line each."""
    names = sim.parts.probes.names
    rows = np.asarray(sim.loop.rows, float).reshape(len(sim.loop.times), len(names))
    return [f"probe {name!r}: the gauge read no water at any sample, though fluid lay under it at the start; "
            "check its position (x, and y in 3D)" for name in sim.parts.probes.dry_gauges(rows)]


NO_CHECKPOINT = object()  # summarize(checkpoint=…): the run has no checkpoint folder (no key)


def summarize(sim, events: dict, checkpoint=NO_CHECKPOINT) -> dict:
    """The summary of a finished (or stopped) run ``sim`` (:class:`sloshsph.simulation.Simulation`);
    ``checkpoint``: the newest checkpoint's path relative to the output folder (None: the
    folder is empty), or :data:`NO_CHECKPOINT`."""
    case, loop = sim.case, sim.loop
    s = sim.parts.engine.particles
    leaked, spilled = sim.parts.leaks.counts()
    names = sim.parts.probes.names
    loads_from = case.derived.loads_from
    window = np.asarray(loop.times, float) >= loads_from - 1e-12  # loads count from loads_from on
    times = np.asarray(loop.times, float)[window]
    values = np.asarray(loop.rows, float).reshape(len(loop.times), len(names))[window]
    wall_total = loop.wall_before + sim.wall
    steps = loop.steps
    summary = {
        "case": case.case.name,
        "status": sim.status,
        "error": sim.error,
        "version": __version__,
        "platform": f"{platform.python_implementation()} {platform.python_version()} on "
                    f"{platform.system()} {platform.machine()}",
        "versions": versions(),
        "threads": numba.get_num_threads(),
        "particles_fluid": s.n_fluid,
        "particles_boundary": s.n_wall,
        "boundary": case.sph.boundary,
        "kernel": case.sph.kernel,
        "integrator": case.time.integrator,
        "simulated_seconds": loop.t,
        "steps": steps,
        "dt_min": loop.dt_min if steps else None,
        "dt_max": loop.dt_max if steps else None,
        "wall_seconds": wall_total,
        "compile_seconds": loop.compile_seconds,
        "particle_steps_per_second": s.n * steps / wall_total if wall_total > 0 and steps else 0.0,
        "leaked_particles": leaked,
        "spilled_particles": spilled + loop.spilled_out,
        "dropped_particles": loop.dropped,
        "probe_max": {name: float(np.max(values[:, k])) if len(times) else None for k, name in enumerate(names)},
        "probe_max_time": {name: float(times[int(np.argmax(values[:, k]))]) if len(times) else None
                           for k, name in enumerate(names)},
        "resumed_at": loop.resumed_at,
    }
    if checkpoint is not NO_CHECKPOINT:
        summary["checkpoint"] = checkpoint
    if sim.snapshots_lost:
        summary["snapshots_lost_before"] = loop.resumed_at[-1]
    summary["loads_from"] = loads_from
    summary["impact_threshold"] = case.derived.impact_threshold
    summary["impacts"] = {name: len(ev) for name, ev in events.items()}
    summary["warnings"] = run_warnings(sim)
    summary.update(motion_summary(sim, loads_from))
    forces = force_series(sim)
    if forces:
        keep = forces["time"] >= loads_from - 1e-12
        summary["force_max"] = {name: float(np.max(np.abs(forces[name][keep]))) if keep.any() else None
                                for name in sim.parts.forces.names}
        dynamic = {body: max_dynamic_force(forces, body, loads_from, loads_from) for body in body_names(case)}
        summary["max_dynamic_force"] = {body: (None if math.isnan(v) else v) for body, v in dynamic.items()}
    return summary
