"""Parameter studies: one case run over a grid or zipped lists of case keys, spread over a
Dask cluster (a local one on every core by default).

A study file::

    [study]
    base = "kishev-2006"             # built-in case or case file (relative to the study file)
    metrics = ["peak", "max_elevation", "max_force", "leaked_particles", "wall_seconds"]

    [study.grid]                     # Cartesian product
    "fill.0.depth" = [0.06, 0.09, 0.12]
    "motion.period" = [1.0, 1.2, 1.4]

    [study.zip]                      # lists of equal length, taken together
    "case.description" = ["none", "vertical 0.1 m"]
    baffle = [[], [{shape = "vertical", x = 0.3, height = 0.1, thickness = 0.006}]]

    [study.set]                      # fixed overrides of every run
    "time.end" = 4.0

``metrics_from = 1.0`` in ``[study]`` takes the probe and force metrics over t ≥ 1 s only (a
weakly-compressible start rings acoustically for ~0.1 s, and that spike can be the largest
pressure of a gently sloshing tank).

Each run writes ``OUT/runs/run-NNNN`` (as ``sloshsph run`` does) and, last, its ``run.json``
(parameters, status, metrics), which is what ``--resume`` checks.  ``OUT/results.csv`` (and
``results.parquet`` with pyarrow): one row per run — ``run``, one column per varied key, the
metric columns, ``status``, ``error`` — rewritten after every finished run.

Metrics (a group name expands to one column per probe or body, ``peak`` → ``peak.P1`` …; a
column name picks one):

* ``peak.<probe>`` — largest pressure at a pressure probe [Pa];
* ``impulse.<probe>`` — pressure impulse ∫p dt of that probe's largest impact [Pa·s]
  (Peregrine 2003; impacts as in ``impacts.csv``, 0 without one);
* ``max_elevation.<gauge>`` — highest free surface at an elevation gauge [m];
* ``max_rise.<gauge>`` — that height less the gauge's reading at t = 0 (the run-up above the
  still water) [m], the response a resonance map compares across fill depths;
* ``max_force.<body>`` — largest |F| = sqrt(Fx² + Fy²) of the fluid on the tank or a baffle
  (``tank``, ``baffle0`` …) [N/m];
* ``max_dynamic_force.<body>`` — largest |F − F_rest|, F_rest the body's mean force over the
  still start (before ``loads_from``): the load less the liquid's weight at rest [N/m];
* ``peak_panel.<panel>`` — largest mean pressure over a ``[[panel]]`` [Pa];
* ``leaked_particles``, ``spilled_particles``, ``wall_seconds``, ``steps``, ``particles``.

A run's result does not depend on its Numba thread count, and its time loop always runs
kernels loaded from Numba's cache (:func:`sloshsph.simulation._ready`), so each run of a study
gives what ``sloshsph run`` gives, to the last bit.
"""

from __future__ import annotations

import contextlib
import copy
import csv
import io
import itertools
import json
import math
import os
import signal
import time
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import tomllib

import numpy as np

from .api import run as run_case
from .config import PRESSURE_PROBES, load_case_dict, set_path
from .panels import max_dynamic_force, panel_specs
from .errors import CaseError, RunFailed, StudyError
from .io import atomic_write_text
from .plots import plot_study
from .setup import body_names, resolve_case


# metric groups → how to read them from a finished run (see the module docstring)
METRIC_GROUPS = ("peak", "impulse", "max_elevation", "max_rise", "max_force", "peak_panel", "max_dynamic_force")
METRIC_SCALARS = ("leaked_particles", "spilled_particles", "wall_seconds", "steps", "particles")
# the tank's motion (motion.csv; for a structure the liquid moves, its response): the largest
# |θ| [deg], |x|, |y| [m] over the metrics' window, and a free decay's damping ratio [-]; in 3D
# sway is y and heave z (the six_dof names), with surge x and the three angles
METRIC_MOTION = {"max_roll": "theta", "max_sway": "x", "max_heave": "y", "damping_ratio": None,
                 "max_surge": None, "max_pitch": None, "max_yaw": None}
