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
