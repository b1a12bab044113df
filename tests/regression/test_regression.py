"""The regression tier (see :mod:`tests.regression.harness`): every built-in case and a set of
option variants over ~50 steps reproduce their stored outputs — bitwise on the machine that
stored them.  Update on purpose only: ``python -m tests.regression.harness --update``, with
the reason in the commit message."""

import subprocess
import sys
from pathlib import Path

from tests.regression.harness import STATE, differences

ROOT = Path(__file__).resolve().parents[2]


# `make test`'s share of the tier: the thesis' Coulomb walls in 2D (a moving tank, a baffle, a
# dam break) and 3D, and the two modern wall treatments most used beside them
SUBSET = ["kishev-2006", "kishev-2006-baffle-0.1", "dam-break-koshizuka", "hydrostatic-3d",
          "kishev-2006+sph.boundary='mdbc'", "dam-break-koshizuka+sph.boundary='adami'+sph.kernel='cubic_spline'"]


def test_a_representative_subset_reproduces_its_stored_outputs():
    result = subprocess.run([sys.executable, "-m", "tests.regression.harness", *SUBSET], cwd=ROOT,
                            capture_output=True, text=True, timeout=900)
    assert result.returncode == 0, result.stdout[-6000:] + result.stderr[-3000:]
    assert result.stdout.count("same") == len(SUBSET), result.stdout


def test_builtin_cases_reproduce_their_stored_outputs():
    # a child process: the time loop must run kernels loaded from Numba's cache, as `sloshsph
    # run` does, not kernels this test process may have compiled itself (other tests call the
    # kernels directly), whose last bits differ
    result = subprocess.run([sys.executable, "-m", "tests.regression.harness"], cwd=ROOT, capture_output=True,
                            text=True, timeout=900)
    assert result.returncode == 0, result.stdout[-6000:] + result.stderr[-3000:]
    assert result.stdout.count("same") >= 31, result.stdout


def _record(fx, fy, fy_max, mz=(1e-15, -2e-15)):
    return {"summary": {"steps": 50, "force_max": {"tank_fx": max(fx), "tank_fy": fy_max}},
            "probes": {}, "forces": {"tank_fx": fx, "tank_fy": fy, "tank_mz": list(mz)},
            "state": {key: {"sha256": "", "sum": 1.0, "sum_sq": 1.0, "min": 0.0, "max": 2.0} for key in STATE}}


def test_a_force_component_is_judged_on_its_bodys_scale_between_cpus():
    """Off the reference's machine (rtol 1e-6): a cross-tank force that is round-off (1e-14 N
    beside 0.03 N, as in spheric-10-3d) may differ wholly, a real component may not."""
    stored = _record([0.01, 0.03], [2.6e-14, -3.2e-14], 7.7e-14)
    assert differences(_record([0.01, 0.03], [-2.9e-14, -3.3e-14], 7.0e-14), stored, exact=False) == []
    assert differences(_record([0.01, 0.03], [-2.9e-14, -3.3e-14], 7.0e-14), stored, exact=True) != []
    moved = differences(_record([0.01, 0.03 * (1 + 1e-5)], [2.6e-14, -3.2e-14], 7.7e-14), stored, exact=False)
    assert [line.split(":")[0] for line in moved] == ["summary.force_max", "forces.tank_fx"]
    # 1e-6 of the body's force is the bar for its round-off components too
    assert differences(_record([0.01, 0.03], [2.6e-14, 1e-7], 7.7e-14), stored, exact=False) != []
    # a moment that is round-off throughout (a still tank about its centre): on the forces'
    # scale times the positions' extent (2 m here), 1e-6 of 0.06 N·m
    assert differences(_record([0.01, 0.03], [2.6e-14, -3.2e-14], 7.7e-14, mz=(3e-15, 1e-15)), stored,
                       exact=False) == []
    assert differences(_record([0.01, 0.03], [2.6e-14, -3.2e-14], 7.7e-14, mz=(1e-7, 1e-15)), stored,
                       exact=False) != []
