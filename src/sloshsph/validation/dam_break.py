"""Dam breaks: Koshizuka & Oka (1996) front; Lobovsky et al. (2014) and Buchner (2002) wall
pressure."""

from __future__ import annotations

import math

import numpy as np

from ..reference import buchner_pressure, koshizuka_front, lobovsky_sensor
from . import Check, Outcome
from .common import finish, moving_average, plt, save_figure, simulate


KOSHIZUKA_L = 0.146


def koshizuka_front_error(result, L: float = KOSHIZUKA_L) -> np.ndarray:
    """The simulated front's relative error against Koshizuka & Oka's at each measured
    time with 0 < t·sqrt(2g/L) ≤ 2.5 (before the front reaches the wall)."""
    t_exp, x_exp = koshizuka_front(L)
    T = t_exp * math.sqrt(2 * 9.81 / L)
    keep = (T <= 2.5) & (T > 0)
    return np.interp(t_exp[keep], result.series["time"], result.series["front"]) / x_exp[keep] - 1.0


def koshizuka(ctx) -> Outcome:
    """Surge front Z/L against t·sqrt(2g/L), T ≤ 2.5 (before the front reaches the wall)."""
    L = KOSHIZUKA_L
    dx = L / (20 if ctx.quick else 40)
    case, result = simulate(ctx, "dam-break-koshizuka", dx=dx, end=0.25)
    t_exp, x_exp = koshizuka_front(L)
    T = t_exp * math.sqrt(2 * 9.81 / L)
    err = koshizuka_front_error(result, L)
    rms = float(np.sqrt(np.mean(err ** 2)))
    fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
    ax.plot(result.series["time"] * math.sqrt(2 * 9.81 / L), result.series["front"] / L, label="sloshsph")
    ax.plot(T, x_exp / L, "ko", label="Koshizuka & Oka (1996), experiment")
    ax.plot(T, 1 + 2 * T, "k:", lw=0.8, label="Ritter (1892) bound, 2·sqrt(gH)·t")
    ax.fill_between(T, x_exp / L * 0.97, x_exp / L * 1.03, color="0.8", label="±3 % digitisation")
    ax.set_xlim(0, 3.2)
    ax.set_ylim(1, 4.2)
    finish(ax, "t·sqrt(2g/L)", "Z/L")
    figure = save_figure(fig, ctx, "dam-break-koshizuka")
    bound = 0.15 if not ctx.quick else 0.2
    return Outcome(
        "dam-break-koshizuka", "Dam-break surge front, column L × 2L, L = 0.146 m",
        "Koshizuka & Oka (1996) Nucl. Sci. Eng. 123:421 (digitised experiment, ±3 %)",
        f"dx = L/{round(L / dx)} ({result.summary['particles_fluid']} fluid particles)",
        [Check("RMS relative front error, T ≤ 2.5", 100 * rms, 0.0, "%", f"< {100 * bound:.0f} %", rms < bound),
         Check("largest front error, T ≤ 2.5", 100 * float(np.max(np.abs(err))), 0.0, "%", "reported", None),
         Check("front lead at T ≈ 2.3", 100 * float(err[-1]), 0.0, "%", "reported", None),
         Check("leaked particles", result.summary["leaked_particles"], 0, "", "= 0",
               result.summary["leaked_particles"] == 0)],
        figure=figure,
        notes=["SPH runs ahead of this experiment, as the published SPH and MPS results of the "
               "case do: the gate of the experiment took a finite time to open."])


def lobovsky_impulses(result, case) -> tuple[float, float]:
    """Pressure impulse ∫p dt of sensor 2 over 0.42–0.52 s: the simulated and the median of
    Lobovsky et al.'s repeats [Pa·s]."""
    t_ref, _, median, _ = lobovsky_sensor(2, rho=case.fluid.density)
    t = result.series["time"]
    span, span_ref = (t > 0.42) & (t < 0.52), (t_ref > 0.42) & (t_ref < 0.52)
    return (float(np.trapezoid(result.series["sensor2"][span], t[span])),
            float(np.trapezoid(median[span_ref], t_ref[span_ref])))


