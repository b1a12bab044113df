"""Discharge through a perforated plate's opening against the orifice formula.

A reservoir of water behind a plate spanning the tank's height drains through one slot of
height ``a`` into the empty half.  Quasi-steady, the discharge per metre of a sharp-edged
slot under a head ``H`` (free surface above the slot's centre) is

    q = Cd · a · sqrt(2 g H),   Cd = π / (π + 2) ≈ 0.611,

the contraction of the free jet from a slot in a thin wall by free-streamline theory
(Kirchhoff 1869, von Mises 1917; Batchelor 1967, §6.13), the standard coefficient of a
sharp-edged orifice.  The simulated discharge is the fall of the reservoir's level (two
elevation gauges) times its width.
"""

from __future__ import annotations

import math

import numpy as np

from . import Check, Outcome
from .common import finish, plt, save_figure, simulate

CD_SLOT = math.pi / (math.pi + 2.0)  # von Mises (1917): the 2D sharp-edged slot
START = 0.1  # s: the jet is established (the start-up: the first 0.1 s, see the figure)


def orifice_discharge(ctx) -> Outcome:
    dx = 0.00833 if ctx.quick else 0.005
    end = 0.3 if ctx.quick else 0.5
    case, result = simulate(ctx, "orifice-discharge", dx=dx, end=end)
    baffle = case.baffle[0]
    slot = baffle.opening_height
    centre = 0.5 * baffle.height  # one opening between two equal solid pieces: at mid-height
    width = baffle.x - 0.5 * baffle.thickness  # the reservoir, x = 0 to the plate's face
    g = case.derived.g
    t = result.series["time"]
    # the gauges' mean over 20 ms windows (the surface's particle-scale ripple), where the
    # window lies inside the record
    k = max(1, int(round(0.02 / max(t[1] - t[0], 1e-12))))
    level = np.convolve(0.5 * (result.series["level_a"] + result.series["level_b"]), np.ones(k) / k, "valid")
    t = t[(k - 1) // 2:(k - 1) // 2 + len(level)]
    inside = t >= START
    head = np.maximum(level - centre, 0.0)
    drained = width * (level[inside][0] - level[inside][-1])  # m²/m between START and the end
    formula = float(np.trapezoid(CD_SLOT * slot * np.sqrt(2.0 * g * head[inside]), t[inside]))
    ratio = drained / formula
    cd = CD_SLOT * ratio
    bound = 0.25 if ctx.quick else 0.15
    rate = -width * np.gradient(level, t)
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    a.plot(t, level, "C0-", label="reservoir level (gauges)")
    a.axhline(centre, color="k", lw=0.8, ls=":", label="slot centre")
    finish(a, "time [s]", "level [m]")
    b.plot(t, rate, "C0-", lw=0.8, label="sloshsph: −W·dh/dt")
    b.plot(t, CD_SLOT * slot * np.sqrt(2.0 * g * head), "k--", label=f"orifice formula, Cd = {CD_SLOT:.3f}")
    b.axvline(START, color="grey", lw=0.8, ls=":")
    b.set_ylim(0.0, 1.5 * CD_SLOT * slot * math.sqrt(2.0 * g * head.max()))
    finish(b, "time [s]", "discharge q [m²/s]")
    figure = save_figure(fig, ctx, "orifice-discharge")
    judged = f"|ratio − 1| < {bound:.0%}" + (" (quick: 6 particles across the slot)" if ctx.quick else "")
    checks = [Check(f"drained / orifice formula, t = {START:g}–{t[-1]:.2f} s", ratio, 1.0, "-", judged,
                    abs(ratio - 1.0) < bound),
              Check("effective discharge coefficient", cd, CD_SLOT, "-", "reported", None),
              Check("leaked particles", result.summary["leaked_particles"], 0, "", "= 0",
                    result.summary["leaked_particles"] == 0)]
    return Outcome("orifice-discharge", "Perforated plate: discharge through a 50 mm slot under a 0.26 m head",
                   "orifice formula q = Cd·a·sqrt(2gH), Cd = π/(π+2) (von Mises 1917; Batchelor 1967 §6.13)",
                   f"dx = {dx * 1000:.3g} mm ({slot / dx:.0f} particles across the slot), t = {end:g} s",
                   checks, figure=figure,
                   notes=["The discharge is the reservoir's fall between the two gauges' mean level at "
                          f"t = {START:g} s and at the end, times its width, against the formula integrated with "
                          "the simulated head."])
