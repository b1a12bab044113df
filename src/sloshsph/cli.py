"""Command line: ``sloshsph cases | run | show-config | compare | validate | sweep | optimize | plot |
animate | vtk``.

Exit status: 0 success, 1 the simulation failed (blow-up; outputs so far are kept), 2 bad
input (the message names the key), 130 interrupted.
"""

from __future__ import annotations

import io
import json
import sys
from pathlib import Path
from typing import List, Optional

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from .config import PROBE_UNITS, builtin_case_descriptions, case_to_toml
from . import __version__
from .config import commented_toml, did_you_mean
from .errors import CaseError, CheckpointError, CompareError, OutputError, RunFailed, StudyError
from .setup import resolve_case

# plain (click) help: rich's markup would swallow the units in brackets ("[m]") and print
# "<bool>" beside every flag
app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
                  rich_markup_mode=None, help="SPH simulation of liquid sloshing and dam breaks, with wall loads.")


def _show_version(value: bool) -> None:
    if value:
        out_console.print(f"sloshsph {__version__}")
        raise typer.Exit()


@app.callback()
def _main(version: bool = typer.Option(False, "--version", callback=_show_version, is_eager=True,
                                       help="print the version and exit")) -> None:
    """SPH simulation of liquid sloshing and dam breaks, with wall loads."""
console = Console(stderr=True)
out_console = Console()

SET_HELP = "Override a case key, e.g. --set sph.boundary=lennard_jones (repeatable)."
THREADS_HELP = ("Numba threads for the time loop (default: the cores other work leaves free, at most all, "
                "adapted as the run goes; results do not depend on it)")


def _use_threads(threads: Optional[int]) -> None:
    """Set Numba's thread count for this process; more than its pool holds is an input error."""
    if threads is None:
        return
    import numba

    most = numba.config.NUMBA_NUM_THREADS
    if threads > most:
        _fail(f"--threads: {threads} is more than the {most} this machine runs (Numba's thread pool; "
              f"NUMBA_NUM_THREADS sets it)")
    numba.set_num_threads(threads)


def _fail(message: str, code: int = 2) -> None:
    console.print(f"[bold red]error:[/] {escape(message)}", highlight=False, soft_wrap=True)
    raise typer.Exit(code)


@app.command("cases")
def cases_command() -> None:
    """List the built-in cases with a one-line description."""
    table = Table(show_header=True, header_style="bold")
    table.add_column("case")
    table.add_column("description")
    for name, description in builtin_case_descriptions().items():
        table.add_row(name, description)
    out_console.print(table)


@app.command("show-config")
def show_config(case: str = typer.Argument(..., help="built-in case name or TOML file"),
                set_: Optional[List[str]] = typer.Option(None, "--set", help=SET_HELP),
                dx: Optional[float] = typer.Option(None, "--dx", help="particle spacing [m]"),
                end_time: Optional[float] = typer.Option(None, "--end-time", help="end time [s]"),
                all_: bool = typer.Option(False, "--all", help="every key, also those that do not apply to the "
                                                               "case (other tank shapes, motions, 2D or 3D)")) -> None:
    """Print the fully resolved case (defaults < file < overrides) as TOML, each key with its
    unit and meaning as a comment; the output runs as a case file.  Keys that do not apply to
    the case's dimension and shapes are left out unless --all."""
    try:
        resolved = resolve_case(case, set_ or [], dx=dx, end_time=end_time)
    except CaseError as err:
        _fail(str(err))
    sys.stdout.write(commented_toml(resolved, all_keys=all_))