def lobovsky(ctx) -> Outcome:
    """Downstream-wall pressure at sensor 2 (15 mm): arrival, first peak, impulse vs the band."""
    dx = 0.01 if ctx.quick else 0.005
    case, result = simulate(ctx, "dam-break-lobovsky", dx=dx, end=0.6)
    t_ref, low, median, high = lobovsky_sensor(2, rho=case.fluid.density)
    k_ref = int(round(0.010 / (t_ref[1] - t_ref[0])))
    low_s, med_s, high_s = (moving_average(a, k_ref) for a in (low, median, high))
    t = result.series["time"]
    raw = result.series["sensor2"]
    p = moving_average(raw, 10)
    rgh = case.fluid.density * 9.81 * 0.3
    arrive_early = t_ref[np.argmax(high_s > 0.5 * rgh)]
    arrive_late = t_ref[np.argmax(low_s > 0.5 * rgh)]
    arrive_median = t_ref[np.argmax(med_s > 0.5 * rgh)]
    arrival = t[np.argmax(p > 0.5 * rgh)]
    first = (t >= arrival) & (t <= arrival + 0.04)
    peak = float(p[first].max())
    window = (t_ref > arrive_early) & (t_ref < arrive_late + 0.04)
    lo_f, hi_f = (0.5, 2.5) if ctx.quick else (0.75, 1.5)  # coarse quick runs overshoot more
    impulse, impulse_ref = lobovsky_impulses(result, case)
    checks = [
        Check("arrival time (p > ρgH/2) − median's", 1000 * (arrival - arrive_median), 0.0, "ms",
              "within the band's window ±15 ms",
              bool(arrive_early - 0.015 <= arrival <= arrive_late + 0.015)),
        Check("first peak (10 ms average) / band's 97.5 %", peak / high_s[window].max(), 1.0, "-",
              f"{lo_f}·p2.5 … {hi_f}·p97.5", bool(lo_f * low_s[window].max() <= peak <= hi_f * high_s[window].max())),
        Check("pressure impulse 0.42–0.52 s / median's", impulse / impulse_ref, 1.0, "-", "within 25 %",
              abs(impulse / impulse_ref - 1.0) < 0.25),
    ]
    for k in (1, 3, 4):
        tr, pr = lobovsky_sensor(k, rho=case.fluid.density)
        m = (tr > 0.4) & (tr < 0.6)
        sim_peak = float(moving_average(result.series[f"sensor{k}"], 10)[(t > 0.4) & (t < 0.6)].max())
        checks.append(Check(f"sensor {k} peak (10 ms avg) / measured", sim_peak / pr[m].max(), 1.0, "-",
                            "reported (single digitised curve)", None))
    fig, ax = plt.subplots(figsize=(7, 4), constrained_layout=True)
    ax.fill_between(t_ref, low_s, high_s, color="0.8", label="experiment 2.5–97.5 % (10 ms avg)")
    ax.plot(t_ref, med_s, "k", lw=1, label="experiment median")
    ax.plot(t, raw, color="C0", lw=0.4, alpha=0.5, label="sloshsph (1 kHz)")
    ax.plot(t, p, color="C0", lw=1.2, label="sloshsph (10 ms avg)")
    ax.set_xlim(0.35, 0.6)
    ax.set_ylim(-1000, max(2.0 * high_s.max(), 1.2 * peak))
    finish(ax, "time [s]", "pressure at sensor 2 [Pa]")
    figure = save_figure(fig, ctx, "dam-break-lobovsky")
    return Outcome("dam-break-lobovsky", "Dam break H = 0.3 m, downstream-wall pressure (sensor 2, 15 mm)",
                   "Lobovsky et al. (2014) J. Fluids Struct. 48:407, ~100 repeats (percentiles)",
                   f"dx = {dx * 1000:g} mm ({result.summary['particles_fluid']} fluid particles)", checks,
                   figure=figure,
                   notes=["Sensors 1, 3, 4 are single digitised mean curves: their ratios are reported, "
                          "not judged."])


