"""``sloshsph optimize`` from the command line: a design on the analytic toy runner
(``tests/examples/toy_objective.py``) through a local Dask cluster of two workers in a
subprocess; a search stopped by SIGTERM and resumed without repeating or losing a trial; bad
input exits 2 with one line; and one real SPH smoke of the built-in ``kishev-baffle-design``.

The toy runner is imported on the Dask workers from the current folder (the repository root,
where the tests run): the CLI's own ``sys.path`` does not hold it."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from sloshsph.cli import app
from sloshsph.setup import resolve_case

ROOT = Path(__file__).resolve().parents[2]
# the console script (as a user runs it): the current folder is not on its sys.path
_SCRIPT = Path(sys.executable).with_name("sloshsph")
SLOSHSPH = [str(_SCRIPT)] if _SCRIPT.is_file() else [sys.executable, "-m", "sloshsph"]
DESIGN = """
[design]
base = "kishev-2006"
runner = "tests.examples.toy_objective:{runner}"
minimize = ["f"]
trials = {trials}
[design.parameters]
"motion.period" = {{low = 0.8, high = 1.8}}
"fill.0.depth" = {{low = 0.05, high = 0.2}}
"""


def _design(folder: Path, runner: str = "quadratic", trials: int = 6) -> Path:
    path = folder / "design.toml"
    path.write_text(DESIGN.format(runner=runner, trials=trials), encoding="utf-8")
    return path


def _rows(path: Path) -> list[dict]:
    with open(path, newline="", encoding="utf-8") as handle:
        return list(csv.DictReader(handle))


def _finished(rows: list[dict]) -> list[dict]:
    return [r for r in rows if r["status"] in ("completed", "infeasible", "failed")]


def test_optimize_end_to_end_on_a_local_cluster(tmp_path):
    out = tmp_path / "out"
    cmd = [*SLOSHSPH, "optimize", str(_design(tmp_path)), "-o", str(out), "--trials", "6", "--workers", "2", "-q"]
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "Traceback" not in done.stderr
    rows = _rows(out / "trials.csv")
    assert [int(r["trial"]) for r in rows] == list(range(6))
    assert all(r["status"] == "completed" for r in rows)
    best = min(rows, key=lambda r: float(r["f"]))
    assert f"best (trial {best['trial']})" in " ".join(done.stderr.split())
    for row in rows:  # each trial's run folder, written on a worker
        folder = out / "runs" / f"trial-{int(row['trial']):04d}"
        toy = json.loads((folder / "toy.json").read_text())
        assert f"{toy['f']:.8g}" == row["f"]
        assert json.loads((folder / "run.json").read_text())["status"] == "completed"
    case = resolve_case(out / "best.toml")
    assert f"{case.motion.period:.8g}" == best["motion.period"]
    for name in ("history.png", "importances.png", "report.html", "journal.log", "design.json"):
        assert (out / name).is_file(), name


def test_a_search_stopped_by_sigterm_resumes_without_repeating_a_trial(tmp_path):
    out = tmp_path / "out"
    path = _design(tmp_path, runner="slow_quadratic", trials=10)
    cmd = [*SLOSHSPH, "optimize", str(path), "-o", str(out), "--workers", "2", "-q"]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    deadline = time.time() + 180
    while time.time() < deadline:
        if (out / "trials.csv").is_file() and len(_finished(_rows(out / "trials.csv"))) >= 3:
            break
        time.sleep(0.05)
    proc.send_signal(signal.SIGTERM)
    text, _ = proc.communicate(timeout=120)
    assert proc.returncode == 130, text
    assert "--resume" in text and "Traceback" not in text, text
    before = _finished(_rows(out / "trials.csv"))
    assert 3 <= len(before) < 10, text
    stamps = {r["trial"]: (out / "runs" / f"trial-{int(r['trial']):04d}" / "run.json").stat().st_mtime_ns
              for r in before}

    again = CliRunner().invoke(app, ["optimize", str(path), "-o", str(out), "-q"])
    assert again.exit_code == 2 and "--resume" in again.output  # never overwrites a design
    resumed = subprocess.run([*SLOSHSPH, "optimize", str(path), "-o", str(out), "--resume", "--serial", "-q"],
                             cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert resumed.returncode == 0, resumed.stdout + resumed.stderr
    assert f"{len(before)} before" in resumed.stderr
    rows = _rows(out / "trials.csv")
    finished = _finished(rows)
    assert len(finished) == 10  # the budget, no more, no less
    assert len({r["trial"] for r in finished}) == 10
    assert len({(r["motion.period"], r["fill.0.depth"]) for r in finished}) == 10  # no trial run twice
    by_number = {r["trial"]: r for r in rows}
    for row in before:  # the trials done before the stop are kept as they were, not run again
        assert by_number[row["trial"]] == row
        folder = out / "runs" / f"trial-{int(row['trial']):04d}"
        assert (folder / "run.json").stat().st_mtime_ns == stamps[row["trial"]]
    for row in rows:  # a trial stopped in flight: its parameters run once more, as a new trial
        if row["status"] == "interrupted":
            same = [r for r in finished if (r["motion.period"], r["fill.0.depth"]) ==
                    (row["motion.period"], row["fill.0.depth"])]
            assert len(same) == 1 and int(same[0]["trial"]) > int(row["trial"])


def _one_line(result) -> str:
    assert result.exit_code == 2, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:") and "Traceback" not in result.output, result.output
    return lines[0]


@pytest.mark.parametrize("parameters, extra, message", [
    ('"fill.0.dept" = {low = 0.05, high = 0.2}', "", "design.parameters.fill.0.dept: unknown case key"),
    ('"fill.0.depth" = {low = 0.2, high = 0.05}', "", "low must be below high"),
    ('"fill.0.depth" = {low = 0.05, high = 0.2}', 'maximize = ["peak.nowhere"]', "no peak source 'nowhere'"),
    ('"fill.0.depth" = {low = 0.05, high = 0.2}', 'maximize = ["speed"]', "unknown metric 'speed'"),
])
def test_bad_designs_exit_2_with_one_line(tmp_path, parameters, extra, message):
    path = tmp_path / "bad.toml"
    objective = extra or 'minimize = ["peak.left_20mm"]'
    path.write_text(f'[design]\nbase = "kishev-2006"\n{objective}\n[design.parameters]\n{parameters}\n')
    line = _one_line(CliRunner().invoke(app, ["optimize", str(path), "-o", str(tmp_path / "out")]))
    assert message in line
    assert not (tmp_path / "out").exists()


def test_bad_commands_exit_2_with_one_line(tmp_path):
    runner = CliRunner()
    assert "neither a TOML file nor a built-in design" in _one_line(runner.invoke(app, ["optimize", "no-such-design"]))
    busy = tmp_path / "busy"
    busy.mkdir()
    (busy / "notes.txt").write_text("mine")
    path = _design(tmp_path)
    cwd = os.getcwd()
    os.chdir(ROOT)  # the runner is imported from the current folder
    try:
        assert "not empty" in _one_line(runner.invoke(app, ["optimize", str(path), "-o", str(busy)]))
        assert "--set fill.0.depth: is a parameter" in _one_line(
            runner.invoke(app, ["optimize", str(path), "-o", str(tmp_path / "o"), "--set", "fill.0.depth=0.1"]))
        assert "unknown key" in _one_line(
            runner.invoke(app, ["optimize", str(path), "-o", str(tmp_path / "o"), "--set", "fill.0.dept=0.1"]))
    finally:
        os.chdir(cwd)
    listed = runner.invoke(app, ["optimize", "--list"])
    assert listed.exit_code == 0 and "kishev-baffle-design" in listed.output


def test_no_feasible_trial_exits_1(tmp_path):
    path = _design(tmp_path, trials=2)
    path.write_text(path.read_text().replace('minimize = ["f"]', 'minimize = ["f"]\nconstraints = ["motion.period >= 5"]'))
    result = CliRunner().invoke(app, ["optimize", str(path), "-o", str(tmp_path / "out"), "--serial", "-q"])
    assert result.exit_code == 1, result.output
    text = " ".join(result.output.split())
    assert "no trial completed within the constraints" in text and "100 refused" in text


@pytest.mark.slow
def test_the_builtin_baffle_design_runs_real_trials(tmp_path):
    """Two real SPH trials of the built-in design at dx = 20 mm to 1.3 s (its metrics count
    from 1 s), then ``sloshsph run best.toml``."""
    out = tmp_path / "design"
    done = subprocess.run([*SLOSHSPH, "optimize", "kishev-baffle-design", "-o", str(out), "--trials", "2",
                           "--set", "particles.dx=0.02", "--set", "time.end=1.3", "--set", "output.snapshots=false",
                           "--serial", "-q"], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr
    rows = _rows(out / "trials.csv")
    ran = _finished(rows)
    assert len(ran) == 2 and all(r["status"] == "completed" for r in ran), rows
    assert all(float(r["peak.left_20mm"]) > 0 and float(r["max_force.baffle0"]) > 0 for r in ran)
    for r in rows:  # a slot under two particle spacings is refused by the case check, not run
        if r["status"] == "refused":
            assert r["baffle.0.shape"] == "perforated" and "baffle.0.openings" in r["error"], r
    best = json.loads((out / "design.json").read_text())
    assert best["objectives"] == {"peak.left_20mm": "minimize", "max_force.baffle0": "minimize"}
    text = (out / "best.toml").read_text()
    chosen = int(text.split("trial ", 1)[1].split()[0])
    folder = out / "runs" / f"trial-{chosen:04d}"
    assert resolve_case(out / "best.toml") == resolve_case(folder / "config.toml")
    assert (out / "pareto.png").is_file() and (out / "report.html").is_file()
    assert f"runs/trial-{chosen:04d}/report.html" in (out / "report.html").read_text()
    run = subprocess.run([*SLOSHSPH, "run", str(out / "best.toml"), "-o", str(tmp_path / "again"),
                          "--end-time", "0.2", "-q"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout + run.stderr
