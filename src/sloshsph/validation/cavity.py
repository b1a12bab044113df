"""Lid-driven cavity at Re = 1 against Jurjević (1999)."""

from __future__ import annotations

import numpy as np

from ..reference import load
from . import Check, Outcome
from .common import finish, plt, save_figure, simulate


def _centre_lines(result, case, n=17):
    s = result.engine.particles
    fluid = s.kind == 0
    x, v = s.x[fluid], s.v[fluid]
    L, U, dx = case.tank.width, case.tank.lid_velocity, case.particles.dx
    pos = np.linspace(0.1, 0.9, n)
    vert = np.abs(x[:, 0] - 0.5 * L) < 0.75 * dx
    horiz = np.abs(x[:, 1] - 0.5 * L) < 0.75 * dx
    u = np.array([v[vert & (np.abs(x[:, 1] - q * L) < 0.05 * L), 0].mean() / U for q in pos])
    w = np.array([v[horiz & (np.abs(x[:, 0] - q * L) < 0.05 * L), 1].mean() / U for q in pos])
    return pos, u, w


def cavity(ctx) -> Outcome:
    dx = 5.0e-5 if ctx.quick else 2.5e-5
    case, result = simulate(ctx, "cavity", dx=dx, end=0.4)
    pos, u, w = _centre_lines(result, case)
    _, u_ref = load("cavity_Re1_Jurjevic1999_u_vertical_centerline_num_dumux")
    _, w_ref = load("cavity_Re1_Jurjevic1999_v_horizontal_centerline_num_dumux")
    _, u_exp = load("cavity_Re1_Jurjevic1999_u_vertical_centerline_exp_dumux")
    _, w_exp = load("cavity_Re1_Jurjevic1999_v_horizontal_centerline_exp_dumux")
    u_fe = np.interp(pos, u_ref[:, 2], u_ref[:, 0])
    w_fe = np.interp(pos, w_ref[:, 2], w_ref[:, 1])
    eu, ew = float(np.max(np.abs(u - u_fe))), float(np.max(np.abs(w - w_fe)))
    bound = 0.08 if ctx.quick else 0.05
    fig, (a, b) = plt.subplots(1, 2, figsize=(9, 4), constrained_layout=True)
    a.plot(u_ref[:, 0], u_ref[:, 2], "k-", lw=1, label="Jurjević FE")
    a.plot(u_exp[:, 0], u_exp[:, 2], "ks", ms=4, label="Jurjević experiment")
    a.plot(u, pos, "C0o-", label="sloshsph")
    b.plot(w_ref[:, 2], w_ref[:, 1], "k-", lw=1, label="Jurjević FE")
    b.plot(w_exp[:, 2], w_exp[:, 1], "ks", ms=4, label="Jurjević experiment")
    b.plot(pos, w, "C0o-", label="sloshsph")
    finish(a, "u/U on x = L/2", "y/L")
    finish(b, "x/L", "v/U on y = L/2")
    figure = save_figure(fig, ctx, "cavity")
    return Outcome("cavity", "Lid-driven cavity, 1 mm, Re = 1 (the thesis' micro-cavity)",
                   "Jurjević (1999) Int. J. Numer. Meth. Fluids 31:601 (FE and experiment, digitised by DuMux)",
                   f"{round(case.tank.width / dx)} × {round(case.tank.width / dx)} particles, t = 0.4 s",
                   [Check("max |u − u_FE|/U, vertical centre line", eu, 0.0, "-", f"< {bound}", eu < bound),
                    Check("max |v − v_FE|/U, horizontal centre line", ew, 0.0, "-", f"< {bound}", ew < bound),
                    Check("leaked particles", result.summary["leaked_particles"], 0, "", "= 0",
                          result.summary["leaked_particles"] == 0)],
                   figure=figure)
