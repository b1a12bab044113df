"""Design optimisation: search case keys for the design that minimises (or maximises) study
metrics, with Optuna's ask-and-tell interface (Akiba et al. 2019), trials spread over the same
Dask cluster as :mod:`sloshsph.sweep` and run by its :func:`~sloshsph.sweep.run_one`.

A design file::

    [design]
    base = "kishev-2006"               # built-in case or case file (relative to the design file)
    minimize = ["peak.left_20mm", "max_force.baffle0"]   # objectives: study metric columns
    maximize = []                      # optional, objectives to maximise
    constraints = ["max_force.baffle0 <= 40", "baffle.0.x + baffle.0.height <= 0.6"]
    metrics = ["max_elevation"]        # optional, further columns of trials.csv
    metrics_from = 1.0                 # as in [study]: metrics over t ≥ 1 s
    trials = 24                        # the budget (--trials overrides it)
    wall_time = "2h"                   # optional: no trial starts later ("90min", "45s", seconds)
    seed = 0                           # the sampler's seed (default 0)
    sampler = "tpe"                    # tpe | nsga2 | gp | random (default tpe; nsga2 for several)
    population = 8                     # nsga2: trials per generation (default budget / 4, 4 … 50)
    runner = "package.module:function" # optional: f(case, folder) -> {metric: value} instead

    [design.parameters]                # the search space: case keys as --set takes them
    "baffle.0.height" = {low = 0.02, high = 0.2}                # float, uniform
    "baffle.0.x" = {low = 0.1, high = 0.5, step = 0.01}         # float on a grid
    "fluid.viscosity" = {low = 1e-6, high = 1e-3, log = true}   # log-uniform
    "fill.1.depth" = {low = 1, high = 5, type = "int"}          # integer (also from integer bounds)
    "baffle.0.shape" = ["vertical", "arrow", "perforated"]      # categorical

    [design.set]                       # fixed overrides of every trial, as [study.set]

A constraint is ``TERMS OP NUMBER`` (OP one of ``<= >= < >``; terms metric columns or numeric
parameters with optional factors, joined by `` + `` / `` - ``); one on parameters only is
checked before the trial runs.  A trial ends ``completed``, ``infeasible``, ``failed``,
``refused``, ``duplicate`` or ``interrupted``.  OUT holds ``journal.log`` (Optuna's
JournalStorage: ``--resume`` continues it), ``runs/trial-NNNN/``, ``trials.csv``, ``best.toml``,
``history.png``, ``pareto.png``, ``importances.png``, ``report.html`` and ``design.json``.  What
each status and output means, and how resuming works: the docs' "Studies, ensembles and
optimisation" page, "Design optimisation".

Samplers: TPE (Bergstra et al. 2011; MOTPE for several objectives), NSGA-II (Deb et al. 2002),
Optuna's Gaussian process (``gp``, needs PyTorch, not installed); importances by PED-ANOVA
(Watanabe et al. 2023).  References: Akiba, Sano, Yanase, Ohta, Koyama (2019) KDD '19,
2623–2631; Bergstra, Bardenet, Bengio, Kégl (2011) NeurIPS 24; Deb, Pratap, Agarwal, Meyarivan
(2002) IEEE Trans. Evol. Comput. 6(2):182–197; Watanabe, Bansal, Hutter (2023) IJCAI '23,
4389–4396.
"""

from __future__ import annotations

import contextlib
import copy
import csv
import html
import importlib
import importlib.util
import json
import math
import os
import re
import signal
import sys
import time
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from .config import case_to_toml, parse_override, set_path, validate_case
from .errors import CaseError, StudyError
from .io import atomic_write_text
from .setup import resolve_case
from .sweep import (_jsonable, _label, _term_as_interrupt, _threads_by_host, as_number, dask_client, expand_metrics,
                    load_base, read_run_file, read_table_file, run_one, worker_slots, write_run_file, write_table)

DESIGN_KEYS = {"base", "name", "description", "parameters", "set", "minimize", "maximize", "constraints",
               "metrics", "metrics_from", "trials", "wall_time", "seed", "sampler", "population", "runner"}
PARAMETER_KEYS = {"low", "high", "type", "log", "step"}
SAMPLERS = ("tpe", "nsga2", "gp", "random")
# what counts in the budget: the trials that ran
RAN = ("completed", "infeasible", "failed")
STUDY_NAME = "design"
JOURNAL = "journal.log"
DESIGN_FILE = "design.json"
MIN_IMPORTANCE_TRIALS = 5


# --------------------------------------------------------------------------------------------
# the design file
# --------------------------------------------------------------------------------------------
@dataclass
class Parameter:
    """One dimension of the search space: a float or integer range, or categorical choices."""

    key: str
    kind: str                       # "float", "int" or "categorical"
    low: float | int | None = None
    high: float | int | None = None
    log: bool = False
    step: float | int | None = None
    choices: list | None = None

    def distribution(self):
        """The Optuna distribution of this parameter."""
        from optuna.distributions import CategoricalDistribution, FloatDistribution, IntDistribution

        if self.kind == "categorical":
            return CategoricalDistribution(self.choices)
        if self.kind == "int":
            return IntDistribution(int(self.low), int(self.high), log=self.log, step=int(self.step or 1))
        return FloatDistribution(float(self.low), float(self.high), log=self.log, step=self.step)

    def describe(self) -> str:
        if self.kind == "categorical":
            return " | ".join(_label(c) for c in self.choices)
        extra = (", log" if self.log else "") + (f", step {self.step:g}" if self.step else "")
        return f"{self.kind} {self.low:g} … {self.high:g}{extra}"

    def spec(self) -> dict:
        return {"key": self.key, "kind": self.kind, "low": self.low, "high": self.high, "log": self.log,
                "step": self.step, "choices": self.choices}


@dataclass
class Constraint:
    """``Σ factor × name  OP  bound``; :meth:`violation` ≤ 0 where it holds (Optuna's sign)."""

    text: str
    terms: list[tuple[float, str]]
    op: str                          # "<=" or ">="
    bound: float
    on_parameters: bool              # every name a parameter: checked before the trial runs

    def violation(self, params: dict, metrics: dict) -> float:
        total = 0.0
        for factor, name in self.terms:
            value = params[name] if name in params else metrics.get(name, math.nan)
            total += factor * float(value)
        return total - self.bound if self.op == "<=" else self.bound - total


