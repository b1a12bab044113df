"""Sloshing: linear theory (Faltinsen 1978), Bouscasse et al. (2013) shallow-water sway,
SPHERIC 10, the thesis' Bredmose H10 impact times and its Kishev baffles."""

from __future__ import annotations

import math

import numpy as np

from ..analytic import box_natural_frequency, fit_harmonics, natural_frequency, sway_elevation_amplitude, sway_pressure_amplitude
from ..reference import akyildiz_pressure, bouscasse_elevation, spheric10_comparison
from . import Check, Outcome
from .common import finish, moving_average, plt, save_figure, simulate


def _fit_period(t, signal, guess):
    """Period of a damped oscillation by least squares over a grid around ``guess``."""
    best = None
    for period in np.linspace(0.8 * guess, 1.2 * guess, 801):
        w = 2 * np.pi / period
        for decay in (0.0, 0.1, 0.2, 0.4):
            env = np.exp(-decay * t)
            a = np.column_stack([np.sin(w * t) * env, np.cos(w * t) * env, np.ones_like(t)])
            res = np.linalg.lstsq(a, signal, rcond=None)[1]
            if res.size and (best is None or res[0] < best[0]):
                best = (res[0], period)
    return best[1]


def _free_decay_panel(ax, mode, t, eta, period, label, theory_label) -> None:
    """One mode's free decay [mm] beside the linear theory's sinusoid of the same largest
    amplitude."""
    amp = np.max(np.abs(eta))
    ax.plot(t, eta * 1000, label=label)
    ax.plot(t, amp * 1000 * np.sin(2 * np.pi * t / period), "k--", lw=0.8, label=theory_label)
    ax.set_ylabel(f"η mode {mode} [mm]")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)


def linear_sloshing(ctx) -> Outcome:
    L, h = 0.5, 0.2
    dx = 0.02 if ctx.quick else 0.01
    checks, curves = [], []
    for mode in (1, 2):
        t_theory = 2 * math.pi / natural_frequency(L, h, mode)
        case, result = simulate(ctx, "linear-sloshing", [f"fill.0.wave_mode={mode}"], dx=dx,
                                end=3.2 * t_theory, label=f"linear-mode{mode}")
        t, eta = result.series["time"], result.series["eta_left"] - h
        period = _fit_period(t, eta, t_theory)
        err = period / t_theory - 1.0
        checks.append(Check(f"mode {mode} period error (T{mode} = {t_theory:.4f} s)", 100 * err, 0.0, "%",
                            "|error| < 2 %", abs(err) < 0.02))
        curves.append((mode, t, eta, t_theory))
    # forced sway below resonance
    A, w1 = 0.005, natural_frequency(L, h)
    w = 0.6 * w1
    T = 2 * math.pi / w
    case, result = simulate(ctx, "linear-sloshing", [
        "fill.0.wave_amplitude=0.0", "motion.type='sinusoid'", "motion.direction='x'",
        f"motion.amplitude={A}", f"motion.period={T}", f"motion.ramp={2 * T}"], dx=dx, end=6 * T,
        label="forced-sway")
    t = result.series["time"]
    keep = t > 2 * T
    (a_eta, b_eta), _ = fit_harmonics(t[keep], result.series["eta_left"][keep], [w, w1])
    (a_p, b_p), _ = fit_harmonics(t[keep], result.series["p_left"][keep], [w, w1])
    eta_th = sway_elevation_amplitude(case.probe[0].x, L, h, A, w)
    p_th = sway_pressure_amplitude(case.derived.h, case.probe[1].position[1], L, h, A, w,
                                   rho=case.fluid.density)
    checks += [Check("forced sway 0.6ω1: elevation amplitude / theory", a_eta / eta_th, 1.0, "-", "within 8 %",
                     abs(a_eta / eta_th - 1) < 0.08),
               Check("forced sway 0.6ω1: wall pressure amplitude / theory", a_p / p_th, 1.0, "-", "within 8 %",
                     abs(a_p / p_th - 1) < 0.08),
               Check("forced sway: phase lag of the elevation", math.degrees(math.atan(b_eta / a_eta)), 0.0,
                     "deg", "|lag| < 6°", abs(b_eta) < 0.1 * abs(a_eta))]
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), constrained_layout=True)
    for ax, (mode, tt, eta, t_th) in zip(axes, curves):
        _free_decay_panel(ax, mode, tt, eta, t_th, "sloshsph", f"linear theory, T{mode}")
    axes[2].plot(t, (result.series["eta_left"] - h) * 1000, label="sloshsph")
    axes[2].plot(t, eta_th * 1000 * np.sin(w * t) * np.clip(t / (2 * T), 0, 1), "k--", lw=0.8,
                 label="linear steady response (Faltinsen 1978)")
    axes[2].set_ylabel("η forced [mm]")
    axes[2].set_xlabel("time [s]")
    axes[2].legend(fontsize=8)
    axes[2].grid(alpha=0.3)
    figure = save_figure(fig, ctx, "linear-sloshing")
    return Outcome("linear-sloshing", "Rectangular tank L = 0.5 m, h = 0.2 m: free decay of modes 1, 2; forced sway",
                   "ω_n² = g k_n tanh(k_n h) (Faltinsen & Timokha 2009); steady forced response (Faltinsen 1978)",
                   f"dx = {dx * 1000:g} mm", checks, figure=figure,
                   notes=["Each mode starts flat with its linear velocity field (a clean single-mode start)."])


