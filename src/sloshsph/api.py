"""The public Python API: load a case, change it, run it, read its results.

::

    import sloshsph as ss

    case = ss.load_case("kishev-2006", dx=0.01, set={"sph.boundary": "lennard_jones"})
    lower = case.replace(set={"fill.0.depth": 0.09})      # a changed copy, validated
    res = ss.run(case, out="out/k")                        # writes the output folder
    res.probes      # pandas DataFrame: time [s] and one column per probe (SI units)
    res.forces      # time, <body>_fx, _fy [N/m], _mz [N·m/m]
    res.impacts     # one row per impact, as impacts.csv
    res.summary     # the summary.json dict

A case is validated exactly as the command line validates it (:func:`load_case`,
:meth:`sloshsph.setup.Case.replace`: a :class:`~sloshsph.errors.CaseError` naming the key), and
a changed copy never changes the original.  The command line is a thin layer on
:func:`run`.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

import numba
import numpy as np
import psutil

from . import __version__
from .config import builtin_case_descriptions, builtin_case_names, case_to_toml
from .engine import Engine
from .errors import CaseError, OutputError, RunFailed, RunFolderError, output_error
from .io import SnapshotWriter, atomic_write_text, read_probes_csv, write_impacts_csv, write_json, write_probes_csv
from .setup import Case, Estimate, estimate, resolve_case
from .simulation import motion_columns, simulate
from .summary import NO_CHECKPOINT, force_series, impact_events, motion_series, probe_series, summarize
from .run_folder import folder_run_id, new_run_id, refuse_or_clear, write_run_id
from .threads import ThreadGovernor

IMPACT_COLUMNS = ["probe", "threshold", "start", "time", "peak", "rise_time", "duration", "impulse"]


def load_case(source: str | Path | dict, *, dx: float | None = None, end_time: float | None = None,
              set: dict[str, Any] | None = None) -> Case:
    """A case by built-in name (:func:`cases`), TOML file or dict, with ``set`` overrides
    (``{"sph.boundary": "lennard_jones", "baffle.0.height": 0.05}``, as ``--set``), ``dx`` [m]
    and ``end_time`` [s] (as ``--dx``, ``--end-time``), validated as the command line does."""
    return resolve_case(source, list((set or {}).items()), dx=dx, end_time=end_time)


def cases(describe: bool = False) -> list[str] | dict[str, str]:
    """The names of the built-in cases; ``describe=True``: {name: one-line description}, as
    ``sloshsph cases`` prints them."""
    return builtin_case_descriptions() if describe else builtin_case_names()


def open_run(folder: str | Path) -> "Result":
    """A finished (or stopped) run's :class:`Result`, read back from its output folder (what
    :func:`run` wrote there): summary.json, probes.csv, forces.csv, motion.csv, impacts.csv
    and the case of its config.toml.  No engine is kept: ``particles`` is not available (the
    snapshots are in snapshots.h5, :func:`sloshsph.io.read_snapshots`).  Also ``ss.open``."""
    import json
    import tomllib

    out = Path(folder)
    if not (out / "summary.json").is_file() or not (out / "probes.csv").is_file():
        raise RunFolderError(f"{out}: not a finished run's output folder (no summary.json / probes.csv)")
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    case = None
    if (out / "config.toml").is_file():
        case = resolve_case(tomllib.loads((out / "config.toml").read_text(encoding="utf-8")))

    def table(name: str) -> dict:
        return read_probes_csv(out / name) if (out / name).is_file() else {}

    events = {p.name: [] for p in case.probe if p.type == "pressure"} if case is not None else {}
    if (out / "impacts.csv").is_file():
        import csv

        with open(out / "impacts.csv", newline="", encoding="utf-8") as handle:
            for row in csv.DictReader(handle):
                events.setdefault(row["probe"], []).append({k: float(row[k]) for k in IMPACT_COLUMNS[2:]})
    return Result(out, summary, table("probes.csv"), table("forces.csv"), events, None, table("motion.csv"), case)


@dataclass
class Result:
    """What a run gives back (also when it was interrupted: see ``summary["status"]``).

    out : the output folder (None: none was written)
    summary : the ``summary.json`` dict
    series : the probe histories, ``time`` [s] and one NumPy array per probe
    force_series : the force histories (``time``, ``<body>_fx`` …), empty without forces
    motion_series : the tank's motion (``time``, ``x``, ``y`` [m], ``theta`` [deg], ``vx``, ``vy``
        [m/s], ``omega`` [deg/s]); for a structure the liquid moves, the solved motion
    events : per pressure probe, its impacts (dicts of start, time, peak, rise_time, duration,
        impulse)
    engine : the engine in its final state (``engine.particles``: the particles); None for a
        run read back by :func:`open_run`
    case : the case that ran
    """

    out: Path | None
    summary: dict
    series: dict
    force_series: dict
    events: dict
    engine: Engine | None
    motion_series: dict
    case: Case | None = None

    @cached_property
    def motion(self):
        """The tank's motion as a pandas DataFrame (the columns of motion.csv)."""
        import pandas as pd

        return pd.DataFrame({k: np.asarray(v) for k, v in self.motion_series.items()})

    @property
    def particles(self):
        """The particles at the end of the run (:class:`sloshsph.state.Particles`)."""
        if self.engine is None:
            raise AttributeError("particles: a run read back from its folder keeps no engine; its snapshots "
                                 "are in snapshots.h5 (sloshsph.io.read_snapshots)")
        return self.engine.particles

    @cached_property
    def probes(self):
        """Probe histories as a pandas DataFrame: ``time`` [s] and one column per probe."""
        import pandas as pd

        return pd.DataFrame({k: np.asarray(v) for k, v in self.series.items()})

    @cached_property
    def forces(self):
        """Force histories as a pandas DataFrame (``time``, then Fx, Fy [N/m] and Mz [N·m/m]
        of the tank and each baffle)."""
        import pandas as pd

        return pd.DataFrame({k: np.asarray(v) for k, v in self.force_series.items()})

    @cached_property
    def impacts(self):
        """One row per impact (the columns of impacts.csv) as a pandas DataFrame."""
        import pandas as pd

        threshold = self.summary.get("impact_threshold")
        rows = [{"probe": name, "threshold": threshold, **{k: ev[k] for k in IMPACT_COLUMNS[2:]}}
                for name, events in self.events.items() for ev in events]
        return pd.DataFrame(rows, columns=IMPACT_COLUMNS)