# Issue 20: why the load at 0.2H comes late — measured on 2026-12-15 at H/60 (variants of
# dam-break-buchner, arrival of p > 0.25ρgH in t·sqrt(g/H), 10 ms average; the experiment's: 2.51)
BUCHNER_LATE_LOAD = (
    "Why the load comes late (measured at H/60, arrival of p > 0.25ρgH in t·sqrt(g/H); measured 2.51). Not the "
    "transducer's depth: read Δx, h or 2h inside the wall, 2.91, 2.92, 3.02. Not the wall's slip: free-slip "
    "2.94, no laminar term 2.94; other wall treatments: Adami 2.92, dynamic 2.82; shifting: δ+ 2.91. The "
    "artificial viscosity moves it (α = 0.01: 2.65; 0.005: 2.80), not monotonically. The front itself is on "
    "time (it reaches the wall at 2.52; the 15 mm sensor's load at 2.51), and the flow arriving there is "
    "the ideal dam break's thin tongue: its depth 0.11 m before the wall follows Ritter's (1892) solution, "
    "0.070H against 0.071H at t·sqrt(g/H) = 2.5 and 0.106H against 0.111H at 3.0, far below the "
    "sensor's 0.2H. No variant gives the measured early peak (0.69ρgH at 2.74): the simulated load at "
    "0.2H builds as that tongue thickens and runs up, reaching the measured plateau (≈0.55ρgH) at "
    "≈3.1. The measured front is blunter than the ideal one — as the Koshizuka & Oka front, which the "
    "simulation leads by up to 14 %, also shows — and the cause lies in the flow arriving, not in the "
    "transducer or the wall's slip. One wall term does delay it: the artificial viscosity between fluid and wall "
    "particles (issue 20's schemes table). Π acts along each pair's line, oblique to the wall, so fluid running along "
    "the wall past the wall particles reads as an approach and is braked. Kept between fluid particles only "
    "(sph.artificial_viscosity.walls = false), the arrival is 2.74 at H/60 (default 2.92) and 2.50 at H/30 "
    "(default 2.73, the measured 2.51); the same change brings Lobovsky's sensor-2 impulse from 0.77 to 1.07 "
    "of the median's. It also lets SPHERIC 10's first impact overshoot (z = +6.3 at 8 mm), so it is an "
    "option, not the default.")


def buchner_scaled(result, case, H: float = 0.3) -> tuple[np.ndarray, np.ndarray]:
    """The far-wall probe as Buchner's record is: (t·sqrt(g/H), p/(ρgH)), the pressure a
    10 ms average (as for Lobovsky)."""
    return (result.series["time"] * math.sqrt(9.81 / H),
            moving_average(result.series["p_wall"], 10) / (case.fluid.density * 9.81 * H))


def buchner_arrival(T: np.ndarray, P: np.ndarray, level: float) -> float:
    """First T at which P exceeds ``level`` after the Ritter (1892) front, 2·sqrt(gH), can
    have covered the 3.366H between the column and the wall (t·sqrt(g/H) = 1.683): earlier
    excursions of the digitised record are sensor noise."""
    after = T > (5.366 - 2.0) / 2.0
    return float(T[after][np.argmax(P[after] > level)])


