"""The measurement script behind ``python -m benchmarks`` reports what it ran.

Not a timing test (speed is measured in ``benchmarks/``, never asserted here): it checks that
``benchmarks.measure`` counts the particles the case has and the steps it was asked for, that
its rate is particles × steps / wall time, and that the floor process (one cached kernel, no
particle) holds less memory than a run with particles — the numbers RESULTS.md is built from.
"""

import json
import subprocess
import sys
from pathlib import Path

from sloshsph.config import resolve_case
from sloshsph.engine import Engine

ROOT = Path(__file__).resolve().parents[2]


def _measure(*args: str) -> dict:
    out = subprocess.run([sys.executable, "-m", "benchmarks.measure", *args], cwd=ROOT, check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def test_measure_reports_the_run_it_made():
    dx = 0.05
    row = _measure("benchmark-dam-break", "--dx", str(dx), "--steps", "4")
    engine = Engine(resolve_case("benchmark-dam-break", dx=dx))
    assert row["particles"] == engine.state.n
    assert row["fluid"] == engine.state.n_fluid
    assert row["steps"] == 4
    assert abs(row["rate"] - row["particles"] * 4 / row["wall"]) <= 1e-9 * row["rate"]
    floor = _measure("--floor")
    assert floor["particles"] == 0
    # the floor is a real process (interpreter, NumPy, Numba) and smaller than any run
    assert 20 * 2**20 < floor["peak_rss"] < row["peak_rss"]
    assert 0 < row["rss_file"] <= row["peak_rss"]