def linear_sloshing_3d(ctx) -> Outcome:
    """The 3D box's modes (1, 0), (0, 1) and (1, 1) in free decay against linear theory."""
    L, B, h = 0.4, 0.25, 0.1
    dx = 0.025 if ctx.quick else 0.0125
    checks, curves = [], []
    for m, n in ((1, 1),) if ctx.quick else ((1, 0), (0, 1), (1, 1)):
        t_theory = 2 * math.pi / box_natural_frequency(L, B, h, m, n)
        case, result = simulate(ctx, "linear-sloshing-3d", [f"fill.0.wave_mode={m}", f"fill.0.wave_mode_y={n}"],
                                dx=dx, end=3.2 * t_theory, label=f"linear-3d-mode{m}{n}")
        t, eta = result.series["time"], result.series["eta_corner"] - h
        period = _fit_period(t, eta, t_theory)
        err = period / t_theory - 1.0
        checks.append(Check(f"mode ({m}, {n}) period error (T = {t_theory:.4f} s)", 100 * err, 0.0, "%",
                            "|error| < 2 %" if not ctx.quick else "reported", abs(err) < 0.02 if not ctx.quick else None))
        curves.append(((m, n), t, eta, t_theory))
    fig, axes = plt.subplots(len(curves), 1, figsize=(8, 2.4 * len(curves) + 0.4), constrained_layout=True,
                             squeeze=False)
    axes = axes[:, 0]
    for ax, (mode, tt, eta, t_th) in zip(axes, curves):
        _free_decay_panel(ax, mode, tt, eta, t_th, "sloshsph (3D)", f"linear theory, T = {t_th:.3f} s")
    axes[-1].set_xlabel("time [s]")
    figure = save_figure(fig, ctx, "linear-sloshing-3d")
    return Outcome("linear-sloshing-3d", "3D box L = 0.4 m, B = 0.25 m, h = 0.1 m: free decay of modes (1, 0), (0, 1), "
                   "(1, 1)", "ω² = g k tanh(k h), k² = (mπ/L)² + (nπ/B)² (Faltinsen & Timokha 2009)",
                   f"dx = {dx * 1000:g} mm", checks, figure=figure,
                   notes=["Each mode starts flat with its linear velocity field; the gauge at (0.03, 0.03) m, "
                          "near a corner, sees all three."])


