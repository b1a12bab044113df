"""Throughput of a parameter study (issue "Studies at scale"):

    python -m benchmarks.sweep [--runs 16] [--end 1.0]

A study of ``--runs`` small runs (Kishev's tank at dx = 10 mm, ``--end`` s of sway, one run per
excitation period) done four ways, each timed from the command line as a user would run it:

* one after another: a shell loop of ``sloshsph run`` (each run gets both cores);
* ``sloshsph sweep --serial`` (one after another in one process, both cores per run);
* ``sloshsph sweep`` (a Dask LocalCluster, one single-threaded worker per core);
* ``sloshsph sweep --scheduler tcp://127.0.0.1:PORT`` on a cluster of ``dask scheduler`` and
  two ``dask worker`` processes on the loopback (started before the clock runs; their start-up
  is reported apart).

The study machinery's overhead per run is the wall time not spent inside the runs:
``(wall − Σ task / concurrency) / runs``, a task being one run as its worker timed it (case
resolution, the run with its outputs, the metrics, ``run.json``); it includes the CLI's start,
the cluster's start, scheduling, idle workers at the end and writing ``results.csv``/plots.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

STUDY = """
[study]
base = "kishev-2006"
metrics = ["peak", "max_elevation", "max_force", "wall_seconds"]
[study.grid]
"motion.period" = [{periods}]
[study.set]
"particles.dx" = 0.01
"time.end" = {end}
"output.snapshots" = false
"output.plots" = false
"""


def _bin(name: str) -> str:
    return shutil.which(name, path=os.path.dirname(sys.executable)) or name


def _timed(cmd: list[str], env=None) -> float:
    start = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    return time.perf_counter() - start


def _tasks(out: Path) -> list[float]:
    return [json.loads(p.read_text())["task_seconds"] for p in sorted(out.glob("runs/*/run.json"))]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=16)
    ap.add_argument("--end", type=float, default=1.0, help="simulated seconds per run")
    args = ap.parse_args(argv)
    cores = os.cpu_count() or 1
    periods = [round(0.9 + 0.05 * k, 3) for k in range(args.runs)]
    work = Path(tempfile.mkdtemp(prefix="sloshsph-sweep-bench-"))
    study = work / "study.toml"
    study.write_text(STUDY.format(periods=", ".join(map(str, periods)), end=args.end))
    sloshsph, dask = _bin("sloshsph"), _bin("dask")
    # warm the kernel cache (a first run compiles for ~10 s; every mode below loads it)
    _timed([sloshsph, "run", "kishev-2006", "--dx", "0.02", "--end-time", "0.01", "-o", str(work / "warm"), "-q"])

    rows = []
    print(f"# sloshsph study benchmark: {args.runs} runs of kishev-2006 (dx 10 mm, {args.end:g} s), "
          f"{cores} cores", flush=True)
    print(f"{'mode':54s} {'wall s':>8s} {'runs/min':>9s} {'vs loop':>8s} {'Σ run s':>8s} {'overhead/run':>13s}")

    def show(mode, wall, tasks, concurrency, ref=None):
        overhead = (wall - sum(tasks) / concurrency) / args.runs
        speed = f"{ref / wall:.2f}×" if ref else "1.00×"
        print(f"{mode:54s} {wall:8.1f} {60 * args.runs / wall:9.1f} {speed:>8s} {sum(tasks):8.1f} "
              f"{overhead:11.2f} s", flush=True)
        rows.append({"mode": mode, "wall": wall, "tasks": sum(tasks), "overhead_per_run": overhead})

    # 1. a loop of sloshsph run, one after another
    start = time.perf_counter()
    loop_tasks = []
    for k, period in enumerate(periods):
        out = work / "loop" / f"run-{k}"
        loop_tasks.append(_timed([sloshsph, "run", "kishev-2006", "--dx", "0.01", "--end-time", str(args.end),
                                  "--set", f"motion.period={period}", "--set", "output.snapshots=false",
                                  "--set", "output.plots=false", "-o", str(out), "-q"]))
    loop = time.perf_counter() - start
    runs_only = [json.loads((work / "loop" / f"run-{k}" / "summary.json").read_text())["wall_seconds"]
                 for k in range(args.runs)]
    show("one after another: loop of `sloshsph run` (2 threads)", loop, runs_only, 1)

    # 2. serial study
    wall = _timed([sloshsph, "sweep", str(study), "-o", str(work / "serial"), "--serial", "-q"])
    show("sloshsph sweep --serial (2 threads per run)", wall, _tasks(work / "serial"), 1, loop)

    # 3. local cluster
    wall = _timed([sloshsph, "sweep", str(study), "-o", str(work / "local"), "-q"])
    show(f"sloshsph sweep (LocalCluster, {cores} workers × 1 thread)", wall, _tasks(work / "local"), cores, loop)

    # 4. a cluster of processes on the loopback
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    t0 = time.perf_counter()
    procs = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        time.sleep(0.5)
        for _ in range(2):
            procs.append(subprocess.Popen([dask, "worker", address, "--nthreads", "1", "--host", "127.0.0.1",
                                           "--no-dashboard"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        from distributed import Client

        with Client(address, timeout="30s") as client:
            client.wait_for_workers(2, timeout=60)
        cluster_start = time.perf_counter() - t0
        wall = _timed([sloshsph, "sweep", str(study), "-o", str(work / "cluster"), "--scheduler", address, "-q"])
        show("sloshsph sweep --scheduler (2 dask worker processes)", wall, _tasks(work / "cluster"), 2, loop)
        print(f"  (the loopback cluster took {cluster_start:.1f} s to start, not counted)")
    finally:
        for proc in reversed(procs):
            proc.terminate()
        for proc in procs:
            proc.wait(timeout=30)
    def metrics(mode):  # results.csv without wall_seconds, status and error (the last three)
        return [",".join(line.split(",")[:-3]) for line in (work / mode / "results.csv").read_text().splitlines()]

    for mode in ("local", "cluster"):
        agree = metrics(mode) == metrics("serial")
        print(f"  {mode} results equal to the serial study's: {agree}")
    shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