@dataclass
class Design:
    name: str
    description: str
    base: str
    base_data: dict                  # the base case with [design.set] and --set applied
    parameters: list[Parameter]
    objectives: list[str]
    directions: list[str]            # "minimize" / "maximize", one per objective
    constraints: list[Constraint]
    metrics: list[str]               # every metric column: objectives, constraint metrics, extras
    metrics_from: float = 0.0
    trials: int = 24
    wall_time: float | None = None
    seed: int = 0
    sampler: str = "tpe"
    population: int | None = None
    runner: str | None = None
    runner_paths: list[str] = field(default_factory=list)

    @property
    def keys(self) -> list[str]:
        return [p.key for p in self.parameters]

    def distributions(self) -> dict:
        return {p.key: p.distribution() for p in self.parameters}

    def case_data(self, params: dict) -> dict:
        """The merged case dict of a trial: the base (with its fixed overrides) and ``params``."""
        data = copy.deepcopy(self.base_data)
        for key, value in params.items():
            set_path(data, key, copy.deepcopy(value))
        return data

    def fingerprint(self) -> str:
        """What must not change between a design and its ``--resume`` (the budget may)."""
        return json.dumps({"base": self.base_data, "parameters": [p.spec() for p in self.parameters],
                           "objectives": self.objectives, "directions": self.directions,
                           "constraints": [c.text for c in self.constraints], "metrics": self.metrics,
                           "metrics_from": self.metrics_from, "seed": self.seed, "sampler": self.sampler,
                           "population": self.population, "runner": self.runner},
                          sort_keys=True, default=str)


def builtin_design_names() -> list[str]:
    folder = resources.files("sloshsph") / "designs"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


def load_design(source: str | Path, overrides: list | None = None) -> Design:
    """Read and check a design (built-in name or TOML path); ``overrides``: ``--set`` strings
    (or (key, value) pairs) applied to the base case of every trial.  Every mistake is a
    :class:`~sloshsph.errors.StudyError` naming the key."""
    table, folder, name = _read_design(source)
    unknown = sorted(set(table) - DESIGN_KEYS)
    if unknown:
        raise StudyError(f"design.{unknown[0]}: unknown key (known: {', '.join(sorted(DESIGN_KEYS))})")
    base, base_data = load_base(table, folder, "design")
    fixed = table.get("set", {})
    if not isinstance(fixed, dict):
        raise StudyError(f"design.set: expected a table ([design.set]), got {fixed!r}")
    parameters = _parameters(table.get("parameters"))
    keys = [p.key for p in parameters]
    for key, value in fixed.items():
        if key in keys:
            raise StudyError(f"design.set.{key}: is a parameter of the design (given twice)")
        set_path(base_data, key, copy.deepcopy(value))
    for item in overrides or []:
        key, value = item if isinstance(item, tuple) else parse_override(item)
        if key in keys:
            raise StudyError(f"--set {key}: is a parameter of the design, varied by the search")
        set_path(base_data, key, copy.deepcopy(value))
    try:
        base_case = resolve_case(copy.deepcopy(base_data))
    except CaseError as err:
        raise StudyError(f"{err} (the design's base case, with [design.set] and --set)") from None
    for parameter in parameters:
        _check_key(base_data, parameter)

    runner = table.get("runner")
    paths: list[str] = []
    if runner is not None:
        if not isinstance(runner, str) or ":" not in runner:
            raise StudyError(f'design.runner: expected "package.module:function", got {runner!r}')
        paths = [str(p) for p in ([folder] if folder is not None else []) + [Path.cwd()]]
        load_runner(runner, paths, key="design.runner")
    objectives, directions = _objectives(table, base_case, runner is not None)
    constraints = [_constraint(text, parameters, base_case, runner is not None)
                   for text in _strings(table, "constraints", required=False)]
    extra = _strings(table, "metrics", required=False)
    if extra and runner is None:
        extra = _metric_columns(extra, base_case, "design.metrics")
    metrics = list(dict.fromkeys([*objectives, *(n for c in constraints for _, n in c.terms if n not in keys),
                                  *extra]))
    sampler = table.get("sampler", "tpe" if len(objectives) == 1 else "nsga2")
    if sampler not in SAMPLERS:
        raise StudyError(f"design.sampler: {sampler!r} is not one of {', '.join(SAMPLERS)}")
    if sampler == "gp" and importlib.util.find_spec("torch") is None:
        raise StudyError('design.sampler: "gp" (Optuna\'s GPSampler) needs PyTorch, which is not installed '
                         '(pip install torch); use "tpe"')
    population = table.get("population")
    if population is not None and (sampler != "nsga2" or not _is_int(population) or population < 2):
        raise StudyError(f"design.population: an integer ≥ 2, for sampler = \"nsga2\" only (got {population!r})")
    return Design(name=str(table.get("name") or name), description=str(table.get("description", "")),
                  base=base, base_data=base_data, parameters=parameters, objectives=objectives,
                  directions=directions, constraints=constraints, metrics=metrics,
                  metrics_from=_metrics_from(table.get("metrics_from", 0.0)),
                  trials=_positive_int(table.get("trials", 24), "design.trials"),
                  wall_time=None if table.get("wall_time") is None else parse_duration(table["wall_time"]),
                  seed=_seed(table.get("seed", 0)), sampler=sampler, population=population, runner=runner,
                  runner_paths=paths)


def _read_design(source) -> tuple[dict, Path | None, str]:
    """The [design] table, the file's folder (None: built-in) and the default name."""
    return read_table_file(source, "design", "designs")


def _parameters(table) -> list[Parameter]:
    if not isinstance(table, dict) or not table:
        raise StudyError('design.parameters: required, a table of case keys and ranges '
                         '("baffle.0.height" = {low = 0.02, high = 0.2})')
    return [_parameter(key, spec) for key, spec in table.items()]


def _parameter(key: str, spec) -> Parameter:
    """One entry of [design.parameters]: a list of choices or a {low, high, …} table."""
    where = f"design.parameters.{key}"
    if isinstance(spec, list):
        if not spec:
            raise StudyError(f"{where}: empty list of choices")
        if not all(isinstance(c, (str, int, float, bool)) for c in spec):
            raise StudyError(f"{where}: choices must be numbers, strings or booleans (a table or list: "
                             "vary its keys instead)")
        if len({json.dumps(c) for c in spec}) < len(spec):
            raise StudyError(f"{where}: a choice is given twice")
        return Parameter(key, "categorical", choices=list(spec))
    if not isinstance(spec, dict):
        raise StudyError(f"{where}: expected {{low = …, high = …}} or a list of choices, got {spec!r}")
    unknown = sorted(set(spec) - PARAMETER_KEYS)
    if unknown:
        raise StudyError(f"{where}.{unknown[0]}: unknown key (known: {', '.join(sorted(PARAMETER_KEYS))})")
    low, high = spec.get("low"), spec.get("high")
    for label, value in (("low", low), ("high", high)):
        if not _is_number(value):
            raise StudyError(f"{where}.{label}: required, a number (got {value!r})")
    kind = spec.get("type", "int" if _is_int(low) and _is_int(high) else "float")
    if kind not in ("float", "int"):
        raise StudyError(f"{where}.type: \"float\" or \"int\" (got {kind!r})")
    if kind == "int" and not (float(low).is_integer() and float(high).is_integer()):
        raise StudyError(f"{where}: an integer parameter needs integer bounds (got {low!r} … {high!r})")
    if not low < high:
        raise StudyError(f"{where}: low must be below high (got low = {low!r}, high = {high!r})")
    log = spec.get("log", False)
    if not isinstance(log, bool):
        raise StudyError(f"{where}.log: true or false (got {log!r})")
    if log and low <= 0:
        raise StudyError(f"{where}: a log-scaled range needs low > 0 (got {low!r})")
    step = spec.get("step")
    if step is not None:
        if not _is_number(step) or step <= 0 or (kind == "int" and not float(step).is_integer()):
            raise StudyError(f"{where}.step: a positive {'integer' if kind == 'int' else 'number'} (got {step!r})")
        if log:
            raise StudyError(f"{where}: step and log exclude each other")
    if kind == "int":
        low, high, step = int(low), int(high), None if step is None else int(step)
    else:
        low, high = float(low), float(high)
    return Parameter(key, kind, low=low, high=high, log=log, step=step)