METRIC_MOTION_3D = {"max_roll": "roll", "max_sway": "y", "max_heave": "z", "damping_ratio": None,
                    "max_surge": "x", "max_pitch": "pitch", "max_yaw": "yaw"}
METRIC_ALIASES = {"leaked": "leaked_particles", "wall_time": "wall_seconds", "spilled": "spilled_particles"}
STUDY_KEYS = {"base", "grid", "zip", "set", "metrics", "metrics_from", "name", "description"}
DEFAULT_METRICS = ["peak", "impulse", "max_elevation", "max_rise", "max_force", "leaked_particles", "wall_seconds"]
RUN_FILE = "run.json"


@dataclass
class RunSpec:
    index: int
    name: str
    params: dict[str, Any]


@dataclass
class Study:
    name: str
    description: str
    base: str
    base_data: dict
    grid: dict[str, list]
    zipped: dict[str, list]
    fixed: dict[str, Any]
    metrics: list[str]             # metric column names, expanded
    runs: list[RunSpec] = field(default_factory=list)
    cases: list = field(default_factory=list)  # each run's resolved case, in run order
    metrics_from: float = 0.0

    @property
    def keys(self) -> list[str]:
        """The varied keys: zipped ones first, then the grid's, in file order."""
        return [*self.zipped, *self.grid]

    def case_data(self, run: RunSpec) -> dict:
        data = copy.deepcopy(self.base_data)
        for key, value in {**self.fixed, **run.params}.items():
            set_path(data, key, copy.deepcopy(value))
        return data

    def fingerprint(self) -> str:
        """What must not change between a study and its ``--resume``."""
        return json.dumps({"base": self.base_data, "grid": self.grid, "zip": self.zipped,
                           "set": self.fixed, "metrics": self.metrics, "metrics_from": self.metrics_from},
                          sort_keys=True, default=str)


# --------------------------------------------------------------------------------------------
def builtin_study_names() -> list[str]:
    folder = resources.files("sloshsph") / "studies"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


def read_table_file(source: str | Path, section: str, builtins: str) -> tuple[dict, Path | None, str]:
    """The ``[section]`` table of a study or design file (a TOML path, or a built-in one's name
    in the package folder ``builtins``), the file's folder (None: built-in) and its name."""
    path = Path(source)
    if path.suffix == ".toml" or path.exists():
        if not path.is_file():
            raise StudyError(f"{section}: file {str(source)!r} not found")
        text, folder, name = path.read_text(encoding="utf-8"), path.resolve().parent, path.stem
    else:
        candidate = resources.files("sloshsph") / builtins / f"{source}.toml"
        if not candidate.is_file():
            known = sorted(p.name[:-5] for p in (resources.files("sloshsph") / builtins).iterdir()
                           if p.name.endswith(".toml"))
            raise StudyError(f"{section}: {str(source)!r} is neither a TOML file nor a built-in {section} "
                             f"({', '.join(known)})")
        text, folder, name = candidate.read_text(encoding="utf-8"), None, str(source)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise StudyError(f"{section}: {source} is not valid TOML: {err}") from None
    table = data.get(section)
    if not isinstance(table, dict):
        raise StudyError(f"{section}: the file has no [{section}] table")
    extra = sorted(set(data) - {section})
    if extra:
        raise StudyError(f"{extra[0]}: unknown key (a {section} file has only the [{section}] table)")
    return table, folder, name


