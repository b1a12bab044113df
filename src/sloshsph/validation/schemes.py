"""The WCSPH corrections side by side: each scheme of ``[sph]`` (the default, δ+ and Lind
shifting, lower or wall-free artificial viscosity, Riemann SPH alone and with shifting,
renormalised δ-SPH, kernel-gradient correction) on each benchmark (still tank, Koshizuka & Oka
1996, Buchner 2002, Lobovsky et al. 2014, linear sloshing, SPHERIC 10), one table of each
case's error measure, leaked particles and wall time.  The default changes only to a scheme
that wins on this table (issue 20's rule).  Each scheme's source and each case's measure: the
docs' "Walls and schemes" page.
"""

from __future__ import annotations

import math

import numpy as np

from ..analytic import natural_frequency
from ..reference import buchner_pressure, spheric10_comparison
from . import Check, Outcome
from .common import attempt, simulate
from .dam_break import buchner_arrival, buchner_scaled, koshizuka_front_error, lobovsky_impulses
from .sloshing import _fit_period

SCHEMES = {
    "default (α = 0.02, Fourtakas δ-SPH)": [],
    "+ δ+ shifting (Sun 2017)": ["sph.shifting.type='delta_plus'"],
    "+ Lind shifting (Lind 2012)": ["sph.shifting.type='lind'"],
    "α = 0.01": ["sph.artificial_viscosity.alpha=0.01"],
    "α = 0.02 between fluid only": ["sph.artificial_viscosity.walls=false"],
    "Antuono δ-SPH (2010)": ["sph.density_diffusion.type='antuono'"],
    "KGC (Bonet & Lok 1999)": ["sph.kernel_gradient_correction='conservative'"],
    "Riemann (Zhang 2017)": ["sph.riemann.type='low_dissipation'", "sph.density_diffusion.type='none'"],
    "Riemann + δ+ shifting": ["sph.riemann.type='low_dissipation'", "sph.density_diffusion.type='none'",
                              "sph.shifting.type='delta_plus'"],
}
QUICK_SCHEMES = ["default (α = 0.02, Fourtakas δ-SPH)", "+ δ+ shifting (Sun 2017)", "α = 0.02 between fluid only",
                 "Riemann (Zhang 2017)"]


# what the full table of 2026-12-15 showed (`sloshsph validate schemes`, 2178 s on the project's 2-core
# machine); the costs are `python -m benchmarks --only schemes` (benchmarks/RESULTS.md)
SCHEMES_FINDINGS = (
    "What the full table of 2026-12-15 showed. No scheme wins every row, so the default stays. Riemann-solver "
    "SPH (low-dissipation limiter, no δ-SPH term) is the best overall at the finer resolution: better than the "
    "default on the still tank's noise, Buchner's arrival, Lobovsky's impulse (0.99 of the median's), the first "
    "mode (−0.7 % against −1.4 % at 10 mm) and SPHERIC 10's first impact, for +8.7 % per particle-step; it "
    "loses on the Koshizuka & Oka front, which every scheme leads and which moves away from the experiment as "
    "dx shrinks (the convergence section: the experiment's gate took time to open). With δ+ shifting on top it "
    "is the only scheme within 0.5 % on the first mode at 10 mm (−0.45 %). Both shifting laws cost more than "
    "twice the default per particle-step, Antuono's diffusion and the kernel-gradient correction (a second "
    "neighbour pass each) about twice. Antuono's diffusion stays close to the default everywhere (3× the "
    "still-tank noise at 20 mm, half Buchner's delay at 5 mm). The kernel-gradient correction is mixed: the "
    "best Buchner arrival at 5 mm (0.13) and SPHERIC z (−0.33), the first mode's error turned positive "
    "(+1 %), Lobovsky's impulse down to 0.58–0.63. "
    "Keeping the artificial viscosity off the wall pairs puts Buchner's arrival on time at 10 mm and Lobovsky's "
    "impulse at 0.98–1.07, but lets SPHERIC 10's first impact overshoot (z = +6.3). The same wall term is why "
    "δ+ shifting halved Lobovsky's impulse: δ+ with Π between fluid particles only gives 0.87 at 10 mm. "
    "SPHERIC 10 at 4 mm, outside the table (`sloshsph run spheric-10 --dx 0.004 --set "
    "sph.riemann.type=low_dissipation --set sph.density_diffusion.type=none`, 180 s): Riemann's 5 ms peaks of "
    "the first four impacts are at z = +3.54, +0.28, −0.07, −0.92, the default's at +2.01, −0.12, +3.22, "
    "+0.10 — three within 1σ against two, the first impact outside 2σ with both; Riemann + δ+ shifting blew "
    "up there at 4.12 s (a particle through the floor). Lobovsky's sensors 3 (30 mm) and 4 (80 mm) at 5 mm, "
    "10 ms peaks over the single digitised curve's: default 0.66 and 0.55, Riemann 0.76 and 0.44, Π between "
    "fluid only 0.91 and 0.42, the kernel-gradient correction 0.66 and 0.62 — sensor 4 reads low with every "
    "scheme.")