def check_memory(case: Case, threads: int) -> Estimate:
    """The run's :class:`~sloshsph.setup.Estimate`; a :class:`~sloshsph.errors.CaseError`
    naming ``particles.dx`` where it needs more memory than the machine has available."""
    est = estimate(case, threads)
    available = psutil.virtual_memory().available
    if est.memory > available:
        raise CaseError(f"particles.dx: {case.particles.dx:g} m gives ~{est.particles:.3g} particles and needs ~"
                        f"{est.memory / 2 ** 30:.3g} GiB of memory, more than the {available / 2 ** 30:.3g} GiB "
                        "available; use a larger dx (or --force to run anyway)")
    return est


def run(case: Case, out: str | Path | None = None, *, progress: bool | None = None, console=None,
        resume: bool = False, threads: int | None = None, force: bool = False, overwrite: bool = False) -> Result:
    """Run ``case`` to its end time; with ``out``, write the output folder (README, "Output
    folder").  ``resume``: continue the run in ``out`` from its newest checkpoint (the case must
    be the one in its ``config.toml``, but for a later ``time.end``: the run is extended).
    ``threads``: Numba threads for the run; None: as many as the other processes leave cores
    free, at most Numba's current count, adapted as the run goes (:mod:`sloshsph.threads`; the
    results do not depend on it).  ``force``: run even where the estimate says the run needs
    more memory than is available.  ``overwrite``: a fresh run into a folder that holds another
    run replaces it (that run's outputs are removed first); without it such a folder is refused
    (:mod:`sloshsph.run_folder`).

    Raises :class:`~sloshsph.errors.CaseError` before anything is written where the case cannot
    run (no room for its grid, not enough memory), :class:`~sloshsph.errors.OutputError` where
    ``out`` cannot be written, and :class:`~sloshsph.errors.RunFailed` (its ``result`` attribute
    holds what was gathered) after writing every output so far when the run blows up; an
    interrupted run (SIGINT/SIGTERM) writes a checkpoint and its outputs and returns with
    status "interrupted"."""
    if threads is not None:
        numba.set_num_threads(int(threads))
    governor = ThreadGovernor(most=numba.get_num_threads()) if threads is None else None
    if force:
        estimate(case, numba.get_num_threads())  # the grid's check still applies
    else:
        check_memory(case, numba.get_num_threads())
    out = Path(out) if out is not None else None
    if out is not None and out.exists() and not out.is_dir():
        raise OutputError(f"--output: {out} exists and is not a folder")
    if out is not None and not resume and out.is_dir():
        refuse_or_clear(out, overwrite)  # refused (or cleared) before anything compiles
    run_id = (folder_run_id(out) if resume else new_run_id()) if out is not None else None
    config_text = case_to_toml(case)

    def snapshot_writer(keep_first):
        return SnapshotWriter(out / "snapshots.h5", {"case": case.case.name, "version": __version__},
                              keep_first=keep_first)

    snapshots = snapshot_writer if out is not None and case.output.snapshots else None

    def start():
        if out is None:
            return
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            raise output_error(out, err, "create") from None
        try:
            atomic_write_text(out / "config.toml", config_text)
            if not resume:
                write_run_id(out, run_id, case.case.name)
        except OSError as err:
            (out / "config.toml.tmp").unlink(missing_ok=True)
            raise output_error(out, err, "write to") from None

    sim = simulate(case, out, progress=progress, console=console, resume=resume, snapshots=snapshots,
                   on_start=start, governor=governor, run_id=run_id)
    series = probe_series(sim)
    events = impact_events(case, series)
    checkpoint = NO_CHECKPOINT
    if out is not None and (sim.checkpoint is not None or (out / "checkpoints").is_dir()):
        newest = sorted((out / "checkpoints").glob("checkpoint-*.npz"))
        checkpoint = str(newest[-1].relative_to(out)) if newest else None
    summary = summarize(sim, events, checkpoint)
    if run_id is not None:
        summary["run_id"] = run_id
    if governor is not None:  # the largest count it could take, and the steps at each it took
        summary["threads"] = governor.most
        summary["thread_steps"] = {str(k): v for k, v in sorted(governor.steps_at.items())}
    result = Result(out, summary, series, force_series(sim), events, sim.parts.engine, motion_series(sim), case)
    if out is not None:
        try:
            write_outputs(result, sim)
        except OSError as err:
            raise output_error(err.filename or out, err) from None
    if sim.status == "failed":
        err = RunFailed(sim.error)
        err.result = result
        raise err
    return result


def write_outputs(result: Result, sim) -> None:
    """probes.csv, forces.csv, motion.csv, impacts.csv, the figures, the ParaView files, summary.json and
    report.html of a run into its folder."""
    # the figures' modules load matplotlib (~30 MiB and ~0.4 s): only a run that draws them
    # pays for it, and only once its time loop is over
    from .plots import write_run_plots
    from .report import write_report
    from .vtk import write_vtk

    out, case = result.out, sim.case
    write_probes_csv(out / "probes.csv", sim.parts.probes.names, sim.loop.times, sim.loop.rows)
    if sim.parts.forces is not None:
        write_probes_csv(out / "forces.csv", sim.parts.forces.names, sim.loop.times, sim.loop.force_rows)
    write_probes_csv(out / "motion.csv", list(motion_columns(case.derived.dim)), sim.loop.times, sim.loop.motion_rows)
    write_impacts_csv(out / "impacts.csv", result.events, case.derived.impact_threshold)
    if case.output.plots:
        write_run_plots(out, case, result.series, result.events, result.motion_series)
    if case.output.vtk and case.output.snapshots:
        write_vtk(out, case)
    write_json(out / "summary.json", result.summary)
    if case.output.report:
        write_report(out)
