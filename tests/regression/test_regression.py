"""The regression tier (see :mod:`tests.regression.harness`): every built-in case and a set of
option variants over ~50 steps reproduce their stored outputs — bitwise on the machine that
stored them.  Update on purpose only: ``python -m tests.regression.harness --update``, with
the reason in the commit message."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_builtin_cases_reproduce_their_stored_outputs():
    # a child process: the time loop must run kernels loaded from Numba's cache, as `sloshsph
    # run` does, not kernels this test process may have compiled itself (other tests call the
    # kernels directly), whose last bits differ
    result = subprocess.run([sys.executable, "-m", "tests.regression.harness"], cwd=ROOT, capture_output=True,
                            text=True, timeout=900)
    assert result.returncode == 0, result.stdout[-6000:] + result.stderr[-3000:]
    assert result.stdout.count("same") >= 31, result.stdout