@app.command("run")
def run_command(case: str = typer.Argument(None, help="built-in case name or TOML file (not with --resume)"),
                output: Path = typer.Option(None, "-o", "--output", help="output folder (default out/<case>)"),
                set_: Optional[List[str]] = typer.Option(None, "--set", help=SET_HELP),
                dx: Optional[float] = typer.Option(None, "--dx", help="particle spacing [m]"),
                end_time: Optional[float] = typer.Option(None, "--end-time", help="end time [s]"),
                resume: Optional[Path] = typer.Option(None, "--resume", metavar="OUT",
                                                      help="continue the run in OUT from its newest checkpoint "
                                                           "(with --end-time: extend it to that time)"),
                quiet: bool = typer.Option(False, "--quiet", "-q", help="no progress bar"),
                threads: Optional[int] = typer.Option(None, "--threads", min=1, help=THREADS_HELP),
                force: bool = typer.Option(False, "--force", help="run even where the estimate needs more memory "
                                                                  "than the machine has available"),
                overwrite: bool = typer.Option(False, "--overwrite", help="the output folder holds another run: "
                                               "remove that run's outputs and start afresh (without it such a "
                                               "folder is refused)")) -> None:
    """Run a case and write probes, snapshots, plots and a summary to the output folder."""
    import numba

    from .api import check_memory, run
    from .panels import panel_specs
    from .run_folder import refuse_or_clear
    from .setup import estimate

    try:
        if resume is not None:
            resolved, out = _resumed_case(resume, case, set_, dx, end_time, output)
        else:
            if case is None:
                _fail("run: give a case (a built-in name or a TOML file), or --resume OUT")
            resolved = resolve_case(case, set_ or [], dx=dx, end_time=end_time)
            out = output if output is not None else Path("out") / resolved.case.name
    except CaseError as err:
        _fail(str(err))
    if out.exists() and not out.is_dir():
        _fail(f"--output: {out} exists and is not a folder")
    if resume is None and not overwrite and out.is_dir():
        try:
            refuse_or_clear(out, overwrite=False)  # before the banner and the compiling
        except OutputError as err:
            _fail(str(err))
    _use_threads(threads)
    verb = "resuming" if resume is not None else "running"
    console.print(f"[bold]{resolved.case.name}[/]: {escape(resolved.case.description)} ({verb})", highlight=False)
    try:
        threads_now = numba.get_num_threads()
        planned = estimate(resolved, threads_now) if force else check_memory(resolved, threads_now)
        console.print(planned.line(threads_now), highlight=False, soft_wrap=True)
        result = run(resolved, out, progress=not quiet and resolved.output.progress, console=console,
                     resume=resume is not None, force=True, threads=threads, overwrite=overwrite)
    except RunFailed as err:
        console.print(f"[bold red]run failed:[/] {escape(str(err))}", highlight=False, soft_wrap=True)
        console.print(f"outputs written so far are in {out}/", highlight=False)
        if (out / "checkpoints").is_dir():
            console.print(f"the last good checkpoint is in {out / 'checkpoints'}/", highlight=False)
        raise typer.Exit(1)
    except (CaseError, CheckpointError, OutputError) as err:
        _fail(str(err))
    summary = result.summary
    units = {probe.name: PROBE_UNITS[probe.type] for probe in resolved.probe}
    for name, _ in panel_specs(resolved):
        units.update({name: "Pa", f"{name}_force": "N/m" if resolved.derived.dim == 2 else "N"})
    _print_summary(summary, out, units)
    if summary["status"] == "interrupted":
        console.print(f"[bold yellow]{escape(summary['error'])}[/]; checkpoint and outputs so far written. "
                      f"Continue with: sloshsph run --resume {out}", highlight=False, soft_wrap=True)
        raise typer.Exit(130)


def _resumed_case(folder: Path, case, set_, dx, end_time, output):
    """The case of the run in ``folder`` (its config.toml), checked against the arguments; with
    ``end_time``, the same case to a later end (the run is extended)."""
    if set_ or dx is not None:
        raise CaseError("--resume: a resumed run keeps its configuration; --set and --dx are not taken "
                        "(--end-time extends it)")
    if output is not None and output.resolve() != folder.resolve():
        raise CaseError("--resume: the run continues in its own folder; leave out -o")
    if not folder.is_dir():
        raise CaseError(f"--resume: {folder} is not a run's output folder (no config.toml)")
    try:
        resolved = _folder_case(folder)
    except CaseError as err:
        raise CaseError(f"--resume: {err}") from None
    if case is not None and case_to_toml(resolve_case(case)) != case_to_toml(resolved):
        raise CaseError(f"--resume: {case!r} is not the case of the run in {folder}; leave the case out")
    if end_time is not None:
        resolved = resolved.replace(end_time=end_time)
    return resolved, folder