def _check_key(base_data: dict, parameter: Parameter) -> None:
    """Refuse a parameter whose key the case schema does not have (or that cannot be set in
    the base case); a value the case checks refuse is a trial's matter, not the file's."""
    key = parameter.key
    value = parameter.choices[0] if parameter.kind == "categorical" else parameter.low
    data = copy.deepcopy(base_data)
    try:
        set_path(data, key, value)
    except CaseError as err:
        raise StudyError(f"design.parameters.{key}: {err}") from None
    try:
        validate_case(data)
    except CaseError as err:
        where = str(err).split(":", 1)[0]
        related = key == where or key.startswith(where + ".") or where.startswith(key + ".")
        if "unknown key" in str(err) and related:
            raise StudyError(f"design.parameters.{key}: unknown case key ({err})") from None
        if not related:
            raise StudyError(f"design.parameters.{key}: setting it makes the case invalid: {err} "
                             "(give the whole entry in [design.set])") from None


def _objectives(table: dict, base_case, free: bool) -> tuple[list[str], list[str]]:
    objectives, directions = [], []
    for direction in ("minimize", "maximize"):
        for name in _strings(table, direction, required=False):
            column = name if free else _metric_column(name, base_case, f"design.{direction}")
            if column in objectives:
                raise StudyError(f"design.{direction}: {column!r} is an objective twice")
            objectives.append(column)
            directions.append(direction)
    if not objectives:
        raise StudyError('design.minimize: required (or design.maximize), the objectives: metric names '
                         'such as "peak.left_20mm"')
    return objectives, directions


def _metric_columns(names: list[str], base_case, where: str) -> list[str]:
    try:
        return expand_metrics(names, [base_case])
    except StudyError as err:
        raise StudyError(str(err).replace("study.metrics", where, 1)) from None


def _metric_column(name: str, base_case, where: str) -> str:
    """One metric column (a group that names several is refused)."""
    columns = _metric_columns([name], base_case, where)
    if len(columns) != 1:
        raise StudyError(f"{where}: {name!r} names {len(columns)} columns ({', '.join(columns)}); pick one")
    return columns[0]


_CONSTRAINT = re.compile(r"^(?P<lhs>.+?)\s*(?P<op><=|>=|<|>)\s*(?P<rhs>[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?)$")
_TERM = re.compile(r"^(?:(?P<factor>[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?)\s*\*\s*)?(?P<name>[^\s*]+)$")


def _constraint(text, parameters: list[Parameter], base_case, free: bool) -> Constraint:
    """``"max_force.baffle0 <= 40"``, ``"baffle.0.x + baffle.0.height <= 0.6"`` → a Constraint."""
    where = f"design.constraints: {text!r}"
    match = _CONSTRAINT.match(text.strip())
    if not match:
        raise StudyError(f"{where}: expected TERMS <= NUMBER (or >=), e.g. \"max_force.baffle0 <= 40\"")
    numeric = {p.key for p in parameters if p.kind != "categorical"}
    pieces = re.split(r"\s+([+-])\s+", match["lhs"].strip())
    terms = []
    for k in range(0, len(pieces), 2):
        sign = -1.0 if k and pieces[k - 1] == "-" else 1.0
        term = _TERM.match(pieces[k])
        if not term:
            raise StudyError(f"{where}: cannot read the term {pieces[k]!r} (NAME or FACTOR * NAME, "
                             "with spaces around + and -)")
        name = term["name"]
        if name in {p.key for p in parameters} - numeric:
            raise StudyError(f"{where}: {name!r} is a categorical parameter; a constraint takes numbers")
        if name not in numeric and not free:
            name = _metric_column(name, base_case, "design.constraints")
        terms.append((sign * float(term["factor"] or 1.0), name))
    op = {"<": "<=", ">": ">="}.get(match["op"], match["op"])
    return Constraint(text=text.strip(), terms=terms, op=op, bound=float(match["rhs"]),
                      on_parameters=all(name in numeric for _, name in terms))


def _strings(table: dict, key: str, required: bool = True) -> list[str]:
    value = table.get(key, [])
    if isinstance(value, str):
        value = [value]
    if not isinstance(value, list) or not all(isinstance(v, str) and v for v in value) or (required and not value):
        raise StudyError(f"design.{key}: expected a list of names, got {value!r}")
    return value


def parse_duration(value) -> float:
    """A wall time: seconds, or a text such as "2h", "90min", "1h30m", "45s" → seconds."""
    if _is_number(value) and value > 0:
        return float(value)
    if isinstance(value, str):
        text = value.strip().lower()
        parts = re.findall(r"(\d+\.?\d*|\.\d+)\s*(h|min|m|s)\s*", text)
        if parts and re.fullmatch(r"((\d+\.?\d*|\.\d+)\s*(h|min|m|s)\s*)+", text):
            seconds = sum(float(n) * {"h": 3600, "min": 60, "m": 60, "s": 1}[u] for n, u in parts)
            if seconds > 0:
                return seconds
        with contextlib.suppress(ValueError):
            if float(text) > 0:
                return float(text)
    raise StudyError(f'design.wall_time: a duration such as "2h", "90min", "45s" or seconds (got {value!r})')


def _metrics_from(value) -> float:
    if not _is_number(value) or not math.isfinite(value) or value < 0:
        raise StudyError(f"design.metrics_from: expected a time ≥ 0 [s], got {value!r}")
    return float(value)


def _positive_int(value, where: str) -> int:
    if not _is_int(value) or value < 1:
        raise StudyError(f"{where}: a positive integer (got {value!r})")
    return int(value)


def _seed(value) -> int:
    if not _is_int(value) or value < 0:
        raise StudyError(f"design.seed: an integer ≥ 0 (got {value!r})")
    return int(value)


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _is_int(value) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


