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
    assert "open" in names and "open" not in ss.__all__  # `from sloshsph import *` keeps the built-in open


def test_cases_with_their_descriptions():
    """Issue 38: ss.cases() named the cases only; describe=True adds what `sloshsph cases` prints."""
    names = ss.cases()
    described = ss.cases(describe=True)
    assert isinstance(names, list) and list(described) == names
    assert described["kishev-2006"].startswith("Kishev et al. (2006)")


def test_dir_of_a_case_shows_its_sections_and_methods():
    """Issue 38: dir(case) listed pydantic's methods; now the tables and sloshsph's own methods."""
    case = ss.load_case("kishev-2006")
    names = dir(case)
    assert {"case", "time", "tank", "fill", "motion", "sph", "probe", "output", "derived", "replace",
            "save"} <= set(names)
    assert "model_validate" not in names and "model_json_schema" not in names and len(names) < 25
    assert {"boundary", "kernel", "coulomb"} <= set(dir(case.sph)) and "model_copy" not in dir(case.sph)
    assert case.model_dump()["case"]["name"] == "kishev-2006"  # pydantic's methods still work


def test_a_case_saved_as_toml_reads_back(tmp_path):
    """Issue 38: Case.save writes a commented case file that load_case reads back as the case."""
    case = ss.load_case("kishev-2006", dx=0.02, set={"sph.boundary": "lennard_jones", "fill.0.depth": 0.1})
    path = case.save(tmp_path / "mine.toml")
    text = path.read_text(encoding="utf-8")
    assert "# initial fluid particle spacing [m]\ndx = 0.02" in text and "chamfer_top = " in text  # every key
    again = ss.load_case(path)
    assert again.model_dump(exclude={"case": {"source_dir"}}) == case.model_dump(exclude={"case": {"source_dir"}})
    # a case read from a file keeps the folder its relative paths are read from
    (tmp_path / "elsewhere").mkdir()
    copy = ss.load_case(again.save(tmp_path / "elsewhere" / "copy.toml"))
    assert copy == again and copy.case.source_dir == str(tmp_path.resolve())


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
    # issue 38: ss.open gives the finished run's Result back from its folder
    back = ss.open(tmp_path / "k")
    assert back.summary == res.summary and back.out == tmp_path / "k"
    assert list(back.probes.columns) == list(res.probes.columns)
    assert np.allclose(back.probes.to_numpy(), written.to_numpy())
    assert list(back.forces.columns) == list(res.forces.columns)
    assert list(back.motion.columns) == list(res.motion.columns)
    assert list(back.impacts.columns) == list(res.impacts.columns) and len(back.impacts) == len(res.impacts)
    assert set(back.events) == set(res.events)
    assert back.case == res.case == case
    with pytest.raises(AttributeError, match="snapshots"):
        back.particles
    with pytest.raises(ss.RunFolderError, match="not a finished run's output folder"):
        ss.open(tmp_path)


def test_the_example_script_runs(tmp_path):
    done = subprocess.run([sys.executable, str(ROOT / "examples" / "python_api.py"), "--end-time", "0.1",
                           "--out", str(tmp_path)], capture_output=True, text=True, timeout=900, cwd=ROOT)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "no baffle" in done.stdout and "baffle 0.1 m" in done.stdout and "takes" in done.stdout
    assert (tmp_path / "no-baffle" / "summary.json").is_file() and (tmp_path / "baffle-0.1-m" / "probes.csv").is_file()