@app.command("compare")
def compare_command(folders: List[Path] = typer.Argument(..., help="output folders; the first is the reference"),
                    probe: Optional[List[str]] = typer.Option(
                        None, "--probe", "-p", help="probe to compare, by name: a pressure probe, an elevation "
                                                    "gauge or a front (repeatable; default: every probe the runs "
                                                    "share, a table and a figure panel each)"),
                    output: Path = typer.Option(Path("comparison.png"), "-o", "--output", help="figure path (.png); a .json beside it"),
                    start: Optional[float] = typer.Option(None, "--from", help="peak window start [s]"),
                    end: Optional[float] = typer.Option(None, "--to", help="peak window end [s]")) -> None:
    """Plot probes from several runs together and report each run's peak and its change
    against the first run (one table and figure panel per probe)."""
    from .compare import compare, signed_percent

    window = None if start is None and end is None else (start or 0.0, end if end is not None else float("inf"))
    asked = probe[0] if probe and len(probe) == 1 else (probe or None)
    try:
        result = compare(folders, asked, output, window)
    except CompareError as err:
        _fail(str(err))
    numbers = json.loads(output.with_suffix(".json").read_text())
    tables = {asked: (numbers, result)} if isinstance(asked, str) else \
        {name: (numbers["probes"][name], result[name]) for name in result}
    for name, (info, runs) in tables.items():
        unit = info.get("unit", "")
        digits = 0 if unit == "Pa" else 4
        table = Table(show_header=True, header_style="bold")
        for col in ("case", f"peak {name} [{unit}]", "at [s]", "change"):
            table.add_column(escape(col))  # escaped: rich would read "[s]" as its strike-through tag
        for k, (run, peak) in enumerate(runs.items()):
            table.add_row(escape(run), f"{peak['peak']:.{digits}f}", f"{peak['peak_time']:.3f}",
                          "reference" if k == 0 else signed_percent(peak["change_percent"]))
        out_console.print(table)
    low, high = numbers["window"]
    span = f"from t = {low:.4g} s to the end" if high is None else f"over t = {low:.4g} … {high:.4g} s"
    out_console.print(f"peaks {span}; change = peak / the reference's peak − 1", highlight=False)
    out_console.print(f"figure: {output}  numbers: {output.with_suffix('.json')}")


@app.command("validate")
def validate_command(cases: Optional[List[str]] = typer.Argument(None, help="validation cases (default: all)"),
                     quick: bool = typer.Option(False, "--quick", help="CI-sized resolutions and loose bounds"),
                     output: Path = typer.Option(Path("validation"), "-o", "--output",
                                                 help="folder for RESULTS.md, figures/ and results/"),
                     work: Path = typer.Option(Path("out/validation"), "--work", help="folder for the run outputs"),
                     list_: bool = typer.Option(False, "--list", help="list the validation cases"),
                     threads: Optional[int] = typer.Option(None, "--threads", min=1, help=THREADS_HELP)) -> None:
    """Run cases against published data; write RESULTS.md, one figure per case and the numbers."""
    from . import validation

    if list_:
        for name in validation.names():
            out_console.print(name)
        return
    chosen = cases or validation.names()
    unknown = [c for c in chosen if c not in validation.names()]
    if unknown:
        _fail(f"validate: unknown case {unknown[0]!r}{did_you_mean(unknown[0], validation.names())} "
              "(sloshsph validate --list lists them)")
    _use_threads(threads)
    (output / "figures").mkdir(parents=True, exist_ok=True)
    failed = []
    for name in chosen:
        console.print(f"[bold]validate {name}[/]{' (quick)' if quick else ''} …", highlight=False)
        ctx = validation.Context(quick=quick, work=work / ("quick" if quick else "full"), figures=output / "figures")
        outcome = validation.run_case(name, ctx)
        validation.save(outcome, output)
        table = Table(show_header=True, header_style="bold", title=f"{name}: {outcome.title}")
        for col in ("quantity", "simulated", "reference", "unit", "judged by", "verdict"):
            table.add_column(col)
        for c in outcome.checks:
            ref = "—" if c.reference is None else f"{c.reference:.4g}"
            verdict = {True: "[green]pass[/]", False: "[red]fail[/]", None: "reported"}[c.ok]
            table.add_row(c.name, f"{c.value:.4g}", ref, c.unit, c.tolerance, verdict)
        out_console.print(table)
        out_console.print(f"{outcome.wall_seconds:.0f} s")
        if not outcome.passed:
            failed.append(name)
    results = validation.write_results(output, quick)
    out_console.print(f"results: {results}  figures: {output / 'figures'}/")
    if failed:
        console.print(f"[bold red]checks failed in:[/] {', '.join(failed)}", highlight=False)
        raise typer.Exit(1)


