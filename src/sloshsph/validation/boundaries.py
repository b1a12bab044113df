"""The wall treatments side by side — the thesis' claim tested with one set of constants.

Treatments: the thesis' zero-pressure virtual particles with the Coulomb force and with the
Lennard-Jones force (as in the thesis), Coulomb with the wall pressure extrapolated (the
sloshsph default), dynamic boundary particles (Crespo et al. 2007), the generalized wall
(Adami et al. 2012) and the modified dynamic boundary (English et al. 2022).  Constants: the
defaults, the same for every case and resolution.

Per case and resolution: leaked particles; the case's error against its reference;
pressure noise (RMS of the probe minus its 20 ms moving average, over the RMS of the
probe); the fluid–wall gap (median distance to the wall of the first fluid layer, in dx);
run time.
"""

from __future__ import annotations

import numpy as np

from ..reference import koshizuka_front, load, spheric10_comparison
from . import Check, Outcome
from .common import attempt, moving_average, simulate

TREATMENTS = {
    "coulomb (thesis, p_w = 0)": ["sph.boundary='coulomb'", "sph.wall_pressure='zero'"],
    "lennard_jones (thesis, p_w = 0)": ["sph.boundary='lennard_jones'", "sph.wall_pressure='zero'"],
    "coulomb + extrapolated p_w (default)": ["sph.boundary='coulomb'"],
    "dynamic (Crespo 2007)": ["sph.boundary='dynamic'"],
    "adami (Adami 2012)": ["sph.boundary='adami'"],
    "mdbc (English 2022)": ["sph.boundary='mdbc'"],
}


def _gap(result) -> float:
    e = result.engine
    s = e.particles
    fluid = s.kind == 0
    d = e.tank.distance_to_walls(e.to_tank_frame(s.x[fluid]))
    dx = e.case.particles.dx
    first = d[d < 1.5 * dx]
    return float(np.median(first) / dx) if first.size else float("nan")


def _noise(signal) -> float:
    smooth = moving_average(signal, 20)
    rms = float(np.sqrt(np.mean(signal ** 2)))
    return float(np.sqrt(np.mean((signal - smooth) ** 2)) / rms) if rms > 0 else 0.0


def _hydrostatic(ctx, overrides, dx):
    case, r = simulate(ctx, "hydrostatic", overrides, dx=dx, end=1.5, label="b-hydro")
    t, p = r.series["time"], r.series["p_bottom"]
    expected = case.fluid.density * 9.81 * (case.fill[0].depth - case.derived.h)
    return r, 100 * (p[t > 1.0].mean() / expected - 1), _noise(p[t > 0.5] - p[t > 0.5].mean() + expected)


def _koshizuka(ctx, overrides, dx):
    L = 0.146
    case, r = simulate(ctx, "dam-break-koshizuka", overrides, dx=dx, end=0.25, label="b-ko")
    t_exp, x_exp = koshizuka_front(L)
    keep = (t_exp > 0) & (t_exp < 0.24)
    sim = np.interp(t_exp[keep], r.series["time"], r.series["front"])
    return r, 100 * float(np.sqrt(np.mean((sim / x_exp[keep] - 1) ** 2))), float("nan")


def _cavity(ctx, overrides, dx):
    from .cavity import _centre_lines

    case, r = simulate(ctx, "cavity", overrides, dx=dx, end=0.4, label="b-cavity")
    pos, u, _ = _centre_lines(r, case)
    _, ref = load("cavity_Re1_Jurjevic1999_u_vertical_centerline_num_dumux")
    return r, 100 * float(np.max(np.abs(u - np.interp(pos, ref[:, 2], ref[:, 0])))), float("nan")


def _kishev(ctx, overrides, dx):
    case, r = simulate(ctx, "kishev-2006", overrides, dx=dx, end=2.6, label="b-kishev")
    t, p = r.series["time"], r.series["left_20mm"]
    return r, float(p[t > 1.0].max()), _noise(p[t > 0.5])


def _spheric(ctx, overrides, dx):
    case, r = simulate(ctx, "spheric-10", overrides, dx=dx, end=4.5, label="b-spheric")
    rows = spheric10_comparison(r.series["time"], r.series["sensor1"], 0.005)
    z = rows[0]["z"] if rows else float("nan")
    return r, z, _noise(r.series["sensor1"][r.series["time"] > 2.0])


def _bredmose(ctx, overrides, dx):
    """Bredmose H10: the first second is still water (the motion ramps up over 2 s), so the
    left-wall transducer at 25 mm must read ρg(h − 0.025 m)."""
    case, r = simulate(ctx, "bredmose-h10", overrides, dx=dx, label="b-bredmose")
    t, p = r.series["time"], r.series["left_25mm"]
    expected = case.fluid.density * 9.81 * (case.fill[0].depth - 0.025)
    still = (t > 0.3) & (t < 1.0)
    return r, 100 * (p[still].mean() / expected - 1), _noise(p[t > 5.0])