# --------------------------------------------------------------------------------------------
# a trial, on a worker or here
# --------------------------------------------------------------------------------------------
def load_runner(spec: str, paths: list[str] = (), key: str = "runner"):
    """The function ``package.module:function``; ``paths`` (folders) are appended to
    ``sys.path`` where the module is not importable without them."""
    module_name, _, function = spec.partition(":")
    try:
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError:
            for path in paths:
                if path not in sys.path:
                    sys.path.append(path)
            module = importlib.import_module(module_name)
    except ImportError as err:
        raise StudyError(f"{key}: cannot import {module_name!r} ({err})") from None
    target = getattr(module, function, None)
    if not callable(target):
        raise StudyError(f"{key}: {module_name} has no function {function!r}")
    return target


def run_trial(case_data: dict, out_dir: str, name: str, params: dict, columns: list[str],
              threads=None, metrics_from: float = 0.0, runner: str | None = None, paths: list[str] = ()) -> dict:
    """One trial: :func:`sloshsph.sweep.run_one` with the simulation, or with the design's
    ``runner`` as its evaluator; returns the run's row (its ``run.json``)."""
    if runner is None:
        return run_one(case_data, out_dir, name, params, columns, threads, metrics_from)
    function = load_runner(runner, paths)

    def evaluate(case, folder):
        values = function(case, folder)
        if not isinstance(values, dict):
            raise TypeError(f"the runner {runner} returned {type(values).__name__}, not a dict of metrics")
        return values
    return run_one(case_data, out_dir, name, params, columns, threads, metrics_from, evaluate=evaluate)


# --------------------------------------------------------------------------------------------
# the search
# --------------------------------------------------------------------------------------------
@dataclass
class DesignOutcome:
    out: Path
    rows: list[dict]                 # every trial so far (trials.csv), in trial order
    best: dict | None                # the chosen trial's row (best.toml), None: no feasible trial
    pareto: list[int]                # the Pareto trials (one objective: the best)
    budget: int
    ran: int                         # trials run by this call
    done_before: int                 # trials run before it (--resume)
    interrupted: bool
    wall_seconds: float
    figures: list[Path]
    note: str = ""                   # why the search stopped early, if it did

    def count(self, *statuses: str) -> int:
        return sum(1 for row in self.rows if row["status"] in statuses)


def trial_name(number: int) -> str:
    return f"trial-{number:04d}"


def _optuna():
    """Optuna, quiet: warnings and above, and no notes about experimental features."""
    import warnings

    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
    return optuna


def make_sampler(design: Design, seed: int, population: int | None):
    """The design's sampler, seeded; constraints are set on each trial (Optuna ≥ 5) or read
    from its user attributes (Optuna 4)."""
    optuna = _optuna()
    extra = {}
    if design.constraints and not hasattr(optuna.trial.Trial, "set_constraint"):
        extra["constraints_func"] = lambda t: t.user_attrs.get("constraints", [0.0] * len(design.constraints))
    if design.sampler == "random":
        return optuna.samplers.RandomSampler(seed=seed)
    if design.sampler == "nsga2":
        return optuna.samplers.NSGAIISampler(seed=seed, population_size=population or 50, **extra)
    if design.sampler == "gp":
        return optuna.samplers.GPSampler(seed=seed, **extra)
    return optuna.samplers.TPESampler(seed=seed, **extra)