@app.command("sweep")
def sweep_command(study: str = typer.Argument(None, help="built-in study name or study TOML file"),
                  output: Path = typer.Option(None, "-o", "--output", help="study folder (default out/<study>)"),
                  scheduler: Optional[str] = typer.Option(None, "--scheduler",
                                                          help="address of a running Dask scheduler, e.g. tcp://host:8786"),
                  workers: Optional[int] = typer.Option(None, "--workers", min=1,
                                                        help="local cluster: worker processes (default: one per core)"),
                  threads: Optional[int] = typer.Option(None, "--threads-per-run", min=1,
                                                        help="Numba threads per run (default: cores / runs at once on each machine)"),
                  resume: bool = typer.Option(False, "--resume", help="skip the runs already complete in the folder"),
                  serial: bool = typer.Option(False, "--serial", help="one run after another in this process (no Dask)"),
                  quiet: bool = typer.Option(False, "--quiet", "-q", help="no progress bar"),
                  list_: bool = typer.Option(False, "--list", help="list the built-in studies")) -> None:
    """Run a parameter study (grid or zipped lists of case keys) on all cores or a Dask cluster."""
    from .sweep import builtin_study_names, load_study, run_study

    if list_:
        for name in builtin_study_names():
            out_console.print(name)
        return
    if study is None:
        _fail("sweep: give a study file or a built-in study (sloshsph sweep --list)")
    if scheduler and serial:
        _fail("--serial and --scheduler exclude each other")
    try:
        spec = load_study(study)
    except (StudyError, CaseError) as err:
        _fail(str(err))
    out = output if output is not None else Path("out") / spec.name
    where = "this process" if serial else (scheduler or f"a local Dask cluster ({workers or 'one worker per core'})")
    console.print(f"[bold]{spec.name}[/]: {len(spec.runs)} runs of {spec.base} on {where}", highlight=False)
    try:
        outcome = run_study(spec, out, scheduler=scheduler, workers=workers, threads=threads, resume=resume,
                            serial=serial, progress=not quiet, console=console)
    except (StudyError, CaseError) as err:
        _fail(str(err))
    _print_study(spec, outcome)
    if outcome.interrupted:
        left = len(spec.runs) - len(outcome.rows)
        console.print(f"[bold yellow]interrupted:[/] {len(outcome.rows)} of {len(spec.runs)} runs complete, "
                      f"{left} left; continue with: sloshsph sweep {study} -o {out} --resume", highlight=False)
        raise typer.Exit(130)
    if outcome.failed:
        console.print(f"[bold red]{len(outcome.failed)} run(s) failed:[/] {', '.join(outcome.failed)} "
                      f"(errors in {out / 'results.csv'})", highlight=False)
        raise typer.Exit(1)