CASES = [  # name, metric label, runner, (quick dx), (full dx list)
    ("hydrostatic", "bottom pressure error [%]", _hydrostatic, [0.02], [0.02, 0.01]),
    ("dam-break-koshizuka", "front RMS error [%]", _koshizuka, [0.146 / 20], [0.146 / 20, 0.146 / 40]),
    ("cavity", "max |u − u_FE| [% of U]", _cavity, [5e-5], [5e-5, 2.5e-5]),
    ("kishev-2006", "peak left-wall pressure [Pa]", _kishev, [], [0.01, 0.006]),
    ("spheric-10", "first impact z (5 ms avg)", _spheric, [], [0.008, 0.004]),
    ("bredmose-h10", "still-water wall pressure error [%]", _bredmose, [], [0.02, 0.01]),
]


def boundaries(ctx) -> Outcome:
    header = ("| case | dx [mm] | treatment | leaked | " + " metric | noise | gap [dx] | run [s] |")
    lines = [header, "|---|---|---|---|---|---|---|---|"]
    checks = []
    for name, label, runner, quick_dx, full_dx in CASES:
        for dx in (quick_dx if ctx.quick else full_dx):
            for treatment, overrides in TREATMENTS.items():
                ran, error = attempt(runner, ctx, overrides, dx, f"{name} dx={dx * 1000:.3g} mm {treatment}", checks)
                if ran is None:
                    lines.append(f"| {name} | {dx * 1000:.3g} | {treatment} | — | failed: {error[:60]} | | | |")
                    continue
                result, metric, noise = ran
                s = result.summary
                lines.append(f"| {name} | {dx * 1000:.3g} | {treatment} | {s['leaked_particles']} | "
                             f"{label}: {metric:.3g} | {noise:.3f} | {_gap(result):.2f} | {s['wall_seconds']:.1f} |")
                checks.append(Check(f"{name} dx={dx * 1000:.3g} mm, {treatment}: leaked particles",
                                    s["leaked_particles"], 0, "", "reported", None))
    notes = summarize(lines[2:])
    return Outcome("boundaries", "Wall treatments side by side, one fixed set of constants each",
                   "the cases' own references (see the other sections); the thesis' claim: Coulomb needs "
                   "no recalibration where Lennard-Jones does", "two resolutions per case (one with --quick)",
                   checks, table="\n".join(lines),
                   notes=notes + ["noise: RMS of the transducer minus its 20 ms moving average, over its RMS "
                                  "(0 for no high-frequency content); gap: median distance of the first fluid "
                                  "layer to the wall surface, in particle spacings."])


def summarize(rows: list[str]) -> list[str]:
    """Per treatment: leaked particles over all runs, and the runs that leaked."""
    leaks: dict[str, list[str]] = {}
    hydro: dict[str, list[float]] = {}
    for row in rows:
        cells = [c.strip() for c in row.strip("|").split("|")]
        if len(cells) < 5 or not cells[3].isdigit():
            continue
        case, dx, treatment, leaked = cells[0], cells[1], cells[2], int(cells[3])
        leaks.setdefault(treatment, [])
        if leaked:
            leaks[treatment].append(f"{case} at {dx} mm ({leaked})")
        if case == "hydrostatic":
            hydro.setdefault(treatment, []).append(abs(float(cells[4].split(":")[-1])))
    out = []
    for treatment, where in leaks.items():
        text = "no leak in any run" if not where else "leaked in " + ", ".join(where)
        if treatment in hydro:
            text += f"; hydrostatic bottom-pressure error up to {max(hydro[treatment]):.1f} %"
        out.append(f"{treatment}: {text}.")
    coulomb = leaks.get("coulomb (thesis, p_w = 0)")
    lj = leaks.get("lennard_jones (thesis, p_w = 0)")
    if coulomb is not None and lj is not None:
        if len(coulomb) > len(lj):
            out.append("The thesis' claim — one set of Coulomb constants holds where Lennard-Jones needs "
                       "recalibration — does not hold in these runs: with one fixed set each, the Coulomb "
                       f"wall leaked in {len(coulomb)} run(s), Lennard-Jones in {len(lj)}.")
        elif len(coulomb) < len(lj):
            out.append("The thesis' claim holds in these runs: with one fixed set each, the Coulomb wall "
                       f"leaked in {len(coulomb)} run(s), Lennard-Jones in {len(lj)}.")
        else:
            out.append("With one fixed set each, the Coulomb and Lennard-Jones walls leaked equally often "
                       f"({len(coulomb)} run(s)): these runs do not separate the thesis' claim.")
    return out