def spheric10(ctx) -> Outcome:
    dx = 0.008 if ctx.quick else 0.004
    case, result = simulate(ctx, "spheric-10", dx=dx)
    t, p = result.series["time"], result.series["sensor1"]
    raw = spheric10_comparison(t, p, 0.0)
    avg = spheric10_comparison(t, p, 0.005)
    checks = []
    for r, a in zip(raw, avg):
        checks.append(Check(f"impact {a['impact']} peak, 5 ms average (z = {a['z']:+.2f})", a["peak"],
                            a["exp_mean"], "Pa", "within exp. mean ± 2σ" if not ctx.quick else "reported",
                            a["within_2sigma"] if not ctx.quick else None))
        checks.append(Check(f"impact {a['impact']} peak, 1 kHz samples", r["peak"], r["exp_mean"], "Pa",
                            "within the repeats' range" if not ctx.quick else "reported",
                            r["within_range"] if not ctx.quick else None))
    spacing = np.diff([a["time"] for a in avg])
    checks.append(Check("largest impact-spacing error vs the roll period 1.63 s",
                        100 * float(np.max(np.abs(spacing / 1.63 - 1))), 0.0, "%", "< 3 %",
                        bool(np.all(np.abs(spacing / 1.63 - 1) < 0.03))))
    fig, ax = plt.subplots(figsize=(9, 4), constrained_layout=True)
    ax.plot(t, p, lw=0.4, color="0.6", label="sloshsph (1 kHz)")
    ax.plot(t, np.convolve(p, np.ones(5) / 5, mode="same"), lw=1.0, color="C0", label="sloshsph (5 ms avg)")
    for a in avg:
        ax.errorbar(a["time"] - 0.1, a["exp_mean"], yerr=2 * a["exp_std"], fmt="s", color="k", capsize=4,
                    label="experiment mean ± 2σ (drawn 0.1 s early)" if a["impact"] == 1 else None)
    finish(ax, "time [s]", "sensor 1 pressure [Pa]")
    figure = save_figure(fig, ctx, "spheric-10")
    return Outcome("spheric-10", "SPHERIC benchmark 10: lateral water impact, 93 mm fill, measured roll",
                   "Souto-Iglesias & Botia-Vera, SPHERIC Test 10: first four peaks over ~100 repeats",
                   f"dx = {dx * 1000:g} mm ({result.summary['particles_fluid']} fluid particles)", checks,
                   figure=figure,
                   notes=["Experimental peak times are not in the shipped statistics: timing is judged by "
                          "the spacing of the impacts.",
                          "A single impact's peak is one realisation of a chaotic flow: a change of the order of "
                          "the sums alone (sph.sort_interval 100 → 99, round-off only) moved the 1 kHz peaks of "
                          "the code of 2026-12-12 by up to 87 % (impact 4: 11 849 → 1 486 Pa) and its 5 ms "
                          "peaks by up to 23 %, and flipped single verdicts both ways; the experiment's ~100 "
                          "repeats scatter as much. Judge the model by the four impacts together, not one."])


# the thesis' field-maximum pressures for Kishev (Tables 5–6): no baffle, 0.05 m, 0.1 m, arrow 0.1 m
THESIS_KISHEV = {"kishev-2006": 5569.18, "kishev-2006-baffle-0.05": 3096.41,
                 "kishev-2006-baffle-0.1": 1942.76, "kishev-2006-arrow-0.1": 1672.73}


def kishev_baffles(ctx) -> Outcome:
    dx = 0.01 if ctx.quick else 0.006
    peaks, series = {}, {}
    for name in THESIS_KISHEV:
        case, result = simulate(ctx, name, dx=dx)
        t = result.series["time"]
        peaks[name] = float(result.series["left_20mm"][t > 1.0].max())
        series[name] = (t, result.series["left_20mm"])
    bare, thesis_bare = peaks["kishev-2006"], THESIS_KISHEV["kishev-2006"]
    checks = [Check(f"{name}: peak pressure", peaks[name], THESIS_KISHEV[name], "Pa",
                    "reported (thesis: field maximum)", None) for name in THESIS_KISHEV]
    for name in list(THESIS_KISHEV)[1:]:
        ours = 100 * (1 - peaks[name] / bare)
        theirs = 100 * (1 - THESIS_KISHEV[name] / thesis_bare)
        checks.append(Check(f"{name}: peak reduction", ours, theirs, "%", "same sign, > 20 %", ours > 20))
    ranking_ok = peaks["kishev-2006-baffle-0.05"] > min(peaks["kishev-2006-baffle-0.1"], peaks["kishev-2006-arrow-0.1"])
    checks.append(Check("0.1 m baffles beat the 0.05 m one (as in the thesis)", float(ranking_ok), 1.0, "-",
                        "true", ranking_ok))
    checks.append(Check("arrow / vertical 0.1 m peak ratio", peaks["kishev-2006-arrow-0.1"] / peaks["kishev-2006-baffle-0.1"],
                        THESIS_KISHEV["kishev-2006-arrow-0.1"] / THESIS_KISHEV["kishev-2006-baffle-0.1"], "-",
                        "reported (thesis: the arrow wins by 14 %)", None))
    fig, ax = plt.subplots(figsize=(9, 4), constrained_layout=True)
    for name, (t, p) in series.items():
        ax.plot(t, p, lw=0.8, label=f"{name}: peak {peaks[name]:.0f} Pa")
    finish(ax, "time [s]", "left wall, 20 mm [Pa]")
    figure = save_figure(fig, ctx, "kishev-baffles")
    return Outcome("kishev-baffles", "Kishev et al. (2006) tank with the thesis' baffles: peak left-wall pressure",
                   "the thesis, Tables 5–6 (field-maximum pressures; ours: left wall at 20 mm, after t = 1 s)",
                   f"dx = {dx * 1000:g} mm", checks, figure=figure,
                   notes=["The thesis' numbers are whole-field maxima of one snapshot, ours a wall transducer: "
                          "the reductions, not the pressures, are compared."])


