"""A run's speed when other work shares the cores: the default thread count against one thread.

    python -m benchmarks.load [--repeat K] [--end T]

The measured run is the issue's: ``sloshsph run kishev-2006 --dx 0.01 --end-time 0.3`` (outputs
off), its time loop's wall seconds from summary.json.  It runs with the default thread count
(adapted to the free cores, sloshsph.threads) and with ``--threads 1``, alternately, ``--repeat``
times each (the fastest kept), in four situations: an idle machine; beside one and beside two
other ``sloshsph run`` of the same case (default threads, started 3 s before, running
throughout); beside a busy process on every core.  Then two ``sloshsph sweep`` of four such runs
at once, default against ``--threads-per-run 1``.  Prints one row per situation with the ratio
default / one thread (the target: at most 1.3 beside other work; on an idle machine the default
should be the faster).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

OFF = ["--set", "output.snapshots=false", "--set", "output.plots=false", "--set", "output.report=false",
       "--set", "output.vtk=false", "--set", "output.final_checkpoint=false"]
CLI = [sys.executable, "-m", "sloshsph"]


def measured(tmp: Path, threads: int | None, end: float) -> float:
    """Wall seconds of the measured run's time loop."""
    out = tmp / f"measured-{time.time_ns()}"
    args = [*CLI, "run", "kishev-2006", "--dx", "0.01", "--end-time", str(end), "-q", "-o", str(out), *OFF]
    if threads:
        args += ["--threads", str(threads)]
    subprocess.run(args, check=True, capture_output=True, timeout=1200)
    return float(json.loads((out / "summary.json").read_text())["wall_seconds"])


def background_runs(tmp: Path, count: int) -> list[subprocess.Popen]:
    procs = []
    for k in range(count):
        args = [*CLI, "run", "kishev-2006", "--dx", "0.01", "--end-time", "60", "-q", "-o", str(tmp / f"bg{k}"), *OFF]
        procs.append(subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
    time.sleep(3.0)  # past their start-up: their time loops run
    return procs


def busy_loops(count: int) -> list[subprocess.Popen]:
    procs = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(count)]
    time.sleep(0.5)
    return procs


def stop(procs) -> None:
    for p in procs:
        p.kill()
    for p in procs:
        p.wait()


def sweep_pair(tmp: Path, threads: int | None, end: float) -> float:
    """Wall seconds of one of two sweeps of four runs started together (the slower of the two)."""
    study = tmp / f"study-{time.time_ns()}.toml"
    study.write_text(f"""
[study]
base = "kishev-2006"
metrics = ["wall_seconds"]
[study.grid]
"motion.period" = [1.2, 1.25, 1.3, 1.35]
[study.set]
"particles.dx" = 0.01
"time.end" = {end}
"output.snapshots" = false
"output.plots" = false
"output.report" = false
"output.final_checkpoint" = false
""")
    extra = ["--threads-per-run", str(threads)] if threads else []
    start = time.perf_counter()
    procs = [subprocess.Popen([*CLI, "sweep", str(study), "-o", str(tmp / f"sw{k}-{time.time_ns()}"), "-q", *extra],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL) for k in range(2)]
    for p in procs:
        p.wait()
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=3,
                        help="runs of each (the fastest kept: beside busy work one run varies by ±25 %%)")
    parser.add_argument("--end", type=float, default=0.3, help="the measured run's simulated time [s]")
    args = parser.parse_args()
    cores = os.cpu_count() or 1
    print(f"# sloshsph under load: kishev-2006 at 10 mm to {args.end} s, {cores} cores; time-loop wall seconds, "
          f"fastest of {args.repeat}")
    print(f"{'situation':<44} {'default':>9} {'1 thread':>9} {'ratio':>7}")
    situations = [("idle machine", lambda tmp: []),
                  ("beside 1 other sloshsph run", lambda tmp: background_runs(tmp, 1)),
                  ("beside 2 other sloshsph runs", lambda tmp: background_runs(tmp, 2)),
                  (f"beside a busy process on every core ({cores})", lambda tmp: busy_loops(cores))]
    with tempfile.TemporaryDirectory() as name:
        tmp = Path(name)
        measured(tmp, None, 0.01)  # fills the kernel cache
        for label, load in situations:
            procs = load(tmp)
            try:
                runs = {None: [], 1: []}
                for k in range(args.repeat):
                    for threads in ((None, 1) if k % 2 == 0 else (1, None)):
                        runs[threads].append(measured(tmp, threads, args.end))
            finally:
                stop(procs)
            auto, one = min(runs[None]), min(runs[1])
            print(f"{label:<44} {auto:9.2f} {one:9.2f} {auto / one:7.2f}", flush=True)
        auto = sweep_pair(tmp, None, args.end)
        one = sweep_pair(tmp, 1, args.end)
        print(f"{'two sweeps of 4 runs at once (whole time)':<44} {auto:9.2f} {one:9.2f} {auto / one:7.2f}", flush=True)


if __name__ == "__main__":
    main()