def buchner(ctx) -> Outcome:
    """Far-wall pressure at 0.2H against Buchner (2002), in Froude-scaled units."""
    H = 0.3
    dx = H / (30 if ctx.quick else 60)
    case, result = simulate(ctx, "dam-break-buchner", dx=dx, end=1.35)
    T_ref, P_ref = buchner_pressure()
    T, P = buchner_scaled(result, case, H)
    arrive_ref, arrive = buchner_arrival(T_ref, P_ref, 0.25), buchner_arrival(T, P, 0.25)
    contact_ref, contact = buchner_arrival(T_ref, P_ref, 0.1), buchner_arrival(T, P, 0.1)
    plateau_ref = float(P_ref[(T_ref > 3.0) & (T_ref < 5.0)].mean())
    plateau = float(P[(T > 3.0) & (T < 5.0)].mean())
    second_ref = T_ref[(T_ref > 5.0) & (T_ref < 6.5)][np.argmax(P_ref[(T_ref > 5.0) & (T_ref < 6.5)])]
    late = (T > 5.0) & (T < 6.5)
    second = T[late][np.argmax(P[late])]
    tol_a, tol_p = (0.3, 0.3) if ctx.quick else (0.15, 0.15)
    checks = [
        Check("arrival (p > 0.25ρgH) − experiment's, t·sqrt(g/H)", arrive - arrive_ref, 0.0, "-",
              f"within ±{tol_a} (digitisation ±3 %)", abs(arrive - arrive_ref) < tol_a),
        Check("first contact (p > 0.1ρgH) − experiment's, t·sqrt(g/H)", contact - contact_ref, 0.0, "-",
              "reported", None),
        Check("mean pressure 3 < t·sqrt(g/H) < 5 / experiment's", plateau / plateau_ref, 1.0, "-",
              f"within {100 * tol_p:.0f} %", abs(plateau / plateau_ref - 1) < tol_p),
        Check("second peak (reflected wave) time − experiment's", second - second_ref, 0.0, "-", "reported", None),
        Check("leaked particles", result.summary["leaked_particles"], 0, "", "= 0",
              result.summary["leaked_particles"] == 0),
    ]
    fig, ax = plt.subplots(figsize=(7, 4), constrained_layout=True)
    ax.plot(T, result.series["p_wall"] / (case.fluid.density * 9.81 * H), color="C0", lw=0.4, alpha=0.5,
            label="sloshsph (1 kHz)")
    ax.plot(T, P, color="C0", lw=1.2, label="sloshsph (10 ms avg)")
    ax.plot(T_ref, P_ref, "ko", ms=3, label="Buchner (2002), experiment")
    ax.set_xlim(0, 7.5)
    ax.set_ylim(-0.3, 1.5)
    finish(ax, "t·sqrt(g/H)", "p / (ρgH) at 0.2H")
    figure = save_figure(fig, ctx, "dam-break-buchner")
    return Outcome("dam-break-buchner", "Dam break, column 2H × H, far-wall pressure at 0.2H",
                   "Buchner (2002) PhD thesis TU Delft (digitised by the PySPH developers, ±3 %)",
                   f"dx = H/{round(H / dx)} ({result.summary['particles_fluid']} fluid particles)", checks,
                   figure=figure,
                   notes=["The record is non-dimensional; the case runs at H = 0.3 m (Froude scaling). "
                          "The digitised curve oscillates around zero before the wave arrives "
                          "(sensor noise): arrival and contact are searched after the Ritter front could "
                          "reach the wall (t·sqrt(g/H) = 1.68).  The simulated wave reaches 0.2H late and its "
                          "load builds up where the measured one jumps; at 15 mm (Lobovsky sensor 2, same "
                          "geometry) the arrival is within the experimental band.",
                          BUCHNER_LATE_LOAD])


def _first_above(t: np.ndarray, signal: np.ndarray, level: float) -> float:
    """The first time ``signal`` exceeds ``level`` (nan: never)."""
    above = np.nonzero(signal > level)[0]
    return float(t[above[0]]) if above.size else math.nan