def _still(ctx, overrides, dx):
    case, r = simulate(ctx, "hydrostatic", overrides, dx=dx, end=1.5, label="s-still")
    t, p = r.series["time"], r.series["p_bottom"]
    rgh = case.fluid.density * 9.81 * case.fill[0].depth
    return r, 100 * float(np.std(p[t > 0.5]) / rgh)


def _koshizuka(ctx, overrides, dx):
    _, r = simulate(ctx, "dam-break-koshizuka", overrides, dx=dx, end=0.25, label="s-ko")
    return r, 100 * float(np.sqrt(np.mean(koshizuka_front_error(r) ** 2)))


def _buchner(ctx, overrides, dx):
    case, r = simulate(ctx, "dam-break-buchner", overrides, dx=dx, end=1.0, label="s-buchner")
    T_ref, P_ref = buchner_pressure()
    return r, buchner_arrival(*buchner_scaled(r, case), 0.25) - buchner_arrival(T_ref, P_ref, 0.25)


def _lobovsky(ctx, overrides, dx):
    case, r = simulate(ctx, "dam-break-lobovsky", overrides, dx=dx, end=0.6, label="s-lobovsky")
    impulse, impulse_ref = lobovsky_impulses(r, case)
    return r, impulse / impulse_ref


def _mode1(ctx, overrides, dx):
    L, h = 0.5, 0.2
    t_theory = 2 * math.pi / natural_frequency(L, h, 1)
    _, r = simulate(ctx, "linear-sloshing", ["fill.0.wave_mode=1", *overrides], dx=dx, end=3.2 * t_theory,
                    label="s-mode1")
    t, eta = r.series["time"], r.series["eta_left"] - h
    return r, 100 * float(_fit_period(t, eta, t_theory) / t_theory - 1.0)


def _spheric10(ctx, overrides, dx):
    _, r = simulate(ctx, "spheric-10", overrides, dx=dx, end=4.5, label="s-spheric")
    rows = spheric10_comparison(r.series["time"], r.series["sensor1"], 0.005)
    return r, float(rows[0]["z"]) if rows else float("nan")


CASES = [  # name, measure, runner, quick dx, full dx
    ("still tank", "noise σ/ρgH [%]", _still, [0.02], [0.02, 0.01]),
    ("Koshizuka & Oka", "front RMS error, T ≤ 2.5 [%]", _koshizuka, [0.146 / 20], [0.146 / 20, 0.146 / 40]),
    # --quick (CI) leaves out the impact cases: each scheme still runs three cases there
    ("Buchner", "arrival − exp. [t·sqrt(g/H)]", _buchner, [], [0.01, 0.005]),
    ("Lobovsky sensor 2", "impulse / median's", _lobovsky, [], [0.01, 0.005]),
    ("linear sloshing", "mode-1 period error [%]", _mode1, [0.02], [0.02, 0.01]),
    # one resolution: at 4 mm the four schemes take ~70 min on the project's 2-core machine
    ("SPHERIC 10", "first impact z", _spheric10, [], [0.008]),
]


def schemes(ctx) -> Outcome:
    chosen = QUICK_SCHEMES if ctx.quick else list(SCHEMES)
    lines = ["| case | measure | dx [mm] | " + " | ".join(chosen) + " |", "|---|---|---|" + "---|" * len(chosen)]
    checks = []
    for name, measure, runner, quick_dx, full_dx in CASES:
        for dx in (quick_dx if ctx.quick else full_dx):
            cells = []
            for scheme in chosen:
                ran, error = attempt(runner, ctx, SCHEMES[scheme], dx, f"{name} {dx * 1000:.3g} mm, {scheme}", checks)
                if ran is None:
                    cells.append(f"failed: {error[:40]}")
                    continue
                result, value = ran
                s = result.summary
                leak = f", **{s['leaked_particles']} leaked**" if s["leaked_particles"] else ""
                cells.append(f"{value:.3g} ({s['wall_seconds']:.0f} s{leak})")
                checks.append(Check(f"{name} {dx * 1000:.3g} mm, {scheme}: leaked particles", s["leaked_particles"],
                                    0, "", "= 0", s["leaked_particles"] == 0))
            lines.append(f"| {name} | {measure} | {dx * 1000:.3g} | " + " | ".join(cells) + " |")
    return Outcome("schemes", "WCSPH corrections side by side: each scheme on each benchmark",
                   "each case's own reference (see its section)", "two resolutions per case (SPHERIC 10: one; "
                   "--quick: one, no Buchner, Lobovsky, SPHERIC 10)", checks, table="\n".join(lines),
                   notes=["Cells: the case's measure (run wall time; leaked particles if any).",
                          "The default is changed only to a scheme that wins on this table.",
                          SCHEMES_FINDINGS])