def _crossings(t, eta, level, period, start, stop):
    """First up-crossing of ``level`` in each excitation period between ``start`` and
    ``stop`` [s], and the highest value in that period: lists (times, peaks)."""
    times, peaks = [], []
    k = start
    while k < stop - 1e-9:
        m = (t >= k) & (t < min(k + period, stop))
        if m.sum() > 2:
            tt, ee = t[m], eta[m]
            up = np.nonzero((ee[:-1] < level) & (ee[1:] >= level))[0]
            if up.size:
                j = up[0]
                times.append(float(tt[j] + (level - ee[j]) * (tt[j + 1] - tt[j]) / (ee[j + 1] - ee[j])))
                peaks.append(float(ee.max()))
        k += period
    return times, peaks


LEVEL = 0.025  # bore arrival: η rises through 25 mm, about half the measured crest


def bouscasse(ctx) -> Outcome:
    """Bores of a shallow layer under large sway: elevation 0.05 m from the left wall against
    Bouscasse et al. (2013), series 5, over their window t/T = 8.5 … 11."""
    dx = 0.006 if ctx.quick else 0.005
    h = 0.03
    T = 2 * math.pi / (1.231 * natural_frequency(1.0, h))
    start = 8.55 * T
    case, result = simulate(ctx, "bouscasse-2013", dx=dx, end=(1.6 if ctx.quick else 11.05) * T)
    t, eta = result.series["time"], result.series["eta_left"] - h
    t_ref, eta_ref = bouscasse_elevation(T)
    checks = [Check("leaked particles", result.summary["leaked_particles"], 0, "", "= 0",
                    result.summary["leaked_particles"] == 0)]
    if ctx.quick:  # the measured window starts at t/T = 8.5: a quick run checks the bore only
        times, peaks = _crossings(t, eta, LEVEL, T, 0.5 * T, t[-1])
        checks.append(Check("first bore at the gauge: peak elevation", max(peaks) if peaks else 0.0, None, "m",
                            "> 0.02 m (a bore forms)", bool(peaks) and max(peaks) > 0.02))
    else:
        stop = t_ref[-1]
        exp_times, exp_peaks = _crossings(t_ref, eta_ref, LEVEL, T, start, stop)
        sim_times, sim_peaks = _crossings(t, eta, LEVEL, T, start, stop)
        n = min(len(exp_times), len(sim_times))
        shift = np.array(sim_times[:n]) - np.array(exp_times[:n])
        ratio = np.array(sim_peaks[:n]) / np.array(exp_peaks[:n])
        window = (t >= t_ref[0]) & (t <= stop)
        sim_on_ref = np.interp(t_ref, t[window], eta[window])
        rms = float(np.sqrt(np.mean((sim_on_ref - eta_ref) ** 2)) / np.max(eta_ref))
        checks += [
            Check(f"bore arrival (η = 25 mm) − experiment's, mean of {n}", float(shift.mean() / T), 0.0, "T",
                  "|shift| < 0.05 T", n >= 2 and abs(shift.mean()) < 0.05 * T),
            Check("bore arrival: largest shift", float(np.max(np.abs(shift)) / T), 0.0, "T", "reported", None),
            Check(f"bore crest / experiment's, mean of {n}", float(ratio.mean()), 1.0, "-", "within 25 %",
                  n >= 2 and abs(ratio.mean() - 1) < 0.25),
            Check("RMS elevation difference / measured crest", 100 * rms, 0.0, "%", "reported", None),
        ]
    fig, ax = plt.subplots(figsize=(9, 4), constrained_layout=True)
    ax.plot(t / T, eta * 1000, lw=1.0, label="sloshsph")
    ax.plot(t_ref / T, eta_ref * 1000, "ko", ms=3, label="Bouscasse et al. (2013), experiment")
    if not ctx.quick:
        ax.set_xlim(8.0, 11.1)
    finish(ax, "t / T", "η at 0.05 m from the left wall [mm]")
    figure = save_figure(fig, ctx, "bouscasse-2013")
    return Outcome("bouscasse-2013", "Shallow-water sway: L = 1 m, h = 0.03 m, A = 0.07 m, ω = 1.231 ω1",
                   "Bouscasse et al. (2013) Int. J. Nonlin. Sci. Num. 14:123, series 5 (digitised by the PySPH "
                   "developers, ±3 %)", f"dx = {dx * 1000:g} mm, h/dx = {h / dx:.0f} "
                   f"({result.summary['particles_fluid']} fluid particles)", checks,
                   figure=figure,
                   notes=["The bores are judged per excitation period: arrival where η first rises through "
                          "25 mm (above the single-particle splashes ahead of the bore), crest the highest η in that period."])