def default_population(budget: int) -> int:
    """NSGA-II's generation: a quarter of the budget, 4 … 50 (Optuna's default is 50, which
    a budget of 24 would spend on one random generation)."""
    return max(4, min(50, budget // 4))


def check_output(design: Design, out: Path, resume: bool) -> dict:
    """Refuse a folder that cannot hold this design (a file; another design; a non-empty folder
    without one; one that holds one, without ``resume``); the state of the design in it."""
    stamp = out / DESIGN_FILE
    state = {}
    if out.exists() and not out.is_dir():
        raise StudyError(f"--output: {out} exists and is not a folder")
    if stamp.exists():
        if not resume:
            raise StudyError(f"--output: {out} already holds a design; add --resume to continue it, "
                             "or choose another folder")
        try:
            state = json.loads(stamp.read_text(encoding="utf-8"))
        except ValueError:
            state = {}
        if state.get("fingerprint") != design.fingerprint():
            raise StudyError(f"--resume: the design in {out} is not this one (its base, parameters, objectives, "
                             "constraints, sampler, seed, [design.set] or --set differ); choose another folder")
    elif out.is_dir() and any(out.iterdir()):
        raise StudyError(f"--output: {out} exists and is not empty (and holds no design to --resume); "
                         "choose another folder")
    return state


def prepare_output(design: Design, out: Path, resume: bool, budget: int) -> dict:
    """Create or check the design folder; its ``design.json`` (the population fixed at the
    first start)."""
    state = check_output(design, out, resume)
    stamp = out / DESIGN_FILE
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise StudyError(f"--output: cannot create {out} ({err.strerror or err})") from None
    population = state.get("population")
    if design.sampler == "nsga2" and population is None:
        population = design.population or default_population(budget)
    atomic_write_text(stamp, json.dumps({"name": design.name, "description": design.description,
                                         "base": design.base, "keys": design.keys,
                                         "objectives": dict(zip(design.objectives, design.directions)),
                                         "constraints": [c.text for c in design.constraints],
                                         "sampler": design.sampler, "seed": design.seed,
                                         "population": population, "budget": budget,
                                         "fingerprint": design.fingerprint()}, indent=1) + "\n")
    return {"population": population}


@contextlib.contextmanager
def _folder_lock(out: Path):
    """Hold ``OUT/design.lock`` for the search: a second command on the same folder is refused
    (the lock goes with the process, a killed one too)."""
    try:
        import fcntl
    except ImportError:  # not POSIX: no lock
        yield
        return
    handle = open(out / "design.lock", "w")
    try:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            raise StudyError(f"--output: {out} is in use by another sloshsph optimize") from None
        # a command killed while it wrote the journal may have left Optuna's own lock behind
        (out / (JOURNAL + ".lock")).unlink(missing_ok=True)
        yield
    finally:
        handle.close()


def open_study(design: Design, out: Path, population: int | None = None):
    """The Optuna study in ``OUT/journal.log`` (created, or loaded to continue), its sampler
    seeded with ``seed`` + the trials already there."""
    optuna = _optuna()
    from optuna.storages import JournalStorage

    try:
        from optuna.storages.journal import JournalFileBackend
    except ImportError:  # Optuna 4.0
        from optuna.storages import JournalFileStorage as JournalFileBackend
    storage = JournalStorage(JournalFileBackend(str(out / JOURNAL)))
    study = optuna.create_study(storage=storage, study_name=STUDY_NAME, directions=design.directions,
                                load_if_exists=True, sampler=optuna.samplers.RandomSampler(seed=design.seed))
    study.sampler = make_sampler(design, design.seed + len(study.get_trials(deepcopy=False)), population)
    return study


def run_design(design: Design, out: str | Path, *, trials: int | None = None, scheduler: str | None = None,
               workers: int | None = None, threads: int | None = None, resume: bool = False,
               serial: bool = False, progress: bool = True, console=None, plots: bool = True) -> DesignOutcome:
    """Search the design's parameters for its best trial; see the module docstring.

    ``trials``: the budget (trials run, default the design's ``trials``).  ``scheduler``,
    ``workers``, ``threads``, ``serial``: as :func:`sloshsph.sweep.run_study`.  Ctrl-C / SIGTERM
    stop the search: trials.csv and the journal stay, ``resume`` continues it.
    """
    out = Path(out)
    budget = trials or design.trials
    state = prepare_output(design, out, resume, budget)
    start = time.perf_counter()
    with _folder_lock(out):
        study = open_study(design, out, state["population"])
        with _deferred_interrupts():
            _recover(study, design, out)
        rows = trial_rows(study, design)
        write_trials(design, rows, out)
        done_before = sum(1 for r in rows if r["status"] in RAN)
        search = _Search(design, study, out, budget, done_before, threads,
                         _DesignProgress(budget, design, rows, console) if progress else None)
        previous_term = _term_as_interrupt()
        interrupted = False
        try:
            if done_before < budget:
                if serial:
                    search.run(_InProcess())
                else:
                    with dask_client(scheduler, workers) as client:
                        search.run(_OnDask(client, design.name))
        except KeyboardInterrupt:
            interrupted = True
        finally:
            signal.signal(signal.SIGTERM, previous_term)
            if search.bar is not None:
                search.bar.close()
            with _deferred_interrupts():
                _recover(study, design, out)  # the trials in flight: finished meanwhile, or re-enqueued
                rows = trial_rows(study, design)
                write_trials(design, rows, out)
        best, pareto = choose_best(design, rows)
        figures = []
        if best is not None:
            write_best(design, best, out, len(rows))
        if plots and not interrupted:
            figures = plot_design(out, design, study, rows, best, pareto)
            write_design_report(out, design, rows, best, pareto, figures)
    ran = sum(1 for r in rows if r["status"] in RAN) - done_before  # told in the loop or found done after it
    return DesignOutcome(out, rows, best, pareto, budget, ran, done_before, interrupted,
                         time.perf_counter() - start, figures, search.note)


class _Search:
    """The ask-and-tell loop: keep every slot of the executor busy with a trial until the
    budget (trials run) or the wall time is spent; tell each result as it returns."""

    def __init__(self, design: Design, study, out: Path, budget: int, done: int, threads, bar):
        self.design, self.study, self.out, self.budget, self.done = design, study, out, budget, done
        self.threads, self.bar = threads, bar
        self.ran = 0
        self.refused = 0
        self.most_refused = max(100, 10 * budget)
        self.deadline = None if design.wall_time is None else time.monotonic() + design.wall_time
        self.note = ""

    def _may_start(self, running: int) -> bool:
        if self.done + self.ran + running >= self.budget:
            return False
        if self.deadline is not None and time.monotonic() >= self.deadline:
            self.note = self.note or "the wall time is spent"
            return False
        if self.refused >= self.most_refused:
            self.note = (f"{self.refused} trials were refused by the case checks or the constraints, or "
                         "repeated finished ones; the search space leaves (almost) no valid case not run yet")
            return False
        return True

    def run(self, executor) -> None:
        pending: dict[Any, Any] = {}
        if self.threads is None and isinstance(executor, _OnDask):
            self.threads = _threads_by_host(executor.client)
        try:
            while True:
                while len(pending) < executor.slots and self._may_start(len(pending)):
                    trial, data = self._ask()
                    if trial is None:
                        continue
                    args = (data, str((self.out / "runs" / trial_name(trial.number)).resolve()),
                            trial_name(trial.number), _ordered(trial.params, self.design), self.design.metrics,
                            self.threads, self.design.metrics_from, self.design.runner, self.design.runner_paths)
                    pending[executor.submit(args, trial.number)] = trial
                    self._show(len(pending))
                if not pending:
                    return
                token, row = executor.next()
                trial = pending.pop(token)
                if isinstance(row, BaseException):  # a lost worker (KilledWorker), a task's own error
                    row = _failed_row(trial, self.design, f"{type(row).__name__}: {row}")
                folder = self.out / "runs" / trial_name(trial.number)
                with _deferred_interrupts():
                    if read_run_file(folder) is None:  # a remote worker without a shared folder
                        folder.mkdir(parents=True, exist_ok=True)
                        write_run_file(folder, row)
                    status = conclude(self.study, trial, row, self.design, self.out)
                    self.ran += 1
                    self._recorded(status, len(pending))
        finally:
            executor.cancel()

    def _ask(self):
        """A new trial and its case, or (None, None) where it is refused before it runs or
        repeats a finished trial's parameters."""
        with _deferred_interrupts():  # a stop inside ask would leave a trial with part of its parameters
            trial = self.study.ask(self.design.distributions())
        params = _ordered(trial.params, self.design)
        twin = _finished_twin(self.study, self.design, params)
        if twin is not None:  # NSGA-II's children repeat their parents at times: no second run
            with _deferred_interrupts():
                row = {"run": trial_name(trial.number), "params": params, "status": "duplicate",
                       "error": f"the parameters of trial {twin.number}: its result, not run again",
                       "metrics": twin.user_attrs.get("metrics", {})}
                conclude(self.study, trial, row, self.design, self.out)
                self.refused += 1
                self._recorded("duplicate", 0)
            return None, None
        violated = [c for c in self.design.constraints if c.on_parameters and c.violation(params, {}) > 0]
        reason = "violates " + "; ".join(c.text for c in violated) if violated else ""
        data = self.design.case_data(params)
        if not reason:
            try:
                resolve_case(copy.deepcopy(data))
            except CaseError as err:
                reason = str(err)
        if not reason:
            return trial, data
        with _deferred_interrupts():
            row = _failed_row(trial, self.design, reason, status="refused")
            folder = self.out / "runs" / trial_name(trial.number)
            folder.mkdir(parents=True, exist_ok=True)
            write_run_file(folder, row)
            conclude(self.study, trial, row, self.design, self.out)
            self.refused += 1
            self._recorded("refused", 0)
        return None, None

    def _recorded(self, status: str, running: int) -> None:
        rows = trial_rows(self.study, self.design)
        write_trials(self.design, rows, self.out)
        if self.bar is not None:
            self.bar.update(rows, running)

    def _show(self, running: int) -> None:
        if self.bar is not None:
            self.bar.running(running)


class _InProcess:
    """Trials one after another in this process (``--serial``)."""

    slots = 1

    def __init__(self):
        self.done: list = []

    def submit(self, args: tuple, number: int):
        token = object()
        self.done.append((token, run_trial(*args)))
        return token

    def next(self):
        return self.done.pop(0)

    def cancel(self) -> None:
        self.done.clear()


class _OnDask:
    """Trials as tasks of a Dask cluster, one per worker thread at once."""

    def __init__(self, client, name: str):
        from distributed import as_completed

        self.client, self.name = client, name
        self.slots = worker_slots(client)
        self.queue = as_completed()
        self.futures: list = []

    def submit(self, args: tuple, number: int):
        future = self.client.submit(run_trial, *args, pure=False,
                                    key=f"sloshsph-design-{self.name}-{number}-{os.getpid()}-{time.time_ns()}")
        self.queue.add(future)
        self.futures.append(future)
        return future

    def next(self):
        future = next(self.queue)
        self.futures.remove(future)
        try:
            return future, future.result()
        except Exception as err:  # noqa: BLE001 — recorded as the trial's failure
            return future, err

    def cancel(self) -> None:
        with contextlib.suppress(Exception):
            self.client.cancel(self.futures)


def _finished_twin(study, design: Design, params: dict):
    """The first completed or infeasible trial with exactly these parameters, or None."""
    from optuna.trial import TrialState

    for frozen in study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)):
        if frozen.user_attrs.get("status") in ("completed", "infeasible") and \
                _ordered(frozen.params, design) == params:
            return frozen
    return None