@app.command("optimize")
def optimize_command(design: str = typer.Argument(None, help="built-in design name or design TOML file"),
                     output: Path = typer.Option(None, "-o", "--output", help="design folder (default out/<design>)"),
                     trials: Optional[int] = typer.Option(None, "--trials", min=1,
                                                          help="the budget: trials to run (default: the design's trials)"),
                     set_: Optional[List[str]] = typer.Option(None, "--set",
                                                              help="override a key of the base case of every trial (repeatable)"),
                     scheduler: Optional[str] = typer.Option(None, "--scheduler",
                                                             help="address of a running Dask scheduler, e.g. tcp://host:8786"),
                     workers: Optional[int] = typer.Option(None, "--workers", min=1,
                                                           help="local cluster: worker processes (default: one per core)"),
                     threads: Optional[int] = typer.Option(None, "--threads-per-run", min=1,
                                                           help="Numba threads per run (default: cores / runs at once on each machine)"),
                     resume: bool = typer.Option(False, "--resume", help="continue the design in the folder"),
                     serial: bool = typer.Option(False, "--serial", help="one trial after another in this process (no Dask)"),
                     quiet: bool = typer.Option(False, "--quiet", "-q", help="no progress bar"),
                     list_: bool = typer.Option(False, "--list", help="list the built-in designs")) -> None:
    """Search case keys for the best design (Optuna: TPE, NSGA-II for several objectives), the
    trials run on all cores or a Dask cluster."""
    from .optimize import builtin_design_names, check_output, load_design, run_design

    if list_:
        for name in builtin_design_names():
            out_console.print(name)
        return
    if design is None:
        _fail("optimize: give a design file or a built-in design (sloshsph optimize --list)")
    if scheduler and serial:
        _fail("--serial and --scheduler exclude each other")
    try:
        spec = load_design(design, set_ or [])
        out = output if output is not None else Path("out") / spec.name
        check_output(spec, out, resume)
    except (StudyError, CaseError) as err:
        _fail(str(err))
    budget = trials or spec.trials
    where = "this process" if serial else (scheduler or f"a local Dask cluster ({workers or 'one worker per core'})")
    goal = ", ".join(f"{d} {o}" for o, d in zip(spec.objectives, spec.directions))
    console.print(f"[bold]{escape(spec.name)}[/]: {budget} trials of {escape(spec.base)} ({spec.sampler}, seed "
                  f"{spec.seed}; {escape(goal)}) on {where}", highlight=False, soft_wrap=True)
    try:
        outcome = run_design(spec, out, trials=trials, scheduler=scheduler, workers=workers, threads=threads,
                             resume=resume, serial=serial, progress=not quiet, console=console)
    except (StudyError, CaseError) as err:
        _fail(str(err))
    _print_design(spec, outcome)
    if outcome.interrupted:
        again = " ".join(["sloshsph optimize", design, "-o", str(out), *(f"--set {s}" for s in set_ or []),
                          *([f"--trials {trials}"] if trials else []), "--resume"])
        console.print(f"[bold yellow]interrupted:[/] {outcome.done_before + outcome.ran} of {outcome.budget} trials "
                      f"run; the journal and trials.csv are kept. Continue with: {escape(again)}",
                      highlight=False, soft_wrap=True)
        raise typer.Exit(130)
    if outcome.best is None:
        console.print(f"[bold red]no trial completed within the constraints[/] (errors in {out / 'trials.csv'})",
                      highlight=False)
        raise typer.Exit(1)


def _print_design(spec, outcome) -> None:
    """The Pareto trials (one objective: the five best) as a table, then where the outputs are."""
    from .plots import short_label

    table = Table(show_header=True, header_style="bold", title="Pareto front" if len(spec.objectives) > 1 else None)
    table.add_column("trial", no_wrap=True)
    for col in (*spec.keys, *spec.objectives):
        table.add_column(col, overflow="fold", max_width=28)
    done = [r for r in outcome.rows if r["status"] == "completed"]
    if len(spec.objectives) == 1:
        sign = 1.0 if spec.directions[0] == "minimize" else -1.0
        shown = sorted(done, key=lambda r: sign * r["metrics"][spec.objectives[0]])[:5]
    else:
        shown = [r for r in done if r["trial"] in outcome.pareto]
    for row in shown:
        mark = " *" if outcome.best is not None and row["trial"] == outcome.best["trial"] else ""
        table.add_row(f"{row['trial']}{mark}", *(escape(short_label(row["params"][k])) for k in spec.keys),
                      *(f"{row['metrics'][o]:.4g}" for o in spec.objectives))
    if shown:
        out_console.print(table)
    counts = ", ".join(f"{outcome.count(s)} {s}" for s in ("completed", "infeasible", "failed", "refused",
                                                          "duplicate", "interrupted") if outcome.count(s))
    before = f", {outcome.done_before} before" if outcome.done_before else ""
    where = outcome.out
    files = [f"trials: {where / 'trials.csv'}"]
    if outcome.best is not None:
        files.append(f"best (trial {outcome.best['trial']}): {where / 'best.toml'}")
    if (where / "report.html").is_file() and not outcome.interrupted:
        files.append(f"report: {where / 'report.html'}")
    console.print(f"{outcome.ran} trial(s) run in {outcome.wall_seconds:.1f} s{before} ({counts or 'none'})"
                  + (f"; stopped early: {outcome.note}" if outcome.note else "") + "; " + "  ".join(files),
                  highlight=False, soft_wrap=True)