def kleefsman(ctx) -> Outcome:
    """SPHERIC 2 (Kleefsman et al. 2005): the 3D dam break onto a box, the first 2 s.

    Tolerances: arrivals within 0.05 s; the first pressure peak on the box within 25 %; the
    pressures' RMS difference over 0–2 s (the run's 5 ms mean against the digitised record) under
    0.2 ρgH; the water heights' RMS difference over 0–2 s under 0.03 m.  Why these: the docs'
    validation gallery, "Tolerances, and why".
    """
    from ..reference import kleefsman_heights, kleefsman_pressure

    dx = 0.08 if ctx.quick else 0.02
    end = 1.0 if ctx.quick else 2.0
    case, result = simulate(ctx, "kleefsman-2005", dx=dx, end=end)
    t = result.series["time"]
    rho = case.fluid.density
    scale = rho * 9.81 * 0.55
    checks = []
    fig, axes = plt.subplots(3, 2, figsize=(10, 8), constrained_layout=True)
    for ax, sensor in zip(axes[0], ("P1", "P3")):
        t_exp, p_exp = kleefsman_pressure(sensor, rho=rho)
        p = result.series[sensor]
        arrival, arrival_exp = _first_above(t, p, 0.5 * scale), _first_above(t_exp, p_exp, 0.5 * scale)
        window = (t > arrival_exp - 0.1) & (t < arrival_exp + 0.2)
        window_exp = (t_exp > arrival_exp - 0.1) & (t_exp < arrival_exp + 0.2)
        peak, peak_exp = float(np.max(p[window])), float(np.max(p_exp[window_exp]))
        # the record over 0–end: the digitised curve (its points joined by straight lines, as
        # the digitiser placed them to follow it) on the run's 1 kHz times, against the run's
        # 5 ms mean, which the figure draws
        mean5 = moving_average(p, 5)
        span = (t >= t_exp[0]) & (t <= end)
        rms = float(np.sqrt(np.mean((mean5[span] - np.interp(t[span], t_exp, p_exp)) ** 2))) / scale
        checks += [Check(f"{sensor} arrival (p > ρgH/2)", arrival, arrival_exp, "s", "within 0.05 s",
                         abs(arrival - arrival_exp) < 0.05 if not ctx.quick else None),
                   Check(f"{sensor} first peak / measured", peak / peak_exp, 1.0, "-", "within 25 %",
                         abs(peak / peak_exp - 1.0) < 0.25 if not ctx.quick else None),
                   Check(f"{sensor} RMS difference (5 ms mean) / ρgH, 0–{end:g} s", rms, 0.0, "-", "< 0.2",
                         rms < 0.2 if not ctx.quick else None)]
        ax.plot(t, mean5 / scale, lw=0.9, label="sloshsph (5 ms avg)")
        ax.plot(t_exp, p_exp / scale, "k.-", lw=0.6, ms=3, label="Kleefsman et al. (2005)")
        ax.set_xlim(0, end)
        finish(ax, "t [s]", f"{sensor}: p/(ρgH)")
    heights = kleefsman_heights()
    for ax, gauge in zip(axes[1:].ravel(), ("H1", "H2", "H3", "H4")):
        t_exp, h_exp = heights[gauge]
        keep = t_exp <= end
        h = np.interp(t_exp[keep], t, result.series[gauge])
        rms = float(np.sqrt(np.mean((h - h_exp[keep]) ** 2)))
        checks.append(Check(f"{gauge} RMS height difference, 0–{end:g} s", rms, 0.0, "m", "< 0.03 m",
                            rms < 0.03 if not ctx.quick else None))
        if gauge != "H4":
            arrival, arrival_exp = _first_above(t, result.series[gauge], 0.02), _first_above(t_exp, h_exp, 0.02)
            checks.append(Check(f"{gauge} arrival (h > 0.02 m)", arrival, arrival_exp, "s", "within 0.05 s",
                                abs(arrival - arrival_exp) < 0.05 if not ctx.quick else None))
        ax.plot(t, result.series[gauge], lw=0.9, label="sloshsph")
        ax.plot(t_exp, h_exp, "k", lw=0.6, label="Kleefsman et al. (2005)")
        ax.set_xlim(0, end)
        finish(ax, "t [s]", f"{gauge} [m]")
    checks.append(Check("leaked particles", result.summary["leaked_particles"], 0, "", "= 0",
                        result.summary["leaked_particles"] == 0))
    figure = save_figure(fig, ctx, "kleefsman-2005")
    return Outcome(
        "kleefsman-2005", "SPHERIC 2: 3D dam break onto a box (3.22 × 1 × 1 m tank, 0.55 m column)",
        "Kleefsman et al. (2005) J. Comput. Phys. 206:363 (experiment; pressures digitised ±3 %, heights ~1 kHz)",
        f"dx = {dx * 1000:g} mm ({result.summary['particles_fluid']} fluid particles), 0–{end:g} s", checks, figure=figure,
        notes=["P2, P4 and P5–P8 are recorded (probes.csv) but have no data here to compare with."])