def _ordered(params: dict, design: Design) -> dict:
    return {key: params[key] for key in design.keys if key in params}


def _failed_row(trial, design: Design, error: str, status: str = "failed") -> dict:
    return {"run": trial_name(trial.number), "params": _ordered(trial.params, design), "status": status,
            "error": error, "metrics": {c: math.nan for c in design.metrics}}


def conclude(study, trial, row: dict, design: Design, out: Path) -> str:
    """Tell Optuna how ``trial`` ended (``row``: its run's row) and record it on the trial
    (status, error, metrics); returns the status."""
    from optuna.trial import TrialState

    metrics = {c: as_number(row.get("metrics", {}).get(c)) for c in design.metrics}
    params = _ordered(trial.params, design)
    status, error = row.get("status", "failed"), row.get("error", "")
    values = [metrics[o] for o in design.objectives]
    if status in ("completed", "duplicate"):
        bad = [o for o, v in zip(design.objectives, values) if not math.isfinite(v)]
        violations = [c.violation(params, metrics) for c in design.constraints]
        unknown = [c.text for c, v in zip(design.constraints, violations) if not math.isfinite(v)]
        if bad:
            status, error = "failed", f"objective {bad[0]} is not a number (NaN: no data in its window?)"
        elif unknown:
            status, error = "failed", f"constraint {unknown[0]!r}: a metric of it is not a number"
        else:
            broken = [f"{c.text} ({v:+.4g})" for c, v in zip(design.constraints, violations) if v > 0]
            if broken:
                status, error = "infeasible", "violates " + "; ".join(broken)
            _set_constraints(trial, violations)
    trial.set_user_attr("status", status)
    trial.set_user_attr("error", error)
    trial.set_user_attr("metrics", _jsonable(metrics))
    if row.get("task_seconds") is not None:
        trial.set_user_attr("task_seconds", row["task_seconds"])
    if status in ("completed", "infeasible", "duplicate"):
        study.tell(trial, values)
    else:
        study.tell(trial, state=TrialState.FAIL)
    return status


def _set_constraints(trial, violations: list[float]) -> None:
    if not violations:
        return
    if hasattr(trial, "set_constraint"):  # Optuna ≥ 5
        for k, value in enumerate(violations):
            trial.set_constraint(f"c{k}", value)
    else:  # Optuna 4: the sampler's constraints_func reads them
        trial.set_user_attr("constraints", violations)


def _recover(study, design: Design, out: Path) -> int:
    """Trials left RUNNING (in flight when this command or a killed one stopped): one whose
    ``run.json`` says it finished is told so; the others are marked failed ("interrupted") and
    their parameters enqueued once again, except one killed while Optuna drew its parameters
    (some missing: it never ran).  Returns how many were re-enqueued."""
    from optuna.trial import Trial, TrialState

    again = 0
    for frozen in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
        trial = Trial(study, frozen._trial_id)
        params = _ordered(frozen.params, design)
        if len(params) < len(design.keys):
            conclude(study, trial, _failed_row(frozen, design, "stopped while its parameters were drawn; "
                                               "it never ran and is not enqueued again", status="interrupted"),
                     design, out)
            continue
        row = read_run_file(out / "runs" / trial_name(frozen.number))
        if row and row.get("params") == _jsonable(params) and row.get("status") in ("completed", "failed"):
            conclude(study, trial, row, design, out)
            continue
        row = _failed_row(frozen, design, "stopped by an interrupt; its parameters are enqueued again",
                          status="interrupted")
        conclude(study, trial, row, design, out)
        study.enqueue_trial(params, user_attrs={"retry_of": frozen.number})
        again += 1
    return again


@contextlib.contextmanager
def _deferred_interrupts():
    """SIGINT/SIGTERM held back while the journal and trials.csv are written, then raised as
    KeyboardInterrupt: a stop never leaves a trial told by half."""
    caught = []
    try:
        previous = {sig: signal.signal(sig, lambda signum, frame: caught.append(signum))
                    for sig in (signal.SIGINT, signal.SIGTERM)}
    except ValueError:  # not the main thread
        yield
        return
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        if caught:
            raise KeyboardInterrupt


# --------------------------------------------------------------------------------------------
# the table, the best trial, best.toml
# --------------------------------------------------------------------------------------------
def trial_rows(study, design: Design) -> list[dict]:
    """One row per trial asked so far (enqueued ones not yet started left out), in order:
    ``trial``, ``params``, ``metrics``, ``status``, ``error``, ``retry_of``."""
    rows = []
    for t in study.get_trials(deepcopy=False):
        if t.state.name == "WAITING":
            continue
        attrs = t.user_attrs
        status = attrs.get("status") or {"COMPLETE": "completed", "RUNNING": "running"}.get(t.state.name, "failed")
        stored = attrs.get("metrics", {})
        rows.append({"trial": t.number, "params": _ordered(t.params, design),
                     "metrics": {c: as_number(stored.get(c)) for c in design.metrics},
                     "status": status, "error": attrs.get("error", ""), "retry_of": attrs.get("retry_of")})
    return rows


def trials_header(design: Design) -> list[str]:
    return ["trial", *design.keys, *design.metrics, "status", "error"]


def write_trials(design: Design, rows: list[dict], out: Path) -> Path:
    """trials.csv (and trials.parquet with pyarrow), written to a temporary file and renamed."""
    header = trials_header(design)
    records = [[row["trial"], *(row["params"].get(k, "") for k in design.keys),
                *(row["metrics"].get(c, math.nan) for c in design.metrics), row["status"], row["error"]]
               for row in rows]
    return write_table(out, "trials", header, records)