def load_study(source: str | Path) -> Study:
    """Read and check a study (built-in name or TOML path); every run's case is resolved here,
    so a bad key fails before anything runs."""
    table, folder, file_name = read_table_file(source, "study", "studies")
    unknown = sorted(set(table) - STUDY_KEYS)
    if unknown:
        raise StudyError(f"study.{unknown[0]}: unknown key (known: {', '.join(sorted(STUDY_KEYS))})")
    base, base_data = load_base(table, folder, "study")

    grid = _table(table, "grid")
    zipped = _table(table, "zip")
    fixed = _table(table, "set")
    for key, values in [*grid.items(), *zipped.items()]:
        section = "grid" if key in grid else "zip"
        if not isinstance(values, list):
            raise StudyError(f"study.{section}.{key}: expected a list of values, got {values!r}")
        if not values:
            raise StudyError(f"study.{section}.{key}: empty list of values")
    if not grid and not zipped:
        raise StudyError("study: nothing to vary; give [study.grid] (key = list of values) or [study.zip]")
    both = sorted(set(grid) & set(zipped) | (set(fixed) & (set(grid) | set(zipped))))
    if both:
        raise StudyError(f"study: key {both[0]!r} is given twice (grid, zip, set)")
    lengths = {key: len(v) for key, v in zipped.items()}
    if len(set(lengths.values())) > 1:
        listed = ", ".join(f"{k}: {n}" for k, n in lengths.items())
        raise StudyError(f"study.zip: the lists must have equal lengths ({listed})")

    name = table.get("name") or file_name
    study = Study(name=str(name), description=str(table.get("description", "")), base=base,
                  base_data=base_data, grid=grid, zipped=zipped, fixed=fixed, metrics=[])
    study.runs = _expand(study)
    cases = []
    for run in study.runs:
        try:
            cases.append(resolve_case(study.case_data(run)))
        except CaseError as err:
            where = ", ".join(f"{k} = {_label(v)}" for k, v in run.params.items())
            raise StudyError(f"{err} (study run {run.name}: {where})") from None
    study.cases = cases
    study.metrics = expand_metrics(table.get("metrics", DEFAULT_METRICS), cases)
    start = table.get("metrics_from", 0.0)
    if isinstance(start, bool) or not isinstance(start, (int, float)) or not math.isfinite(start) or start < 0:
        raise StudyError(f"study.metrics_from: expected a time ≥ 0 [s], got {start!r}")
    study.metrics_from = float(start)
    return study


def load_base(table: dict, folder: Path | None, section: str) -> tuple[str, dict]:
    """A study's or design's ``base``: its name and the case dict it names (a built-in case,
    or a case file relative to the study file's ``folder``)."""
    base = table.get("base")
    if not isinstance(base, str) or not base:
        raise StudyError(f'{section}.base: required, a built-in case name or a case file ("base = \\"kishev-2006\\"")')
    base_source: str | Path = base
    if folder is not None and (base.endswith(".toml") or (folder / base).exists()):
        base_source = folder / base
    return base, load_case_dict(base_source)


def _table(table: dict, key: str) -> dict:
    value = table.get(key, {})
    if not isinstance(value, dict):
        raise StudyError(f"study.{key}: expected a table ([study.{key}]), got {value!r}")
    return value


def _expand(study: Study) -> list[RunSpec]:
    """Zipped rows × the grid's Cartesian product, in that nesting order."""
    n_zip = len(next(iter(study.zipped.values()))) if study.zipped else 1
    rows = []
    grid_keys = list(study.grid)
    for k in range(n_zip):
        zrow = {key: values[k] for key, values in study.zipped.items()}
        for combo in itertools.product(*(study.grid[key] for key in grid_keys)):
            rows.append({**zrow, **dict(zip(grid_keys, combo))})
    width = max(4, len(str(len(rows) - 1)))
    return [RunSpec(i, f"run-{i:0{width}d}", params) for i, params in enumerate(rows)]


