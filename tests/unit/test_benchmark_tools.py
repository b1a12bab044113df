"""The measurement script behind ``python -m benchmarks`` reports what it ran.

Not a timing test (speed is measured in ``benchmarks/``, never asserted here): it checks that
``benchmarks.measure`` counts the particles the case has and the steps it was asked for, that
its rate is particles × steps / wall time, and that the floor process (one cached kernel, no
particle) holds less memory than a run with particles — the numbers RESULTS.md is built from.
"""

from benchmarks.__main__ import measure
from sloshsph.setup import resolve_case
from sloshsph.engine import Engine


def test_measure_reports_the_run_it_made():
    dx = 0.05
    row = measure("benchmark-dam-break", dx=dx, steps=4)
    engine = Engine(resolve_case("benchmark-dam-break", dx=dx))
    assert row["particles"] == engine.particles.n
    assert row["fluid"] == engine.particles.n_fluid
    assert row["steps"] == 4
    assert abs(row["rate"] - row["particles"] * 4 / row["wall"]) <= 1e-9 * row["rate"]
    floor = measure("benchmark-dam-break", floor=True)
    assert floor["particles"] == 0
    # the floor is a real process (interpreter, NumPy, Numba) and smaller than any run
    assert 20 * 2**20 < floor["peak_rss"] < row["peak_rss"]
    assert 0 < row["rss_file"] <= row["peak_rss"]
