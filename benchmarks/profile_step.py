"""Where one step's time goes, kernel by kernel, on ``benchmark-dam-break`` (or any case):

    python -m benchmarks.profile_step [CASE] [--dx DX] [--repeat N]

Each part of a leap-frog step is called ``--repeat`` times on the running state (after 20
settling steps, or from ``--at`` T seconds on) and its mean time printed (with a pair list, its loop and
its build too); the pair loop is also timed in its gather form
(each pair twice, the reference of the tests) and with float32 copies of the per-particle
arrays other than positions (the float32 experiment of benchmarks/RESULTS.md), with the
largest relative change of the rates that float32 causes.
"""

from __future__ import annotations

import argparse

import numpy as np

from benchmarks.evaluate_times import best_time
from sloshsph.physics.eos import update_pressure
from sloshsph.physics.rates import compute_rates, compute_rates_gather
from sloshsph.setup import resolve_case
from sloshsph.state import FLUID
from sloshsph.simulation import build_parts


def timed(fn, repeat):
    """Mean time of ``repeat`` calls after one untimed call [ms]."""
    return best_time(fn, repeat, 1) * 1e-3


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("case", nargs="?", default="benchmark-dam-break")
    parser.add_argument("--dx", type=float, default=None)
    parser.add_argument("--repeat", type=int, default=50)
    parser.add_argument("--set", action="append", default=[])
    parser.add_argument("--at", type=float, default=0.0, help="advance to this time first [s]")
    args = parser.parse_args()
    case = resolve_case(args.case, ["output.snapshots=false", "output.plots=false", *args.set], dx=args.dx)
    parts = build_parts(case)
    e, integrator, state = parts.engine, parts.integrator, parts.state
    s = e.particles
    t = 0.0
    for _ in range(20):
        t += integrator.step(state, s, e, t)
    while t < args.at:
        t += integrator.step(state, s, e, t)
    d = case.derived
    r = e.rates_now
    follow = state.per_particle(s)
    args_rates = lambda: (s.x, s.v, e.viscous_velocity(), s.rho, s.p, r.c, s.m, s.h, s.kind, e.grid,  # noqa: E731
                          e.constants, e.gravity, d.law)
    out = (r.acc, r.drho, r.dx_xsph, r.mu_max)  # as Engine.evaluate passes them
    out_gather = (r.acc, r.drho, r.dx_xsph, np.zeros(s.n))  # the gather form always fills μ_max
    rows = {
        "whole step (leap-frog)": lambda: integrator.step(state, s, e, t),
        "cell binning": lambda: e.grid.build(s.x),
        "re-sort by cell (every sort_interval steps)": lambda: e.sort_by_cell(follow),
        "wall treatment's prepare (walls' p, ρ)": lambda: e.treatment.prepare(
            s, r.wall_acc, r.v_visc, e.grid, e.constants.kid, e.kernel.support, e.constants.symmetrize_max, e.gravity,
            (d.rho0, d.tait_b, d.gamma), case.sph.no_slip, case.sph, **e._ghost_pose),
        "the fluid's own binning (prepare's part)": lambda: e.grid.of_kind(s.kind, FLUID),
        "equation of state": lambda: update_pressure(s.rho, s.p, r.c, d.rho0, d.tait_b, d.gamma, d.sound_speed),
        "pair loop (each pair once)": lambda: compute_rates(*args_rates(), *out, work=e._pair_work),
        **({} if e.pairs is None else {  # the build first: the re-sort above leaves no list
            "pair list build (every few steps)": lambda: e.pairs.build(s.x, s.kind, e.grid.lower, e.grid.upper,
                                                                       e.grid.reach),
            "pair loop on the pair list (the 3D default)": lambda: compute_rates(*args_rates(), *out,
                                                                                 work=e._pair_work, pairs=e.pairs)}),
        "pair loop, gather form (each pair twice)": lambda: compute_rates_gather(*args_rates(), *out_gather),
        "adaptive time step": e.time_step,
    }
    print(f"# {args.case} at t = {t:.3f} s: {s.n} particles ({s.n_fluid} fluid), {args.repeat} calls each")
    for label, fn in rows.items():
        print(f"{label:<46} {timed(fn, args.repeat):8.3f} ms", flush=True)
    # float32 experiment: everything but positions in float32
    ref = [a.copy() for a in out]
    compute_rates(*args_rates(), *ref)
    a = list(args_rates())
    for k in (1, 2, 3, 4, 5, 6, 7):  # v, v_visc, rho, p, c, m, h
        a[k] = a[k].astype(np.float32)
    out32 = [np.zeros_like(o, dtype=np.float32) for o in out]
    work32 = np.zeros((s.n, 2), np.float32)
    ms = timed(lambda: compute_rates(*a, *out32, work=work32), args.repeat)
    err = [float(np.max(np.abs(o32 - r)) / max(np.max(np.abs(r)), 1e-30)) if r.size else 0.0
           for o32, r in zip(out32, ref)]
    print(f"{'pair loop, float32 (positions float64)':<46} {ms:8.3f} ms   largest relative change: "
          f"acc {err[0]:.1e}, dρ/dt {err[1]:.1e}")


if __name__ == "__main__":
    main()
