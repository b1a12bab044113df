"""Convergence: three resolutions (dx halved each time), the observed order of accuracy and
the resolution at which the result is within the experimental scatter."""

from __future__ import annotations

import math

import numpy as np

from ..analytic import natural_frequency
from ..reference import koshizuka_front, spheric10_comparison, spheric10_peaks
from . import Check, Outcome
from .common import plt, save_figure, simulate
from .sloshing import _fit_period


def _order(errors):
    """Observed orders log2(e_k/e_k+1) between successive resolutions."""
    return [math.log2(a / b) if a > 0 and b > 0 else float("nan") for a, b in zip(errors, errors[1:])]


def _first_within(spacings, ok, unit_scale=1000.0, unit="mm"):
    """The coarsest resolution from which on every finer one is within the scatter."""
    first = None
    for dx, good in zip(spacings, ok):
        if good and first is None:
            first = dx
        elif not good:
            first = None
    return f"{first * unit_scale:.3g} {unit}" if first is not None else "none of these"


def convergence(ctx) -> Outcome:
    checks, lines = [], ["| quantity | dx | value | error | run [s] |", "|---|---|---|---|---|"]
    series = {}
    # dam-break front at T ≈ 2 (Koshizuka & Oka 1996): scatter = ±3 % digitisation
    L = 0.146
    t_exp, x_exp = koshizuka_front(L)
    k = int(np.argmin(np.abs(t_exp * math.sqrt(2 * 9.81 / L) - 1.935)))
    errs = []
    for n in ([10, 20] if ctx.quick else [20, 40, 80]):
        case, r = simulate(ctx, "dam-break-koshizuka", dx=L / n, end=t_exp[k] + 0.01, label=f"conv-ko-{n}")
        x = float(np.interp(t_exp[k], r.series["time"], r.series["front"]))
        errs.append(abs(x / x_exp[k] - 1))
        lines.append(f"| front at T = 1.94 | L/{n} | {x / L:.3f} L | {100 * errs[-1]:.1f} % | {r.summary['wall_seconds']:.0f} |")
    series["dam-break front error [%]"] = ([L / n for n in ([10, 20] if ctx.quick else [20, 40, 80])], errs)
    checks.append(Check("front: observed order (finest pair)", _order(errs)[-1], None, "-", "reported", None))
    checks.append(Check("front error at the finest dx", 100 * errs[-1], 3.0, "%", "reported vs ±3 % scatter", None))
    text = _first_within(series["dam-break front error [%]"][0], [e <= 0.03 for e in errs])
    within = [f"dam-break front (±3 % digitisation): {text}"]
    # linear sloshing first-mode period
    t1 = 2 * math.pi / natural_frequency(0.5, 0.2)
    errs = []
    spacings = [0.04, 0.02] if ctx.quick else [0.02, 0.01, 0.005]
    for dx in spacings:
        case, r = simulate(ctx, "linear-sloshing", dx=dx, end=3.2 * t1, label=f"conv-lin-{dx}")
        period = _fit_period(r.series["time"], r.series["eta_left"] - 0.2, t1)
        errs.append(abs(period / t1 - 1))
        lines.append(f"| first-mode period | {dx * 1000:g} mm | {period:.4f} s | {100 * errs[-1]:.2f} % | {r.summary['wall_seconds']:.0f} |")
    series["first-mode period error [%]"] = (spacings, errs)
    checks.append(Check("sloshing period: observed order (finest pair)", _order(errs)[-1], None, "-", "reported", None))
    checks.append(Check("sloshing period error at the finest dx", 100 * errs[-1], 2.0, "%", "< 2 %", errs[-1] < 0.02))
    text = _first_within(spacings, [e < 0.02 for e in errs])
    within.append(f"first-mode period (2 % of linear theory): {text}")
    # SPHERIC 10 first impact
    ref = spheric10_peaks()
    errs, inside = [], []
    spacings = [0.016, 0.008] if ctx.quick else [0.008, 0.004, 0.002]
    for dx in spacings:
        case, r = simulate(ctx, "spheric-10", dx=dx, end=3.0, label=f"conv-spheric-{dx}")
        rows = spheric10_comparison(r.series["time"], r.series["sensor1"], 0.005)
        peak = rows[0]["peak"] if rows else float("nan")
        errs.append(abs(peak / ref["mean"][0] - 1))
        ok = abs(peak - ref["mean"][0]) <= 2 * ref["std"][0]
        inside.append(bool(ok))
        lines.append(f"| SPHERIC first peak (5 ms) | {dx * 1000:g} mm | {peak:.0f} Pa | {100 * errs[-1]:.0f} % "
                     f"({'within' if ok else 'outside'} ±2σ) | {r.summary['wall_seconds']:.0f} |")
    series["SPHERIC first-peak error [%]"] = (spacings, errs)
    checks.append(Check("SPHERIC first peak: observed order (finest pair)", _order(errs)[-1], None, "-", "reported", None))
    text = _first_within(spacings, inside)
    within.append(f"SPHERIC 10 first peak (experiment's mean ± 2σ): {text}")
    fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
    for label, (dxs, es) in series.items():
        ax.loglog(np.asarray(dxs) / dxs[0], 100 * np.asarray(es), "o-", label=label)
    ax.set_xlabel("dx / coarsest dx")
    ax.set_ylabel("error [%]")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, which="both")
    figure = save_figure(fig, ctx, "convergence")
    return Outcome("convergence", "Convergence with dx: dam-break front, sloshing period, SPHERIC first peak",
                   "Koshizuka & Oka (1996); ω1 of linear theory; SPHERIC 10 repeats",
                   "three resolutions, dx halved (two with --quick)", checks, figure=figure,
                   table="\n".join(lines),
                   notes=["Resolution from which on the result stays within the scatter — " + "; ".join(within) + ".",
                          "Observed order: log2 of the ratio of successive errors; a negative order means the "
                          "error grew on refinement (the finest result moved away from the reference)."])