def read_trials(path: Path) -> list[dict[str, str]]:
    with open(path, newline="", encoding="utf-8") as handle:
        return list(csv.DictReader(handle))


def pareto_front(points: np.ndarray) -> np.ndarray:
    """Indices of the non-dominated rows of ``points`` (every column minimised): no other row
    is at most as large in every column and smaller in one."""
    points = np.asarray(points, float)
    if points.size == 0:
        return np.zeros(0, int)
    no_worse = np.all(points[None, :, :] <= points[:, None, :], axis=2)   # [i, j]: j no worse than i
    better = np.any(points[None, :, :] < points[:, None, :], axis=2)
    dominated = np.any(no_worse & better, axis=1)
    return np.flatnonzero(~dominated)


def choose_best(design: Design, rows: list[dict]) -> tuple[dict | None, list[int]]:
    """The chosen trial and the Pareto trials' numbers, among the completed (feasible) ones.
    One objective: the best value (the earlier trial on a tie).  Several: the Pareto trial
    nearest the ideal point, each objective scaled to the front's range."""
    feasible = [row for row in rows if row["status"] == "completed"]
    if not feasible:
        return None, []
    signs = np.array([1.0 if d == "minimize" else -1.0 for d in design.directions])
    points = np.array([[row["metrics"][o] for o in design.objectives] for row in feasible]) * signs
    front = pareto_front(points)
    if len(design.objectives) == 1:
        best = feasible[int(np.argmin(points[:, 0]))]
        return best, [best["trial"]]
    ours = points[front]
    span = np.ptp(ours, axis=0)
    scaled = (ours - ours.min(axis=0)) / np.where(span > 0, span, 1.0)
    chosen = feasible[int(front[int(np.argmin(np.linalg.norm(scaled, axis=1)))])]
    return chosen, sorted(feasible[i]["trial"] for i in front)


def write_best(design: Design, best: dict, out: Path, total: int) -> Path:
    """``best.toml``: the chosen trial's complete case (as each run's ``config.toml``), with a
    header saying where it comes from."""
    case = resolve_case(design.case_data(best["params"]))
    lines = [f"# The best design of {design.name} (sloshsph optimize): trial {best['trial']} of {total}",
             *(f"#   {key} = {_label(value)}" for key, value in best["params"].items()),
             *(f"#   {name} ({direction}) = {best['metrics'][name]:.6g}"
               for name, direction in zip(design.objectives, design.directions)),
             "# Run it: sloshsph run best.toml -o out/best", ""]
    path = out / "best.toml"
    atomic_write_text(path, "\n".join(lines) + case_to_toml(case))
    return path


# --------------------------------------------------------------------------------------------
# figures and the report
# --------------------------------------------------------------------------------------------
def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_design(out: Path, design: Design, study, rows: list[dict], best, pareto: list[int]) -> list[Path]:
    """history.png (one objective), pareto.png (two), importances.png (≥ 2 parameters and
    enough completed trials); the figures written."""
    figures = []
    if not any(row["status"] in ("completed", "infeasible") for row in rows):
        return figures
    if len(design.objectives) == 1:
        figures.append(plot_history(out / "history.png", design, rows))
    elif len(design.objectives) == 2:
        figures.append(plot_pareto(out / "pareto.png", design, rows, pareto, best))
    path = plot_importances(out / "importances.png", design, study)
    if path is not None:
        figures.append(path)
    return figures


def plot_history(path: Path, design: Design, rows: list[dict]) -> Path:
    """Each trial's objective against its number, the best so far as a step line; failed and
    refused trials as marks on the axis."""
    plt = _pyplot()
    name, sign = design.objectives[0], 1.0 if design.directions[0] == "minimize" else -1.0
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    good = [(r["trial"], r["metrics"][name]) for r in rows if r["status"] == "completed"]
    bad = [(r["trial"], r["metrics"][name]) for r in rows if r["status"] == "infeasible"]
    lost = [r["trial"] for r in rows if r["status"] in ("failed", "refused", "interrupted")]
    if good:
        ax.plot(*zip(*good), "o", color="C0", ms=5, label="completed")
        numbers, values = zip(*good)
        so_far = sign * np.minimum.accumulate(sign * np.asarray(values))
        ax.step([*numbers, max(r["trial"] for r in rows)], [*so_far, so_far[-1]], where="post", color="C1",
                label="best so far")
    if bad:
        ax.plot(*zip(*bad), "o", mfc="none", color="0.5", ms=5, label="infeasible")
    if lost:
        ax.plot(lost, [0.0] * len(lost), "x", color="C3", transform=ax.get_xaxis_transform(), clip_on=False,
                label="failed / refused")
    ax.set_xlabel("trial")
    ax.set_ylabel(name)
    ax.set_title(f"{design.name}: {design.directions[0]} {name}")
    return _save(plt, fig, ax, path)


def _save(plt, fig, ax, path: Path) -> Path:
    """A design figure's grid and legend, written to ``path`` and closed."""
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def plot_pareto(path: Path, design: Design, rows: list[dict], pareto: list[int], best) -> Path:
    """The completed trials in the plane of the two objectives, the Pareto front joined and
    labelled by trial number, the chosen design starred."""
    plt = _pyplot()
    a, b = design.objectives
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    done = {r["trial"]: r for r in rows if r["status"] in ("completed", "infeasible")}
    others = [r for n, r in done.items() if n not in pareto and r["status"] == "completed"]
    bad = [r for r in done.values() if r["status"] == "infeasible"]
    if others:
        ax.plot([r["metrics"][a] for r in others], [r["metrics"][b] for r in others], "o", color="C0", alpha=0.6,
                label="completed")
    if bad:
        ax.plot([r["metrics"][a] for r in bad], [r["metrics"][b] for r in bad], "o", mfc="none", color="0.5",
                label="infeasible")
    front = sorted((done[n] for n in pareto), key=lambda r: r["metrics"][a])
    if front:
        ax.plot([r["metrics"][a] for r in front], [r["metrics"][b] for r in front], "o-", color="C1",
                label="Pareto front")
        for k, r in enumerate(front):  # above and below the front by turns: neighbours overlap less
            ax.annotate(str(r["trial"]), (r["metrics"][a], r["metrics"][b]), textcoords="offset points",
                        xytext=(5, 5) if k % 2 == 0 else (-12, -12), fontsize=8)
    if best is not None:
        ax.plot([best["metrics"][a]], [best["metrics"][b]], "*", color="C3", ms=14,
                label=f"chosen (trial {best['trial']})")
    ax.set_xlabel(f"{a} ({design.directions[0]})")
    ax.set_ylabel(f"{b} ({design.directions[1]})")
    ax.set_title(f"{design.name}: Pareto front")
    return _save(plt, fig, ax, path)


