"""The public Python API, as the README and examples/python_api.py use it."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import sloshsph as ss

ROOT = Path(__file__).resolve().parents[2]


def test_dir_lists_the_api():
    names = set(dir(ss))
    assert {"load_case", "run", "cases", "Case", "Result", "CaseError", "RunFailed", "load_study",
            "run_study"} <= names
    assert "kishev-2006" in ss.cases()


def test_load_case_validates_as_the_command_line_does():
    with pytest.raises(ss.CaseError, match=r"^sph\.boundary: must be one of"):
        ss.load_case("kishev-2006", set={"sph.boundary": "magnets"})
    with pytest.raises(ss.CaseError, match=r"^baffle\.0: the baffle reaches outside the tank"):
        ss.load_case("kishev-2006", set={"baffle": [{"shape": "vertical", "x": 0.3, "height": 0.5,
                                                     "thickness": 0.006}]})


def test_a_changed_copy_is_validated_and_leaves_the_original_alone():
    case = ss.load_case("kishev-2006", dx=0.01, set={"sph.boundary": "lennard_jones"})
    before = case.model_dump()
    copy = case.replace(set={"fill.0.depth": 0.09, "sph.kernel": "cubic_spline"}, end_time=0.5)
    assert copy.fill[0].depth == 0.09 and copy.sph.kernel == "cubic_spline" and copy.time.end == 0.5
    assert copy.sph.boundary == "lennard_jones" and copy.particles.dx == 0.01  # the rest kept
    assert case.model_dump() == before and case.fill[0].depth == 0.12  # the original unchanged
    assert copy.derived.max_fluid_height == pytest.approx(0.09)  # the derived follow the copy
    with pytest.raises(ss.CaseError, match=r"^fill\.0\.depth"):
        case.replace(set={"fill.0.depth": -1.0})
    with pytest.raises(Exception):
        case.sph.kernel = "gaussian"  # a resolved case is immutable


def test_run_returns_data_frames(tmp_path):
    case = ss.load_case("kishev-2006", dx=0.02, end_time=0.05, set={"output.snapshots": False})
    res = ss.run(case, out=tmp_path / "k", progress=False)
    assert isinstance(res.probes, pd.DataFrame)
    assert list(res.probes.columns) == ["time", "left_100mm", "left_20mm", "eta_left"]
    written = pd.read_csv(tmp_path / "k" / "probes.csv")
    assert np.allclose(written.to_numpy(), res.probes[written.columns].to_numpy(), rtol=1e-5, atol=1e-6)
    assert {"tank_fx", "tank_fy", "tank_mz"} <= set(res.forces.columns)
    assert list(res.impacts.columns) == ["probe", "threshold", "start", "time", "peak", "rise_time", "duration",
                                         "impulse"]
    assert res.summary["status"] == "completed" and res.summary["steps"] > 0
    assert res.particles.n == res.summary["particles_fluid"] + res.summary["particles_boundary"]


def test_the_example_script_runs(tmp_path):
    done = subprocess.run([sys.executable, str(ROOT / "examples" / "python_api.py"), "--end-time", "0.1",
                           "--out", str(tmp_path)], capture_output=True, text=True, timeout=900, cwd=ROOT)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "no baffle" in done.stdout and "baffle 0.1 m" in done.stdout and "takes" in done.stdout
    assert (tmp_path / "no-baffle" / "summary.json").is_file() and (tmp_path / "baffle-0.1-m" / "probes.csv").is_file()
