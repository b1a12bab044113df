"""Parameter studies (``sloshsph sweep``): a small grid through a Dask LocalCluster and through
real ``dask scheduler`` / ``dask worker`` processes on 127.0.0.1, against the same cases run
one by one; a failing run; an interrupted study resumed; bad study files.

The runs are tiny (Kishev's tank at dx = 20 mm, 0.2–1.2 s).  A run's result does not depend
on the number of Numba threads (the pair loop's sums run in a fixed order), but a process that
compiled the kernels and one that loaded them from the cache may differ in the last bits
(seen after ~1 s of Kishev's flow), so the metrics are compared to 1e-6 relative — an error in
the study machinery (a wrong parameter, a swapped row) changes them by percent; only
``wall_seconds`` differs freely."""

from __future__ import annotations

import contextlib
import csv
import math
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from sloshsph.cli import app
from sloshsph.setup import resolve_case
from sloshsph.api import run
from sloshsph.sweep import Study, load_study, metrics_of, run_study

TINY = """
[study]
base = "kishev-2006"
metrics_from = 0.05
metrics = ["peak", "impulse", "max_elevation", "max_rise", "max_force", "leaked", "wall_time"]
{tables}
[study.set]
"particles.dx" = 0.02
"time.end" = {end}
"output.snapshots" = false
"output.plots" = false
"""
GRID = """
[study.grid]
"motion.period" = [1.0, 1.3]
"fill.0.depth" = [0.09, 0.12]
"""


def _write(folder: Path, tables: str = GRID, end: float = 0.2, name: str = "tiny.toml") -> Path:
    path = folder / name
    path.write_text(TINY.format(tables=tables, end=end), encoding="utf-8")
    return path


def _table(path: Path) -> list[dict]:
    with open(path, newline="", encoding="utf-8") as handle:
        rows = list(csv.DictReader(handle))
    for row in rows:
        row.pop("wall_seconds", None)
    return rows


def _one_by_one(study: Study) -> dict[str, dict]:
    """Each run of the study through sloshsph.simulation.run in this process."""
    out = {}
    for spec in study.runs:
        result = run(resolve_case(study.case_data(spec)), None, progress=False)
        out[spec.name] = metrics_of(result, study.metrics, study.metrics_from)
    return out


def _assert_equal_to(rows: list[dict], reference: dict[str, dict], study: Study) -> None:
    assert [r["run"] for r in rows] == [s.name for s in study.runs]
    for row in rows:
        assert row["status"] == "completed", row["error"]
        for column, value in reference[row["run"]].items():
            if column == "wall_seconds":
                continue
            assert float(row[column]) == pytest.approx(value, rel=1e-6, abs=1e-9), (row["run"], column)


def test_grid_on_a_local_cluster_equals_the_runs_one_by_one(tmp_path):
    study = load_study(_write(tmp_path))
    assert len(study.runs) == 4
    assert study.keys == ["motion.period", "fill.0.depth"]
    outcome = run_study(study, tmp_path / "out", workers=2, progress=False)
    assert not outcome.failed and not outcome.interrupted
    rows = _table(tmp_path / "out" / "results.csv")
    header = list(csv.reader(open(tmp_path / "out" / "results.csv")))[0]
    assert header[:3] == ["run", "motion.period", "fill.0.depth"] and header[-2:] == ["status", "error"]
    assert "peak.left_20mm" in header and "max_force.tank" in header
    _assert_equal_to(rows, _one_by_one(study), study)
    # the varied values in their columns; each run wrote its own folder
    assert [float(r["fill.0.depth"]) for r in rows] == [0.09, 0.12, 0.09, 0.12]
    for spec, row in zip(study.runs, rows):
        probes = np.genfromtxt(tmp_path / "out" / "runs" / spec.name / "probes.csv", delimiter=",", names=True)
        eta = probes["eta_left"]  # the run-up: highest reading less the first (6 digits in the CSV)
        assert float(row["max_rise.eta_left"]) == pytest.approx(eta[probes["time"] >= 0.05 - 1e-9].max() - eta[0], abs=2e-6)
        late = probes["time"] >= 0.05 - 1e-9  # metrics_from
        assert float(row["max_elevation.eta_left"]) == pytest.approx(eta[late].max(), rel=1e-5)
        p20 = probes["left_20mm"]
        assert float(row["peak.left_20mm"]) == pytest.approx(p20[late].max(), rel=1e-5)
        assert p20[late].max() < p20.max()  # the start-up spike is left out
    pytest.importorskip("pyarrow")
    import pyarrow.parquet as pq

    table = pq.read_table(tmp_path / "out" / "results.parquet")
    assert table.column("peak.left_20mm").to_pylist() == pytest.approx([float(r["peak.left_20mm"]) for r in rows])
    assert (tmp_path / "out" / "study.png").stat().st_size > 10_000


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextlib.contextmanager
def _loopback_cluster(workers: int, killable: bool = False):
    """A ``dask scheduler`` and ``workers`` ``dask worker`` processes on 127.0.0.1, stopped
    afterwards; with ``killable`` the last worker runs without a nanny (its process is the
    worker itself, so killing it loses the worker)."""
    dask = shutil.which("dask", path=os.path.dirname(sys.executable)) or shutil.which("dask")
    assert dask, "the dask command comes with dask[distributed]"
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
    procs = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port),
                               "--no-dashboard"], **quiet)]
    try:
        time.sleep(0.5)
        for k in range(workers):
            extra = ["--no-nanny"] if killable and k == workers - 1 else []
            procs.append(subprocess.Popen([dask, "worker", address, "--nthreads", "1", "--host", "127.0.0.1",
                                           "--no-dashboard", *extra], **quiet))
        from distributed import Client

        with Client(address, timeout="30s") as client:
            client.wait_for_workers(workers, timeout=60)
        yield address, procs
    finally:
        for proc in reversed(procs):
            proc.terminate()
        for proc in procs:
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                proc.kill()


