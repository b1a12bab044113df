"""One measurement, run in its own process so that its peak memory and thread count are its
own:

    python -m benchmarks.measure CASE [--dx DX] [--steps N | --full] [--set KEY=VALUE ...]

prints one JSON line: particles, steps, wall seconds (compile/load excluded), particle-steps/s,
compile/load seconds, peak RSS and resident file-backed pages at the end [bytes] and Numba
threads.  ``--full`` runs the case to its end
time through :func:`sloshsph.simulation.run` (what ``sloshsph run`` does, outputs off);
otherwise N steps of the bare engine are timed after three settling steps (``--repeat R``:
R chunks of N steps, the fastest kept).
"""

from __future__ import annotations

import argparse
import json
import resource
import time

import numba


def _peak_rss() -> int:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def _rss_file() -> int | None:
    """Resident file-backed pages now [bytes] (Linux: shared-library code, mostly LLVM's),
    the part of the RSS that does not grow with the particles."""
    try:
        with open("/proc/self/status") as status:
            for line in status:
                if line.startswith("RssFile:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return None


def measure_steps(name: str, dx: float | None, steps: int, overrides: list[str], repeat: int = 1) -> dict:
    from sloshsph.config import resolve_case
    from sloshsph.engine import Engine
    from sloshsph.integrators import INTEGRATORS
    from sloshsph.probes import ProbeSet
    from sloshsph.simulation import _warm_up

    case = resolve_case(name, ["output.snapshots=false", "output.plots=false", *overrides], dx=dx)
    engine = Engine(case)
    integrator = INTEGRATORS[case.time.integrator](engine)
    probes = ProbeSet(engine)
    compile_s = _warm_up(engine, probes)
    t = 0.0
    for _ in range(3):
        t += integrator.step(t)
    best = float("inf")
    for _ in range(repeat):  # best of `repeat` equal chunks: the machine's noise is ±5 %
        start = time.perf_counter()
        for _ in range(steps):
            t += integrator.step(t)
        best = min(best, time.perf_counter() - start)
    n = engine.state.n
    return {"case": name, "particles": n, "fluid": engine.state.n_fluid, "steps": steps, "wall": best,
            "rate": n * steps / best, "compile": compile_s, "repeat": repeat}


def measure_full(name: str, dx: float | None, overrides: list[str], end: float | None) -> dict:
    from sloshsph.config import resolve_case
    from sloshsph.simulation import run

    case = resolve_case(name, ["output.snapshots=false", "output.plots=false", *overrides], dx=dx,
                        end_time=end)
    s = run(case, None, progress=False).summary
    n = s["particles_fluid"] + s["particles_boundary"]
    return {"case": name, "particles": n, "fluid": s["particles_fluid"], "steps": s["steps"],
            "wall": s["wall_seconds"], "rate": s["particle_steps_per_second"], "compile": s["compile_seconds"],
            "end": case.time.end}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("case")
    parser.add_argument("--dx", type=float, default=None)
    parser.add_argument("--steps", type=int, default=100)
    parser.add_argument("--full", action="store_true")
    parser.add_argument("--end", type=float, default=None)
    parser.add_argument("--set", action="append", default=[])
    parser.add_argument("--repeat", type=int, default=1, help="time this many chunks of --steps, keep the best")
    args = parser.parse_args()
    if args.full:
        row = measure_full(args.case, args.dx, args.set, args.end)
    else:
        row = measure_steps(args.case, args.dx, args.steps, args.set, args.repeat)
    row.update(peak_rss=_peak_rss(), rss_file=_rss_file(), threads=numba.get_num_threads())
    print(json.dumps(row))


if __name__ == "__main__":
    main()
