"""Time of one rate evaluation (binning + pair loop, ~98 % of a step) as a run goes on:

    python -m benchmarks.evaluate_times [CASE] [--dx DX] [--at T ...] [--calls N] [--chunks K]

advances ``CASE`` (default ``benchmark-dam-break``) through the times ``--at`` (default 0.005,
0.06, 0.15, 0.2 s), re-sorts the particles by cell at each and prints the best of K chunks of N
``Engine.evaluate`` calls there [µs].  The pair loop's cost depends on how disordered the flow
is, so A/B comparisons of it (RESULTS.md, "Tried and rejected") run this for the old and the
new code in alternating processes.
"""

from __future__ import annotations

import argparse
import time

from sloshsph.setup import resolve_case
from sloshsph.simulation import build_parts


def best_time(fn, calls: int, chunks: int) -> float:
    fn()
    best = float("inf")
    for _ in range(chunks):
        start = time.perf_counter()
        for _ in range(calls):
            fn()
        best = min(best, (time.perf_counter() - start) / calls)
    return best * 1e6


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("case", nargs="?", default="benchmark-dam-break")
    parser.add_argument("--dx", type=float, default=None)
    parser.add_argument("--at", type=float, nargs="+", default=[0.005, 0.06, 0.15, 0.2])
    parser.add_argument("--calls", type=int, default=60)
    parser.add_argument("--chunks", type=int, default=10)
    args = parser.parse_args()
    case = resolve_case(args.case, ["output.snapshots=false", "output.plots=false"], dx=args.dx)
    parts = build_parts(case)
    engine = parts.engine
    follow = parts.state.per_particle(engine.particles)
    t = 0.0
    print(f"# {args.case}: {engine.particles.n} particles; best of {args.chunks} × {args.calls} evaluate calls")
    for at in sorted(args.at):
        while t < at:
            t += parts.integrator.step(parts.state, engine.particles, engine, t)
        engine.grid.build(engine.particles.x)
        engine.sort_by_cell(follow)
        print(f"t = {t:.3f} s   evaluate {best_time(lambda: engine.evaluate(follow), args.calls, args.chunks):8.1f} µs",
              flush=True)


if __name__ == "__main__":
    main()