def quasi_2d(ctx) -> Outcome:
    """A 3D run of a 2D case: Koshizuka & Oka's dam break in a tank eight particles thin, the
    same scheme and walls (no slip, Π on the wall pairs) on its side walls as on its floor,
    against the 2D run at the same dx; the bar is the 2D run's own change when dx is halved
    (what 2D resolution convergence allows: a 3D run that differs less is as good as 2D)."""
    L = KOSHIZUKA_L
    dx = L / (8 if ctx.quick else 20)
    breadth = (4 if ctx.quick else 8) * dx
    _, coarse = simulate(ctx, "dam-break-koshizuka", dx=dx, end=0.25, label="quasi-2d-2d")
    _, fine = simulate(ctx, "dam-break-koshizuka", dx=dx / 2, end=0.25, label="quasi-2d-2d-fine")
    three = ["tank.shape='box'", f"tank.breadth={breadth}", f"fill.0.y=[0.0, {breadth}]", "fill.0.z=[0.0, 0.292]"]
    _, thin = simulate(ctx, "dam-break-koshizuka", three, dx=dx, end=0.25, label="quasi-2d-3d")
    t_exp, _ = koshizuka_front(L)
    T = t_exp * math.sqrt(2 * 9.81 / L)
    times = t_exp[(T > 0) & (T <= 2.5)]

    def front(result):
        return np.interp(times, result.series["time"], result.series["front"])

    f2, f2_fine, f3 = front(coarse), front(fine), front(thin)
    convergence = float(np.sqrt(np.mean(((f2_fine - f2) / L) ** 2)))
    difference = float(np.sqrt(np.mean(((f3 - f2) / L) ** 2)))
    fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
    scale = math.sqrt(2 * 9.81 / L)
    for result, label in ((coarse, f"2D, dx = L/{round(L / dx)}"), (fine, f"2D, dx = L/{round(2 * L / dx)}"),
                          (thin, f"3D, breadth {breadth * 1000:.0f} mm, dx = L/{round(L / dx)}")):
        ax.plot(result.series["time"] * scale, result.series["front"] / L, label=label)
    ax.set_xlim(0, 2.6)
    finish(ax, "t·sqrt(2g/L)", "Z/L")
    figure = save_figure(fig, ctx, "quasi-2d")
    return Outcome(
        "quasi-2d", "A 2D case in 3D: Koshizuka & Oka's dam break in a tank 8 particles thin",
        "the 2D run at the same dx; bar: the 2D run's change at dx/2",
        f"dx = L/{round(L / dx)}, breadth {breadth * 1000:.1f} mm ({thin.summary['particles_fluid']} fluid particles)",
        [Check("RMS front difference 3D − 2D, T ≤ 2.5 (of L)", difference, 0.0, "-",
               f"≤ the 2D change at dx/2 ({convergence:.3g})", difference <= convergence if not ctx.quick else None),
         Check("RMS front change 2D at dx/2, T ≤ 2.5 (of L)", convergence, 0.0, "-", "reported", None),
         Check("leaked particles (3D)", thin.summary["leaked_particles"], 0, "", "= 0",
               thin.summary["leaked_particles"] == 0)],
        figure=figure,
        notes=["The side walls are the floor's walls (no slip, Π on the wall pairs): the thin tank's friction "
               "is in the difference."])