def _study_header(column: str, unit: str, metric: bool = False, plain: bool = False) -> tuple[str, bool]:
    """A study table's header, three short lines (so that a narrow terminal never cuts a word):
    the key's section or the metric's group ("max elevation"), its last part or source, its
    unit in brackets (escaped: rich reads "[m]" as markup); with True when a key's long section
    was cut ("…load" for motion.structure.sway.load)."""
    head, _, tail = column.rpartition(".") if "." in column else ("", "", column)
    if metric and head:
        head = head.replace("_", " ")
    elif metric:
        head, tail = column.replace("_", " "), ""
    cut = not metric and len(head) > 12
    if cut:
        head = "…" + head.rpartition(".")[2]
    text = "\n".join((head, tail, f"[{unit}]" if unit else ""))
    return (text if plain else escape(text)), cut


def study_table(spec, outcome, width: int = 80, most: int = 6) -> tuple[Table, list[str]]:
    """The table ``sloshsph sweep`` prints (a row per run: its parameters, up to ``most``
    metrics, its status) with the notes below it: as many metrics as fit in ``width``
    columns without breaking a header's word (the rest are in results.csv), the full keys of
    headers that were shortened."""
    from rich import box

    from .config import unit_of
    from .plots import metric_unit, short_label

    def _short(value) -> str:
        return "—" if value is None or value != value else f"{value:.4g}"

    case = spec.cases[0] if getattr(spec, "cases", None) else None
    keys = spec.keys  # a whole table or list (a baffle list) by its short label: "vertical 0.1 m"
    shown = list(spec.metrics[:most])
    rows = [(run, outcome.rows[run.name]) for run in spec.runs if run.name in outcome.rows]
    while True:
        table = Table(show_header=True, header_style="bold", box=box.SIMPLE_HEAD, pad_edge=False,
                      collapse_padding=True)
        table.add_column("run", no_wrap=True)
        cut, words = [], []  # the headers' words, which must show whole
        for col, unit, metric in [*((k, unit_of(k, case), False) for k in keys),
                                  *((m, metric_unit(m), True) for m in shown)]:
            header, shortened = _study_header(col, unit, metric)
            words += _study_header(col, unit, metric, plain=True)[0].split()
            table.add_column(header, overflow="fold", max_width=28)
            if shortened:
                cut.append(f"{' '.join(header.splitlines()[:2])} = {col}")
        table.add_column("status", no_wrap=True)
        for run, row in rows:
            table.add_row(run.name, *(escape(short_label(run.params[k])) for k in keys),
                          *(_short(row["metrics"].get(m, float("nan"))) for m in shown),
                          row["status"] if row["status"] == "completed" else f"[red]{row['status']}[/]")
        trial = Console(width=width, record=True, file=io.StringIO())
        trial.print(table)
        text = trial.export_text()
        if len(shown) <= 1 or all(word in text for word in words):
            break
        shown.pop()
    notes = []
    left = len(spec.metrics) - len(shown)
    if left:
        notes.append(f"{left} more metric column{'s' if left != 1 else ''} in results.csv "
                     f"({', '.join(spec.metrics[len(shown):])})")
    if cut:
        notes.append("columns: " + "; ".join(cut))
    return table, notes


def _print_study(spec, outcome) -> None:
    table, notes = study_table(spec, outcome, out_console.width)
    out_console.print(table)
    for note in notes:
        out_console.print(note, highlight=False)
    done = len(outcome.ran)
    note = f", {len(outcome.skipped)} already complete" if outcome.skipped else ""
    console.print(f"{done} run(s) in {outcome.wall_seconds:.1f} s{note}; results: {outcome.out / 'results.csv'}"
                  + "".join(f"  figure: {f}" for f in outcome.figures), highlight=False)


def _folder_case(folder: Path):
    """The resolved case of a run folder (its config.toml, as written by the run)."""
    import tomllib

    config = folder / "config.toml"
    if not config.is_file():
        raise CaseError(f"{folder}: no config.toml (not a sloshsph output folder?)")
    try:
        return resolve_case(tomllib.loads(config.read_text(encoding="utf-8")))
    except tomllib.TOMLDecodeError as err:
        raise CaseError(f"{config} is not valid TOML: {err}") from None


@app.command("plot")
def plot_command(folder: Path = typer.Argument(..., help="a run's output folder")) -> None:
    """Draw a run's figures again: particles by pressure and by speed, probe histories with
    impacts marked and reference data, the report."""
    from .plots import redraw
    from .report import write_report

    try:
        case = _folder_case(folder)
    except CaseError as err:
        _fail(str(err))
    paths = redraw(folder, case)
    if (folder / "summary.json").is_file():
        paths.append(write_report(folder))
    for path in paths:
        out_console.print(str(path))


