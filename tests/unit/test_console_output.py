"""What a user reads in the terminal: the run summary and the progress bar."""

import io
import re
from pathlib import Path

import pytest
from rich.console import Console

from sloshsph import cli
from sloshsph.setup import resolve_case
from sloshsph.simulation import Progress

ANSI = re.compile(r"\x1b\[[0-9;?]*[a-zA-Z]")


def _console(width: int) -> tuple[Console, io.StringIO]:
    buffer = io.StringIO()
    return Console(file=buffer, width=width, force_terminal=True), buffer


def test_summary_gives_each_probe_maximum_its_unit(monkeypatch):
    case = resolve_case("benchmark-dam-break", [])
    kinds = {p.type for p in case.probe}
    assert {"pressure", "front"} <= kinds  # the case has both a pressure [Pa] and a length [m] probe
    console, buffer = _console(120)
    monkeypatch.setattr(cli, "console", console)
    names = [p.name for p in case.probe]
    summary = {"status": "completed", "particles_fluid": 10, "particles_boundary": 5, "steps": 3,
               "simulated_seconds": 0.1, "wall_seconds": 1.0, "compile_seconds": 0.5,
               "particle_steps_per_second": 45.0, "leaked_particles": 0,
               "probe_max": {name: 1234.5 for name in names}, "probe_max_time": {name: 0.05 for name in names}}
    cli._print_summary(summary, Path("out/x"), {p.name: cli.PROBE_UNITS[p.type] for p in case.probe})
    text = ANSI.sub("", buffer.getvalue())
    for probe in case.probe:
        unit = {"pressure": "Pa", "front": "m", "elevation": "m"}[probe.type]
        assert re.search(rf"max {re.escape(probe.name)}\s+1234\.5 {unit} at t = 0\.05 s", text), text


@pytest.mark.parametrize("width", [80, 100, 160])
def test_progress_line_fits_the_terminal(width):
    # at 80 columns the elapsed and remaining times must not be cut (rich marks a cut column
    # with "…"); the step count is shown where there is room for it
    console, buffer = _console(width)
    bar = Progress(0.2, 21002, console)
    bar.update(0.1, 3171)
    bar.progress.refresh()
    bar.close()
    line = ANSI.sub("", buffer.getvalue()).strip().splitlines()[-1]
    assert len(line) <= width and "…" not in line, line
    assert re.search(r"t = 0\.1000 s .* 50\.0 % .*particle-steps/s \d+:\d\d:\d\d \S+$", line), line
    assert ("3171 steps" in line) == (width >= 110)


@pytest.mark.parametrize("study", ["resonance-map", "kishev-baffles"])
def test_study_table_headers_stay_whole_at_80_columns(study, monkeypatch):
    """``sloshsph sweep``'s table in an 80-column terminal: short headers (section, name,
    unit on lines of their own) that no column cuts into fragments ("0.dep", "ta_le"); the
    metrics that do not fit are named below it."""
    from types import SimpleNamespace

    from sloshsph.sweep import load_study

    spec = load_study(study)
    rows = {run.name: {"status": "completed", "metrics": {m: 1234.5678 for m in spec.metrics}}
            for run in spec.runs[:4]}
    outcome = SimpleNamespace(rows=rows, ran=list(rows), skipped=[], wall_seconds=1.0, out=Path("out"), figures=[])
    console, buffer = _console(80)
    monkeypatch.setattr(cli, "out_console", console)
    monkeypatch.setattr(cli, "console", _console(80)[0])
    cli._print_study(spec, outcome)
    text = ANSI.sub("", buffer.getvalue())
    lines = text.splitlines()
    assert max(len(line) for line in lines) <= 80
    header = "\n".join(lines[:lines.index(next(line for line in lines if "─" in line))])
    words = set(header.split())
    for key in spec.keys:
        assert key.rpartition(".")[2] in words, header
    assert {"run", "status", "peak", "left_20mm", "[Pa]"} <= words, header
    if study == "resonance-map":
        assert {"depth", "period", "[m]", "[s]", "eta_left"} <= words, header
    table, notes = cli.study_table(spec, outcome, 80)
    shown = len(table.columns) - 2 - len(spec.keys)
    assert 1 <= shown <= 6
    if shown < len(spec.metrics):  # the rest are named, not silently dropped
        assert all(m in text for m in spec.metrics[shown:]) and "results.csv" in notes[0]
    assert "1234.5678" not in text and "1235" in text