def expand_metrics(requested: Any, cases: list) -> list[str]:
    """Metric names (groups, columns, aliases) → the metric columns, checked against the cases."""
    if isinstance(requested, str):
        requested = [requested]
    if not isinstance(requested, list) or not requested or not all(isinstance(m, str) for m in requested):
        raise StudyError("study.metrics: expected a non-empty list of metric names, "
                         f"e.g. {DEFAULT_METRICS}")
    available = {group: set() for group in METRIC_GROUPS}
    for case in cases:
        available["peak_panel"].update(name for name, _ in panel_specs(case))
        for probe in case.probe:
            if probe.type in PRESSURE_PROBES:
                available["peak"].add(probe.name)
                available["impulse"].add(probe.name)
            elif probe.type == "elevation":
                available["max_elevation"].add(probe.name)
                available["max_rise"].add(probe.name)
        if case.output.forces:
            available["max_force"].update(body_names(case))
            available["max_dynamic_force"].update(body_names(case))
    ordered = {g: _ordered(cases, g, available[g]) for g in available}
    columns: list[str] = []
    for name in requested:
        name = METRIC_ALIASES.get(name, name)
        if name in METRIC_SCALARS or name in METRIC_MOTION:
            picked = [name]
        elif name in METRIC_GROUPS:
            picked = [f"{name}.{item}" for item in ordered[name]]
        elif name.split(".", 1)[0] in METRIC_GROUPS:
            group, item = name.split(".", 1)
            if item not in available[group]:
                have = ", ".join(ordered[group]) or "none in these cases"
                raise StudyError(f"study.metrics: {name!r}: no {group} source {item!r} (have: {have})")
            picked = [name]
        else:
            known = ", ".join([*METRIC_GROUPS, *METRIC_SCALARS, *METRIC_MOTION])
            raise StudyError(f"study.metrics: unknown metric {name!r} (known: {known})")
        columns += [c for c in picked if c not in columns]
    return columns


def _ordered(cases, group, names):
    """Probe/body names in the order of the first case that has them."""
    seen = []
    for case in cases:
        if group in ("max_force", "max_dynamic_force"):
            items = body_names(case) if case.output.forces else []
        elif group == "peak_panel":
            items = [name for name, _ in panel_specs(case)]
        else:
            kind = "elevation" if group in ("max_elevation", "max_rise") else "pressure"
            items = [p.name for p in case.probe if p.type == kind]
        seen += [i for i in items if i in names and i not in seen]
    return seen


# --------------------------------------------------------------------------------------------
def metrics_of(result, columns: list[str], start: float = 0.0) -> dict[str, float]:
    """The metric columns of one finished run (:class:`~sloshsph.simulation.RunResult`),
    the probe and force metrics over t ≥ ``start`` [s] (``[study] metrics_from``)."""
    s = result.summary
    times = np.asarray(result.series.get("time", []), float)
    window = times >= start - 1e-12
    out: dict[str, float] = {}
    for column in columns:
        if column in METRIC_SCALARS:
            out[column] = float(s["particles_fluid"] + s["particles_boundary"]) if column == "particles" \
                else float(s[column])
            continue
        if column in METRIC_MOTION:
            motion = result.motion_series
            name = (METRIC_MOTION if "theta" in motion else METRIC_MOTION_3D)[column]
            if column == "damping_ratio":
                value = s.get("damping_ratio")
                out[column] = math.nan if value is None else float(value)
            elif name is None:  # a 3D motion's metric of a 2D run
                out[column] = math.nan
            else:
                mt = np.asarray(motion.get("time", []), float)
                keep = mt >= start - 1e-12
                out[column] = float(np.max(np.abs(np.asarray(motion[name])[keep]))) if keep.any() else math.nan
            continue
        group, item = column.split(".", 1)
        value = math.nan
        series = np.asarray(result.series.get(item, []), float)
        if group in ("peak", "max_elevation", "peak_panel") and series.size and window.any():
            value = float(np.max(series[window]))
        elif group == "impulse" and item in result.events:
            events = [e for e in result.events[item] if e["time"] >= start - 1e-12]
            value = max(events, key=lambda e: e["peak"])["impulse"] if events else 0.0
        elif group == "max_rise" and series.size and window.any():
            value = float(np.max(series[window]) - series[0])
        elif group == "max_dynamic_force" and result.force_series:
            value = max_dynamic_force(result.force_series, item, float(s.get("loads_from") or 0.0), start)
        elif group == "max_force" and result.force_series:
            fx, fy = result.force_series.get(f"{item}_fx"), result.force_series.get(f"{item}_fy")
            fz = result.force_series.get(f"{item}_fz")  # 3D
            if fx is not None and len(fx) and window.any():
                size = np.hypot(fx, fy) if fz is None else np.sqrt(fx * fx + fy * fy + fz * fz)
                value = float(np.max(size[window]))
        out[column] = math.nan if value is None else float(value)
    return out