@app.command("animate")
def animate_command(folder: Path = typer.Argument(..., help="a run's output folder"),
                    output: Optional[Path] = typer.Option(None, "-o", "--output",
                                                          help="file, .mp4 or .gif (default FOLDER/animation.mp4)"),
                    fps: float = typer.Option(20.0, "--fps", min=0.1, help="frames per second (one frame per snapshot)"),
                    field: str = typer.Option("pressure", "--field", help="colour by pressure or speed")) -> None:
    """An animation of the flow (MP4 or GIF) with the moving tank and a time stamp."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    from .animation import animate

    if field not in ("pressure", "speed"):
        _fail(f"--field: {field!r} is neither pressure nor speed")
    try:
        case = _folder_case(folder)
    except CaseError as err:
        _fail(str(err))
    if not (folder / "snapshots.h5").is_file():
        _fail(f"{folder}: no snapshots.h5 (the run had output.snapshots = false, or has not ended)")
    target = output if output is not None else folder / "animation.mp4"
    if target.suffix.lower() not in (".mp4", ".gif"):
        _fail(f"--output: {target.name}: the animation is written as .mp4 or .gif")
    if target.suffix.lower() == ".mp4":
        import importlib.util

        if importlib.util.find_spec("imageio_ffmpeg") is None:
            _fail("--output: MP4 needs imageio-ffmpeg (pip install sloshsph[video]); or give -o FILE.gif")
    with Progress(TextColumn("[bold]frames"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(),
                  console=console) as bar:
        task = bar.add_task("frames", total=None)
        path = animate(folder, case, target, fps=fps, field=field,
                       progress=lambda i, n: bar.update(task, completed=i, total=n))
    out_console.print(str(path))


@app.command("vtk")
def vtk_command(folder: Path = typer.Argument(..., help="a run's output folder")) -> None:
    """Write the snapshots as ParaView files (particles.pvd, outline.pvd, vtk/*.vtp)."""
    from .vtk import write_vtk

    try:
        case = _folder_case(folder)
    except CaseError as err:
        _fail(str(err))
    path = write_vtk(folder, case)
    if path is None:
        _fail(f"{folder}: no snapshots.h5 to convert")
    out_console.print(f"{path}  {folder / 'outline.pvd'}")


def _print_summary(summary: dict, out: Path, units: dict[str, str]) -> None:
    """The run's summary as a two-column table; ``units``: each probe's unit."""
    table = Table(show_header=False, box=None, pad_edge=False)
    table.add_column(style="bold")
    table.add_column()
    table.add_row("status", summary["status"])
    table.add_row("particles", f"{summary['particles_fluid']} fluid + {summary['particles_boundary']} wall")
    table.add_row("steps", f"{summary['steps']} to t = {summary['simulated_seconds']:.4g} s")
    table.add_row("wall time", f"{summary['wall_seconds']:.2f} s (+ {summary['compile_seconds']:.2f} s "
                  "compile/load)")
    table.add_row("speed", f"{summary['particle_steps_per_second']:.3g} particle-steps/s")
    table.add_row("leaked particles", str(summary["leaked_particles"]))
    if summary.get("spilled_particles"):
        table.add_row("spilled over the rim", str(summary["spilled_particles"]))
    if summary.get("loads_from") is not None:
        note = "" if summary["simulated_seconds"] >= summary["loads_from"] else "; the run ended before"
        table.add_row("loads counted from", f"t = {summary['loads_from']:.4g} s (output.loads_from){note}")
    for name, value in summary["probe_max"].items():
        if value is not None:
            unit = f" {units[name]}" if name in units else ""
            table.add_row(f"max {name}", f"{value:.5g}{unit} at t = {summary['probe_max_time'][name]:.4g} s")
    table.add_row("results", f"{out}/")
    console.print(table)
    for warning in summary.get("warnings", []):
        console.print(f"[bold yellow]warning:[/] {escape(warning)}", highlight=False, soft_wrap=True)


def main() -> None:
    try:
        app()
    except KeyboardInterrupt:
        console.print("interrupted")
        sys.exit(130)


if __name__ == "__main__":
    main()