def test_grid_on_a_real_scheduler_and_worker_processes(tmp_path):
    study = load_study(_write(tmp_path))
    with _loopback_cluster(2) as (address, _):
        result = CliRunner().invoke(app, ["sweep", str(tmp_path / "tiny.toml"), "-o", str(tmp_path / "out"),
                                          "--scheduler", address, "--quiet"])
    assert result.exit_code == 0, result.output
    _assert_equal_to(_table(tmp_path / "out" / "results.csv"), _one_by_one(study), study)


def test_a_lost_worker_loses_no_run(tmp_path):
    path = _write(tmp_path, '\n[study.grid]\n"motion.period" = [1.0, 1.1, 1.2, 1.3, 1.4, 1.5]\n', end=0.8)
    out = tmp_path / "out"
    with _loopback_cluster(2, killable=True) as (address, procs):
        cmd = [sys.executable, "-m", "sloshsph", "sweep", str(path), "-o", str(out), "--scheduler", address, "-q"]
        sweep = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        deadline = time.time() + 120
        while time.time() < deadline and not list(out.glob("runs/*/run.json")):
            time.sleep(0.02)
        procs[-1].kill()  # both workers are busy now: one run is lost with its worker
        text, _ = sweep.communicate(timeout=180)
    assert sweep.returncode == 0, text
    rows = _table(out / "results.csv")
    assert len(rows) == 6 and all(r["status"] == "completed" for r in rows)
    study = load_study(path)
    _assert_equal_to(rows, _one_by_one(study), study)


def test_a_failing_run_is_recorded_and_the_others_complete(tmp_path):
    # a sound speed of 0.3 m/s makes the density leave its bounds within a few steps
    path = _write(tmp_path, '\n[study.grid]\n"fluid.sound_speed" = ["auto", 0.3, "auto"]\n'
                            '"motion.period" = [1.3]\n')
    result = CliRunner().invoke(app, ["sweep", str(path), "-o", str(tmp_path / "out"), "--workers", "2", "-q"])
    assert result.exit_code == 1, result.output
    rows = list(csv.DictReader(open(tmp_path / "out" / "results.csv")))
    assert [r["status"] for r in rows] == ["completed", "failed", "completed"]
    assert "density left" in rows[1]["error"] and rows[1]["peak.left_20mm"] == ""
    assert rows[0]["peak.left_20mm"] == rows[2]["peak.left_20mm"] != ""
    assert "1 run(s) failed" in result.output