# Bredmose et al. (2003) H10: impact times in the experiment and in the thesis' SPH (section 5.4)
BREDMOSE_EXPERIMENT = {"right": 6.52, "left": 7.52}
BREDMOSE_THESIS = {"right": 7.01, "left": 8.15}
STROKE_START = 6.21


def _bredmose_impacts(result) -> dict[str, float]:
    """Times of the run-up at the right wall and then at the left wall after the stroke: the
    highest surface at the gauges 5 cm from each wall (after the stroke starts, and for the
    left wall after the right-wall run-up), and the 20 ms-averaged pressure peaks at 25 mm
    in the same windows.  The gauges, not the transducers, time the impacts: on the right
    wall the 25 mm transducer is dominated by the tank's sudden acceleration at the stroke
    and shows no distinct wave peak."""
    t = result.series["time"]
    after = t > STROKE_START
    out = {"right": float(t[after][np.argmax(result.series["eta_right"][after])])}
    later = t > out["right"] + 0.2
    out["left"] = float(t[later][np.argmax(result.series["eta_left"][later])]) if later.any() else float("nan")
    p_right = moving_average(result.series["right_25mm"], 20)
    p_left = moving_average(result.series["left_25mm"], 20)
    settled = t > STROKE_START + 0.1  # skip the acceleration transient of the stroke
    out["p_right"] = float(p_right[settled].max())
    out["p_left"] = float(p_left[later].max()) if later.any() else float("nan")
    return out


