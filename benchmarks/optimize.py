"""Overhead of the design optimiser (issue 22, ``sloshsph optimize``):

    python -m benchmarks.optimize [--trials 40] [--run 0.1]

A design of ``--trials`` trials on an analytic stand-in for a run (``toy`` below, through the
design file's ``runner`` hook: a 2-parameter quadratic that sleeps ``--run`` seconds, as a run
would take), timed from the command line as a user runs it, two ways:

* ``sloshsph optimize --serial`` (one trial after another in one process);
* ``sloshsph optimize --workers 2`` (a Dask LocalCluster, one single-threaded worker per core).

The optimiser's overhead per trial is the wall time not spent inside the trials:
``(wall − Σ task / concurrency) / trials``, a task being one trial as its worker timed it
(``task_seconds`` in its ``run.json``: the case checks, the runner, ``run.json``); it includes the
CLI's start, the cluster's start, Optuna's ask and tell (TPE) on the journal file, the case check
before each trial, scheduling, idle workers at the end, rewriting ``trials.csv`` after every
trial, and the figures, ``best.toml`` and ``report.html`` at the end.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DESIGN = """
[design]
base = "kishev-2006"
runner = "benchmarks.optimize:toy"
minimize = ["f"]
trials = {trials}
[design.parameters]
"motion.period" = {{low = 0.8, high = 1.8}}
"fill.0.depth" = {{low = 0.05, high = 0.2}}
[design.set]
"case.description" = "run {run}"
"""


def toy(case: dict, folder) -> dict:
    """A quadratic bowl in (period, depth), minimum 0 at (1.2 s, 0.1 m), after a pause as long
    as the number in the case's description (the stand-in run's length) [s]."""
    time.sleep(float(case["case"]["description"].split()[-1]))
    period, depth = float(case["motion"]["period"]), float(case["fill"][0]["depth"])
    return {"f": (period - 1.2) ** 2 + ((depth - 0.1) / 0.15) ** 2}


def _timed(cmd: list[str]) -> float:
    start = time.perf_counter()
    subprocess.run(cmd, check=True, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - start


def _tasks(out: Path) -> list[float]:
    return [json.loads(p.read_text())["task_seconds"] for p in sorted(out.glob("runs/*/run.json"))]


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=40)
    ap.add_argument("--run", type=float, default=0.1, help="seconds each stand-in run takes")
    args = ap.parse_args(argv)
    sloshsph = shutil.which("sloshsph", path=os.path.dirname(sys.executable)) or "sloshsph"
    work = Path(tempfile.mkdtemp(prefix="sloshsph-optimize-bench-"))
    design = work / "design.toml"
    design.write_text(DESIGN.format(trials=args.trials, run=args.run))
    print(f"# sloshsph optimize overhead: {args.trials} trials of a {args.run:g} s stand-in run (TPE), "
          f"{os.cpu_count()} cores", flush=True)
    print(f"{'mode':44s} {'wall s':>8s} {'Σ task s':>9s} {'overhead/trial':>15s}")
    for mode, extra, concurrency in (("sloshsph optimize --serial", ["--serial"], 1),
                                     ("sloshsph optimize --workers 2 (LocalCluster)", ["--workers", "2"], 2)):
        out = work / mode.split()[-1].strip("-()")
        wall = _timed([sloshsph, "optimize", str(design), "-o", str(out), "-q", *extra])
        tasks = _tasks(out)
        assert len(tasks) == args.trials, (mode, len(tasks))
        overhead = (wall - sum(tasks) / concurrency) / args.trials
        print(f"{mode:44s} {wall:8.2f} {sum(tasks):9.2f} {overhead:13.3f} s", flush=True)
    shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