def run_one(case_data: dict, out_dir: str, run_name: str, params: dict, columns: list[str],
            threads: int | dict | None = None, metrics_from: float = 0.0, evaluate=None) -> dict:
    """Run one case of a study (on a Dask worker or here) and return its row.

    ``threads``: Numba threads for this run; a dict {host: worker threads on that host} lets
    each worker take its share of its own machine's cores, and None all of them — both adapted
    to the load as the run goes (:mod:`sloshsph.threads`); a count is kept as it is.  A run that fails (blow-up, bad
    input, any error) returns a row with status "failed" and the error; only an interrupt
    propagates.  ``run.json`` is written last, atomically: the run is complete when it exists.
    ``evaluate``: a custom evaluator ``evaluate(case_data, folder) -> {column: value}`` called
    instead of the simulation, once the case has resolved (``sloshsph optimize``'s ``runner``
    hook); a column it leaves out is NaN.
    """
    import numba

    _set_threads(numba, threads)
    folder = Path(out_dir)
    folder.mkdir(parents=True, exist_ok=True)
    row: dict[str, Any] = {"run": run_name, "params": params, "status": "completed", "error": "",
                           "metrics": {c: math.nan for c in columns}}
    start = time.perf_counter()
    try:
        case = resolve_case(case_data)
        if evaluate is not None:
            values = evaluate(copy.deepcopy(case_data), folder)
            row["metrics"] = {c: as_number(values.get(c, math.nan)) for c in columns}
        else:
            # a count the user gave is kept; the default share of the machine adapts to the load
            # the study owns its run folders: one left incomplete is run again from its start
            result = run_case(case, folder, progress=False, threads=threads if isinstance(threads, int) else None,
                              overwrite=True)
            if result.summary["status"] == "interrupted":
                raise KeyboardInterrupt
            row["metrics"] = metrics_of(result, columns, metrics_from)
    except KeyboardInterrupt:
        raise
    except RunFailed as err:
        row["status"], row["error"] = "failed", str(err)
    except Exception as err:  # noqa: BLE001 — a study records any failure and goes on
        row["status"], row["error"] = "failed", f"{type(err).__name__}: {err}"
    row["task_seconds"] = time.perf_counter() - start
    row["threads"] = numba.get_num_threads()
    write_run_file(folder, row)
    return row


def as_number(value) -> float:
    """A metric value as a float (None and what is not a number: NaN)."""
    try:
        return math.nan if value is None or isinstance(value, bool) else float(value)
    except (TypeError, ValueError):
        return math.nan


def _set_threads(numba, threads) -> None:
    if isinstance(threads, dict):
        host = _worker_host()
        share = threads.get(host, 1)
        threads = max(1, (os.cpu_count() or 1) // max(1, share))
    if threads:
        numba.set_num_threads(max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS)))


def _worker_host() -> str | None:
    try:
        from distributed import get_worker

        return _host_of(get_worker().address)
    except (ImportError, ValueError):
        return None


def _host_of(address: str) -> str:
    return address.split("://", 1)[-1].rsplit(":", 1)[0]


def write_run_file(folder: Path, row: dict) -> None:
    atomic_write_text(folder / RUN_FILE, json.dumps(_jsonable(row), indent=1) + "\n")