def test_interrupted_study_resumes_without_repeating_or_losing_a_run(tmp_path):
    tables = '\n[study.grid]\n"motion.period" = [1.0, 1.1, 1.2, 1.3, 1.4, 1.5]\n'
    path = _write(tmp_path, tables, end=1.2)
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "sloshsph", "sweep", str(path), "-o", str(out), "--workers", "1", "-q"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    deadline = time.time() + 120
    while time.time() < deadline and len(list(out.glob("runs/*/run.json"))) < 2:
        time.sleep(0.05)
    proc.send_signal(signal.SIGTERM)
    text, _ = proc.communicate(timeout=60)
    assert proc.returncode == 130, text
    assert "--resume" in text
    done = {p.parent.name: p.stat().st_mtime_ns for p in out.glob("runs/*/run.json")}
    assert 2 <= len(done) < 6, text
    partial = list(csv.DictReader(open(out / "results.csv")))
    assert sorted(r["run"] for r in partial) == sorted(done)

    again = CliRunner().invoke(app, ["sweep", str(path), "-o", str(out), "--workers", "1", "-q"])
    assert again.exit_code == 2 and "--resume" in again.output  # never overwrites a study
    resumed = CliRunner().invoke(app, ["sweep", str(path), "-o", str(out), "--resume", "--serial", "-q"])
    assert resumed.exit_code == 0, resumed.output
    assert f"{len(done)} already complete" in resumed.output
    for name, mtime in done.items():  # not repeated
        assert (out / "runs" / name / "run.json").stat().st_mtime_ns == mtime
    study = load_study(path)
    reference = run_study(study, tmp_path / "uninterrupted", serial=True, progress=False, plots=False)
    assert not reference.failed
    final, full = _table(out / "results.csv"), _table(tmp_path / "uninterrupted" / "results.csv")
    assert [r["run"] for r in final] == [r["run"] for r in full] == [s.name for s in study.runs]
    for a, b in zip(final, full):
        assert a["status"] == b["status"] == "completed" and a["motion.period"] == b["motion.period"]
        for column in study.metrics:
            if column != "wall_seconds":
                assert float(a[column]) == pytest.approx(float(b[column]), rel=1e-6, abs=1e-9), (a["run"], column)


@pytest.mark.parametrize("body, message", [
    ('[study]\nbase = "kishev-2006"\n[study.grid]\n"fill.0.dept" = [0.1]\n', "fill.0.dept: unknown key"),
    ('[study]\nbase = "kishev-2006"\n[study.grid]\n"fill.0.depth" = []\n', "study.grid.fill.0.depth: empty list"),
    ('[study]\nbase = "kishev-2006"\n', "nothing to vary"),
    ('[study]\nbase = "kishev-2006"\n[study.zip]\n"fill.0.depth" = [0.1, 0.12]\n"motion.period" = [1.0]\n',
     "study.zip: the lists must have equal lengths (fill.0.depth: 2, motion.period: 1)"),
    ('[study]\nbase = "kishev-2006"\nmetrics = ["peak", "speed"]\n[study.grid]\n"motion.period" = [1.0]\n',
     "unknown metric 'speed'"),
    ('[study]\nbase = "kishev-2006"\nmetrics = ["peak.nowhere"]\n[study.grid]\n"motion.period" = [1.0]\n',
     "no peak source 'nowhere'"),
    ('[study]\nbase = "no-such-case"\n[study.grid]\n"motion.period" = [1.0]\n', "no-such-case"),
    ('[study]\nbase = "kishev-2006"\ngird = 1\n', "study.gird: unknown key"),
    ('[study]\nbase = "kishev-2006"\nmetrics_from = -1\n[study.grid]\n"motion.period" = [1.0]\n',
     "study.metrics_from: expected a time"),
    ('[study]\nbase = "kishev-2006"\n[study.grid]\n"motion.period" = 1.0\n', "expected a list"),
    ('[study]\nbase = "kishev-2006"\n[study.grid]\n"motion.period" = [-1.0]\n', "motion.period"),
    ('[study]\nbase = "kishev-2006"\n[study.grid]\n"motion.period" = [1.0]\n[study.set]\n"motion.period" = 2.0\n',
     "given twice"),
    ("[study\n", "not valid TOML"),
    ('[case]\nname = "x"\n', "no [study] table"),
])
def test_bad_study_files_exit_2_naming_the_key(tmp_path, body, message):
    path = tmp_path / "bad.toml"
    path.write_text(body, encoding="utf-8")
    result = CliRunner().invoke(app, ["sweep", str(path), "-o", str(tmp_path / "out")])
    assert result.exit_code == 2, result.output
    assert message in " ".join(result.output.split())
    assert "Traceback" not in result.output
    assert not (tmp_path / "out").exists()


def test_builtin_studies_load():
    from sloshsph.sweep import builtin_study_names

    names = builtin_study_names()
    assert {"kishev-baffles", "bredmose-baffles", "resonance-map", "tld-tuning"} <= set(names)
    for name in names:  # each is valid TOML that resolves (tld-tuning's comment once was not)
        assert load_study(name).runs
    kishev = load_study("kishev-baffles")
    assert [r.params["case.description"] for r in kishev.runs] == ["no baffle", "vertical 0.05 m",
                                                                   "vertical 0.1 m", "arrow 0.1 m"]
    assert "max_force.baffle0" in kishev.metrics
    resonance = load_study("resonance-map")
    assert len(resonance.runs) == 45 and resonance.keys == ["fill.0.depth", "motion.period"]
    assert math.isclose(resolve_case(resonance.case_data(resonance.runs[0])).particles.dx, 0.01)