def plot_importances(path: Path, design: Design, study) -> Path | None:
    """Optuna's parameter importances (its default evaluator: PED-ANOVA in Optuna 5), one panel
    per objective; None (nothing written) with fewer than two parameters, too few completed
    trials, or an evaluator that cannot run here."""
    from optuna.trial import TrialState

    complete = study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))
    if len(design.parameters) < 2 or len(complete) < MIN_IMPORTANCE_TRIALS:
        return None
    import warnings

    optuna = _optuna()
    panels = []
    try:
        for k, name in enumerate(design.objectives):
            # a target is taken as "lower is better"
            sign = 1.0 if design.directions[k] == "minimize" else -1.0
            target = (lambda t, k=k, sign=sign: sign * t.values[k]) if len(design.objectives) > 1 else None
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                panels.append((name, optuna.importance.get_param_importances(study, target=target)))
    except (ImportError, RuntimeError, ValueError, ZeroDivisionError):  # an evaluator that needs
        return None                                                     # scikit-learn, one value only…
    plt = _pyplot()
    fig, axes = plt.subplots(1, len(panels), figsize=(4.6 * len(panels), 0.5 * len(design.keys) + 1.8),
                             squeeze=False)
    for ax, (name, importances) in zip(axes[0], panels):
        keys = list(reversed(design.keys))
        ax.barh(keys, [importances.get(key, 0.0) for key in keys], color="C0")
        ax.set_xlim(0, 1)
        ax.set_xlabel("importance")
        ax.set_title(name, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def write_design_report(out: Path, design: Design, rows: list[dict], best, pareto: list[int],
                        figures: list[Path]) -> Path:
    """``report.html``: the best trial's parameters and metrics, the Pareto trials, the design's
    figures (embedded) and the best run's own report and figures (linked)."""
    from .report import _png

    esc = html.escape
    counts = {s: sum(1 for r in rows if r["status"] == s)
              for s in ("completed", "infeasible", "failed", "refused", "duplicate", "interrupted")}
    summary = [("base case", design.base), ("sampler", f"{design.sampler}, seed {design.seed}"),
               ("objectives", ", ".join(f"{d} {o}" for o, d in zip(design.objectives, design.directions))),
               ("constraints", "; ".join(c.text for c in design.constraints) or "—"),
               ("trials", ", ".join(f"{n} {s}" for s, n in counts.items() if n) or "none")]
    parts = [f"<h1>{esc(design.name)}</h1>"]
    if design.description:
        parts.append(f"<p>{esc(design.description)}</p>")
    parts.append(_html_table(summary))
    parts.append("<h2>Search space</h2>" + _html_table([(p.key, p.describe()) for p in design.parameters]))
    if best is None:
        parts.append("<p>No trial completed within the constraints.</p>")
    else:
        folder = Path("runs") / trial_name(best["trial"])
        parts.append(f"<h2>Best: trial {best['trial']}</h2>")
        parts.append(_html_table([(k, _label(v)) for k, v in best["params"].items()] +
                                 [(c, f"{best['metrics'][c]:.6g}") for c in design.metrics]))
        parts.append('<p>Its case: <a href="best.toml">best.toml</a> (sloshsph run best.toml -o out/best)'
                     + (f'; its run: <a href="{folder}/report.html">{folder}/report.html</a>'
                        if (out / folder / "report.html").is_file() else "") + "</p>")
        if len(design.objectives) > 1:
            by_number = {r["trial"]: r for r in rows}
            head = "".join(f"<th>{esc(h)}</th>" for h in ["trial", *design.keys, *design.objectives])
            body = "".join("<tr>" + "".join(f"<td>{esc(str(v))}</td>" for v in
                                            [n, *(_label(by_number[n]["params"][k]) for k in design.keys),
                                             *(f"{by_number[n]['metrics'][o]:.5g}" for o in design.objectives)])
                           + "</tr>" for n in pareto)
            parts.append(f"<h2>Pareto front</h2><table><tr>{head}</tr>{body}</table>")
    parts += [f'<figure><img src="{_png(path)}" alt="{path.name}"><figcaption>{path.name}</figcaption></figure>'
              for path in figures if path.is_file()]
    if best is not None:
        folder = Path("runs") / trial_name(best["trial"])
        run_figures = sorted(p.name for p in (out / folder).glob("*.png"))
        parts += [f'<figure><a href="{folder / name}"><img src="{folder / name}" alt="{name}"></a>'
                  f'<figcaption>best run: {name}</figcaption></figure>' for name in run_figures]
    page = ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{esc(design.name)} — sloshsph optimize</title><style>"
            "body{font-family:sans-serif;max-width:1000px;margin:2em auto;padding:0 1em}"
            "table{border-collapse:collapse;margin:.5em 0}th,td{border:1px solid #ccc;padding:.2em .6em;"
            "text-align:left}img{max-width:100%}figure{margin:1em 0}</style></head><body>"
            + "\n".join(parts) + "</body></html>\n")
    path = out / "report.html"
    atomic_write_text(path, page)
    return path


def _html_table(pairs) -> str:
    esc = html.escape
    return "<table>" + "".join(f"<tr><th>{esc(str(k))}</th><td>{esc(str(v))}</td></tr>" for k, v in pairs) + "</table>"


# --------------------------------------------------------------------------------------------
class _DesignProgress:
    """A rich progress bar over the budget: trials run, running, failed, refused, best so far."""

    def __init__(self, total: int, design: Design, rows: list[dict], console=None):
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

        self.design = design
        self.progress = Progress(TextColumn("[bold]trials"), BarColumn(), MofNCompleteColumn(),
                                 TextColumn("{task.fields[running]} running, {task.fields[failed]} failed, "
                                            "{task.fields[refused]} refused; {task.fields[best]}"),
                                 TimeElapsedColumn(), console=console)
        self.progress.start()
        self.task = self.progress.add_task("design", total=total, running=0, failed=0, refused=0, best="")
        self.update(rows, 0)

    def running(self, n: int) -> None:
        self.progress.update(self.task, running=n)

    def update(self, rows: list[dict], running: int) -> None:
        best, pareto = choose_best(self.design, rows)
        if best is None:
            text = "no feasible trial yet"
        elif len(self.design.objectives) == 1:
            text = f"best {best['metrics'][self.design.objectives[0]]:.4g} (trial {best['trial']})"
        else:
            text = f"{len(pareto)} on the Pareto front"
        self.progress.update(self.task, completed=sum(1 for r in rows if r["status"] in RAN), running=running,
                             failed=sum(1 for r in rows if r["status"] == "failed"),
                             refused=sum(1 for r in rows if r["status"] == "refused"), best=text)

    def close(self) -> None:
        self.progress.stop()