def bredmose(ctx) -> Outcome:
    """Bredmose H10: when the stroke's wave hits the right wall and then the left one, against
    the experiment and the thesis' SPH; the stroke's unknown rate is varied."""
    dx = 0.02 if ctx.quick else 0.01
    rates = [12.0] if ctx.quick else [8.0, 12.0, 16.0]
    found, series = {}, {}
    for rate in rates:
        case, result = simulate(ctx, "bredmose-h10", [f"motion.segments.1.rate={rate}"], dx=dx,
                                label=f"bredmose-rate{rate:g}")
        found[rate] = _bredmose_impacts(result)
        series[rate] = result.series
    base = found[12.0]
    tol = 0.4 if ctx.quick else 0.25
    checks = []
    for wall in ("right", "left"):
        err = base[wall] - BREDMOSE_EXPERIMENT[wall]
        checks.append(Check(f"{wall}-wall run-up time − experiment's impact ({BREDMOSE_EXPERIMENT[wall]} s), rate 12/s",
                            err, 0.0, "s", f"|Δt| < {tol} s", abs(err) < tol))
        checks.append(Check(f"{wall}-wall: thesis' SPH − experiment's", BREDMOSE_THESIS[wall] - BREDMOSE_EXPERIMENT[wall],
                            0.0, "s", "reported (the thesis, section 5.4)", None))
        if len(rates) > 1:
            spread = [found[r][wall] for r in rates]
            checks.append(Check(f"{wall}-wall run-up time spread over stroke rates {rates[0]:g}–{rates[-1]:g}/s",
                                max(spread) - min(spread), None, "s", "reported (sensitivity to the unknown rate)",
                                None))
    rgh = case.fluid.density * 9.81 * case.fill[0].depth
    checks.append(Check("right wall, 25 mm: highest 20 ms-averaged pressure after the stroke / ρgh",
                        base["p_right"] / rgh, None, "-", "reported", None))
    checks.append(Check("left wall, 25 mm: impact peak (20 ms avg) / ρgh", base["p_left"] / rgh, None, "-",
                        "reported", None))
    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True, constrained_layout=True)
    for rate in rates:
        pr = series[rate]
        lw = 1.2 if rate == 12.0 else 0.6
        axes[0].plot(pr["time"], pr["eta_right"] * 1000, lw=lw, label=f"right gauge, rate {rate:g}/s")
        axes[0].plot(pr["time"], pr["eta_left"] * 1000, lw=lw, ls="--", label=f"left gauge, rate {rate:g}/s")
        axes[1].plot(pr["time"], moving_average(pr["right_25mm"], 20) / rgh, lw=lw, label=f"rate {rate:g}/s")
        axes[2].plot(pr["time"], moving_average(pr["left_25mm"], 20) / rgh, lw=lw, label=f"rate {rate:g}/s")
    for ax in axes:
        for wall, ls in (("right", "-"), ("left", "--")):
            ax.axvline(BREDMOSE_EXPERIMENT[wall], color="k", ls=ls, lw=0.8)
            ax.axvline(BREDMOSE_THESIS[wall], color="0.5", ls=ls, lw=0.8)
        ax.set_xlim(5.0, 8.3)
    axes[0].set_title("black: the experiment's impacts (right —, left --); grey: the thesis' SPH", fontsize=9)
    finish(axes[0], "", "surface 5 cm from the wall [mm]")
    finish(axes[1], "", "right wall, 25 mm: p/ρgh")
    finish(axes[2], "time [s]", "left wall, 25 mm: p/ρgh")
    figure = save_figure(fig, ctx, "bredmose-h10")
    return Outcome("bredmose-h10", "Bredmose et al. (2003) H10: impact times after the stroke",
                   "Bredmose et al. (2003) J. Fluid Mech. 490:217 (experiment: 6.52 s right, 7.52 s left); "
                   "the thesis, section 5.4 (its SPH: 7.01 s, 8.15 s)", f"dx = {dx * 1000:g} mm", checks,
                   figure=figure,
                   notes=["The stroke's rate is not published: 12/s makes the stroke take ~0.3 s as in the "
                          "thesis' Fig. 29; 8/s and 16/s show how much the impact times depend on it.",
                          "Impacts are timed by the run-up: the highest surface at the gauges 5 cm from each "
                          "wall.  The right-wall transducer at 25 mm is dominated by the tank's sudden "
                          "acceleration at the stroke and shows no distinct wave peak."])


AKYILDIZ_OMEGA = 2.0  # the pitch's angular frequency [rad/s] (Akyildiz & Ünal 2006)
AKYILDIZ_STILL = {"p2": 0.465 - 0.17, "p8": 0.465 - 0.45}  # depth of each transducer at rest [m]


def _pitch_harmonic(t, p):
    """Mean, amplitude and phase [deg] of the least-squares fit c + a·sin ωt + b·cos ωt =
    c + A·sin(ωt + φ) at the pitch's ω (:func:`sloshsph.analytic.fit_harmonics`)."""
    mean, ((a, b),) = fit_harmonics(t, p, [AKYILDIZ_OMEGA], mean=True)
    return float(mean), float(math.hypot(a, b)), math.degrees(math.atan2(b, a))