def _jsonable(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_jsonable(v) for v in value]
    return value


def read_run_file(folder: Path) -> dict | None:
    try:
        row = json.loads((folder / RUN_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    row["metrics"] = {k: math.nan if v is None else v for k, v in row.get("metrics", {}).items()}
    return row


# --------------------------------------------------------------------------------------------
def _label(value: Any) -> str:
    """A table cell for a parameter value: numbers and strings as they are, lists and tables
    (e.g. a whole ``baffle`` list) as compact JSON."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float, str)):
        return str(value)
    return json.dumps(value, separators=(",", ":"), sort_keys=True)


def results_header(study: Study) -> list[str]:
    return ["run", *study.keys, *study.metrics, "status", "error"]


def write_results(study: Study, rows: dict[str, dict], out: Path) -> Path:
    """results.csv (and results.parquet with pyarrow) of the runs done so far, in run order;
    written to a temporary file and renamed."""
    header = results_header(study)
    records = []
    for run in study.runs:
        row = rows.get(run.name)
        if row is None:
            continue
        metrics = row.get("metrics", {})
        records.append([run.name, *(run.params[k] for k in study.keys),
                        *(metrics.get(c, math.nan) for c in study.metrics),
                        row.get("status", ""), row.get("error", "")])
    return write_table(out, "results", header, records)


def write_table(out: Path, stem: str, header: list[str], records: list[list]) -> Path:
    """``OUT/<stem>.csv`` (written to a temporary file and renamed) and, with pyarrow,
    ``<stem>.parquet``: a study's results or a design's trials."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    for rec in records:
        writer.writerow([_cell(v) for v in rec])
    path = out / f"{stem}.csv"
    atomic_write_text(path, buffer.getvalue())
    _write_parquet(out / f"{stem}.parquet", header, records)
    return path


def _cell(value: Any) -> str:
    if isinstance(value, float):
        return "" if math.isnan(value) else f"{value:.8g}"
    return _label(value)


def _write_parquet(path: Path, header: list[str], records: list[list]) -> None:
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return
    columns = {}
    for k, name in enumerate(header):
        values = [rec[k] for rec in records]
        if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
            columns[name] = [float(v) for v in values]
        else:
            columns[name] = [_label(v) for v in values]
    tmp = path.with_name(path.name + ".tmp")
    pq.write_table(pa.table(columns), tmp)
    os.replace(tmp, path)


def read_results(path: Path) -> list[dict[str, str]]:
    with open(path, newline="", encoding="utf-8") as handle:
        return list(csv.DictReader(handle))


# --------------------------------------------------------------------------------------------
@dataclass
class StudyOutcome:
    out: Path
    rows: dict[str, dict]
    ran: list[str]             # runs done by this call
    skipped: list[str]         # runs already complete (--resume)
    interrupted: bool
    wall_seconds: float
    figures: list[Path]

    @property
    def failed(self) -> list[str]:
        return [name for name, row in self.rows.items() if row.get("status") != "completed"]


def prepare_output(study: Study, out: Path, resume: bool) -> dict[str, dict]:
    """Create or check the study folder; the rows of runs already complete (``resume``)."""
    stamp = out / "study.json"
    done: dict[str, dict] = {}
    if stamp.exists():
        try:
            previous = json.loads(stamp.read_text(encoding="utf-8"))
        except ValueError:
            previous = {}
        if not resume:
            raise StudyError(f"--output: {out} already holds a study; add --resume to finish it, "
                             "or choose another folder")
        if previous.get("fingerprint") != study.fingerprint():
            raise StudyError(f"--resume: the study in {out} is not this one (its base, grid, zip, set "
                             "or metrics differ); choose another folder")
        done = completed_runs(study, out)
    elif out.exists() and not out.is_dir():
        raise StudyError(f"--output: {out} exists and is not a folder")
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(stamp, json.dumps({"name": study.name, "description": study.description,
                                         "base": study.base, "runs": len(study.runs),
                                         "keys": study.keys, "metrics": study.metrics,
                                         "fingerprint": study.fingerprint()}, indent=1) + "\n")
    return done


def completed_runs(study: Study, out: Path) -> dict[str, dict]:
    """The rows of the runs whose folder says they completed, with this study's parameters."""
    done = {}
    for run in study.runs:
        row = read_run_file(out / "runs" / run.name)
        if row and row.get("status") == "completed" and row.get("params") == _jsonable(run.params):
            done[run.name] = row
    return done


def run_study(study: Study, out: str | Path, *, scheduler: str | None = None, workers: int | None = None,
              threads: int | None = None, resume: bool = False, serial: bool = False,
              progress: bool = True, console=None, plots: bool = True) -> StudyOutcome:
    """Run every run of ``study`` not yet complete; see the module docstring.

    ``scheduler``: address of a running Dask scheduler; otherwise a ``LocalCluster`` of
    ``workers`` processes (default: one per core) on 127.0.0.1, or, with ``serial``, one run
    after another in this process.  ``threads``: Numba threads per run (default: the cores of
    a worker's machine divided by the worker threads there).  Ctrl-C / SIGTERM stop the study:
    the completed runs and ``results.csv`` stay, ``--resume`` finishes the rest.
    """
    out = Path(out)
    rows = prepare_output(study, out, resume)
    skipped = list(rows)
    todo = [run for run in study.runs if run.name not in rows]
    ran: list[str] = []
    start = time.perf_counter()
    bar = _StudyProgress(len(study.runs), len(skipped), console) if progress else None
    interrupted = False
    previous_term = _term_as_interrupt()
    try:
        if todo:
            if serial:
                _run_serial(study, out, todo, rows, ran, threads, bar)
            else:
                _run_dask(study, out, todo, rows, ran, scheduler, workers, threads, bar)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        signal.signal(signal.SIGTERM, previous_term)
        if bar is not None:
            bar.close()
        # a run may have finished on its worker while the study was being stopped
        rows.update({name: row for name, row in completed_runs(study, out).items() if name not in rows})
        write_results(study, rows, out)
    figures = []
    if plots and not interrupted:
        figures = plot_study(out, study, rows)
    return StudyOutcome(out, rows, ran, skipped, interrupted, time.perf_counter() - start, figures)


def _term_as_interrupt():
    """SIGTERM handled like Ctrl-C (a batch system's kill): finish cleanly, keep results."""
    def handler(signum, frame):
        raise KeyboardInterrupt

    try:
        return signal.signal(signal.SIGTERM, handler)
    except ValueError:  # not the main thread
        return signal.getsignal(signal.SIGTERM)


def _record(study: Study, out: Path, rows: dict, ran: list, row: dict, bar) -> None:
    rows[row["run"]] = row
    ran.append(row["run"])
    folder = out / "runs" / row["run"]
    if read_run_file(folder) is None:  # a remote worker without a shared folder
        folder.mkdir(parents=True, exist_ok=True)
        write_run_file(folder, row)
    write_results(study, rows, out)
    if bar is not None:
        bar.finished(row["status"] == "completed")


def _run_serial(study, out, todo, rows, ran, threads, bar) -> None:
    for run in todo:
        if bar is not None:
            bar.running(1)
        row = run_one(study.case_data(run), str(out / "runs" / run.name), run.name, run.params,
                      study.metrics, threads, study.metrics_from)
        _record(study, out, rows, ran, row, bar)


@contextlib.contextmanager
def dask_client(scheduler: str | None = None, workers: int | None = None):
    """A Dask client: of the running scheduler at ``scheduler``, or of a ``LocalCluster`` of
    ``workers`` single-threaded processes (default: one per core) on 127.0.0.1, closed (with
    the local cluster) on exit.  Shared by ``sweep`` and ``optimize``."""
    import logging

    from distributed import Client, LocalCluster

    cluster = None
    if scheduler:
        try:
            client = Client(scheduler, timeout="20s")
        except (OSError, TimeoutError) as err:
            raise StudyError(f"--scheduler: cannot reach a Dask scheduler at {scheduler} ({err})") from None
    else:
        n = workers or os.cpu_count() or 1
        # no dashboard; the scheduler's own HTTP server (health, metrics) on a free port: on its
        # default 8787 a second study at once made Dask warn "Port 8787 is already in use".
        # Dask's own logs only at CRITICAL: a run's failure is the study's row, and at a stop
        # (Ctrl-C, SIGTERM) a worker whose heartbeat met the closed scheduler logged its
        # traceback at ERROR (seen once in CI, 2026-12-22)
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1",
                               dashboard_address=None, scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
                               silence_logs=logging.CRITICAL)
        client = Client(cluster)
    try:
        yield client
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def worker_slots(client) -> int:
    """The tasks the cluster runs at once (its workers' threads)."""
    return sum(w.get("nthreads", 1) for w in client.scheduler_info().get("workers", {}).values()) or 1


def _run_dask(study, out, todo, rows, ran, scheduler, workers, threads, bar) -> None:
    with dask_client(scheduler, workers) as client:
        _run_on(client, study, out, todo, rows, ran, threads, bar)


def _run_on(client, study, out, todo, rows, ran, threads, bar) -> None:
    from distributed import as_completed

    try:
        if threads is None:
            threads = _threads_by_host(client)
        futures = {}
        for run in todo:
            future = client.submit(run_one, study.case_data(run), str((out / "runs" / run.name).resolve()),
                                   run.name, run.params, study.metrics, threads, study.metrics_from, pure=False,
                                   key=f"sloshsph-{study.name}-{run.name}-{os.getpid()}-{time.time_ns()}")
            futures[future] = run
        slots = worker_slots(client)
        if bar is not None:
            bar.running(min(slots, len(todo)))
        for future in as_completed(futures):
            run = futures[future]
            try:
                row = future.result()
            except Exception as err:  # noqa: BLE001 — a lost worker (KilledWorker) or a task error
                row = {"run": run.name, "params": run.params, "status": "failed",
                       "error": f"{type(err).__name__}: {err}",
                       "metrics": {c: math.nan for c in study.metrics}}
            _record(study, out, rows, ran, row, bar)
            if bar is not None:
                bar.running(min(slots, len(todo) - len(ran)))
    finally:
        try:
            client.cancel(list(futures)) if "futures" in locals() else None
        except Exception:  # noqa: BLE001 — shutting down anyway
            pass


def _threads_by_host(client) -> dict[str, int]:
    """{host: worker threads there}: each run takes cores/threads of its machine."""
    hosts: dict[str, int] = {}
    for address, info in client.scheduler_info().get("workers", {}).items():
        host = _host_of(address)
        hosts[host] = hosts.get(host, 0) + int(info.get("nthreads", 1))
    return hosts


class _StudyProgress:
    """A rich progress bar over runs: done / running / failed, elapsed, ETA."""

    def __init__(self, total: int, done: int, console=None):
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, \
            TimeRemainingColumn

        self.failed = 0
        self.progress = Progress(TextColumn("[bold]runs"), BarColumn(), MofNCompleteColumn(),
                                 TextColumn("{task.fields[running]} running, {task.fields[failed]} failed"),
                                 TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn(),
                                 console=console)
        self.progress.start()
        self.task = self.progress.add_task("study", total=total, completed=done, running=0, failed=0)

    def running(self, n: int) -> None:
        self.progress.update(self.task, running=n)

    def finished(self, ok: bool) -> None:
        if not ok:
            self.failed += 1
        self.progress.update(self.task, advance=1, failed=self.failed)

    def close(self) -> None:
        self.progress.stop()