def akyildiz(ctx) -> Outcome:
    """Akyildiz & Ünal (2006): the 3D tank pitched 4° at 2 rad/s, 75 % full (ω/ω1 = 0.36, below the
    first mode: the pressure follows the pitch, amplified by the sloshing), against the measured
    pressure at p2 (+x end wall, 0.17 m up) and p8 (−x end wall, 0.45 m up, 15 mm under the still
    surface: it emerges while that end is up) over 0–10 s.

    Each record is fitted with c + A·sin(ωt + φ) at the pitch's ω, the experiment's digitised
    points and the run's probe samples alike.  Tolerances: p2's amplitude within 15 % and phase
    within 20°, p8's amplitude within 25 %; the means are reported.  Why these: the docs'
    validation gallery, "Tolerances, and why".
    """
    dx = 0.0575 if ctx.quick else 0.02
    end = 1.0 if ctx.quick else 10.0
    case, result = simulate(ctx, "akyildiz-2006-pitch", dx=dx, end=end)
    t = result.series["time"]
    rho = case.fluid.density
    checks = [Check("leaked particles", result.summary["leaked_particles"], 0, "", "= 0",
                    result.summary["leaked_particles"] == 0)]
    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True, constrained_layout=True)
    means = {}
    for ax, sensor, amplitude_bar in zip(axes, ("p2", "p8"), (0.15, 0.25)):
        t_exp, p_exp = akyildiz_pressure(sensor)
        p = result.series[sensor]
        keep = t_exp <= t[-1]
        sim_mean, sim_amp, sim_phase = _pitch_harmonic(t, p)
        exp_mean, exp_amp, exp_phase = _pitch_harmonic(t_exp[keep], p_exp[keep])
        lag = (sim_phase - exp_phase + 180.0) % 360.0 - 180.0
        at_rest = rho * 9.81 * AKYILDIZ_STILL[sensor]
        means[sensor] = (sim_mean, exp_mean, at_rest)
        judged = not ctx.quick
        checks += [Check(f"{sensor} amplitude at ω / measured", sim_amp / exp_amp, 1.0, "-",
                         f"within {amplitude_bar:.0%}", abs(sim_amp / exp_amp - 1) < amplitude_bar if judged else None)]
        if sensor == "p2":
            checks.append(Check("p2 phase − measured", lag, 0.0, "deg", "within 20°", abs(lag) < 20.0 if judged else None))
        checks.append(Check(f"{sensor} mean − measured", (sim_mean - exp_mean) / 1000.0, 0.0, "kPa",
                            f"reported (at rest ρg·depth = {at_rest / 1000:.2f} kPa)", None))
        ax.plot(t, p / 1000.0, lw=0.8, label="sloshsph")
        ax.plot(t_exp[keep], p_exp[keep] / 1000.0, "ko", ms=3.5, label="Akyildiz & Ünal (2006), experiment")
        finish(ax, "t [s]" if sensor == "p8" else "", f"{sensor} [kPa]")
    figure = save_figure(fig, ctx, "akyildiz-2006-pitch")
    return Outcome("akyildiz-2006-pitch", "3D tank 0.92 × 0.46 × 0.62 m, 75 % full, pitched 4° at 2 rad/s",
                   "Akyildiz & Ünal (2006) Ocean Eng. 33:2135, Fig. 5 (experiment; digitised by the PySPH developers)",
                   f"dx = {dx * 1000:g} mm ({result.summary['particles_fluid']} fluid particles), 0–{end:g} s", checks,
                   figure=figure,
                   notes=["Amplitude and phase are those of a least-squares fit at the pitch's ω = 2 rad/s over "
                          "the whole record (the experiment's points are 0.37 s apart).",
                          "The means: p2 {:.2f} kPa in the run against {:.2f} kPa measured, ρg·depth at rest "
                          "{:.2f} kPa; p8 {:.2f} against {:.2f} kPa.  The measured p8 reads 0.24 kPa while its end "
                          "is up and the gauge out of the water: the record stands about a quarter of a kPa above "
                          "the hydrostatics, so the means are reported, not judged.".format(
                              *(v / 1000.0 for v in means["p2"]), *(v / 1000.0 for v in means["p8"][:2]))])
