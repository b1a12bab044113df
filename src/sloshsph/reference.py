"""Published reference data shipped with the package (``data/reference``, each CSV with its
source header), and the mapping from built-in cases to the curves drawn beside their probes.

Sources (see each file's header for the digitisation and units):

* Koshizuka & Oka (1996) dam-break surge front (experiment), Z/L vs t·sqrt(2g/L).
* Lobovsky et al. (2014) H = 300 mm dam break, downstream-wall pressure: sensors 1, 3, 4
  (digitised means) and sensor 2 (2.5/50/97.5 percentiles of ~100 repeats), p/(ρgH) vs
  t·sqrt(g/H).
* Jurjević (1999) lid-driven cavity at Re = 1, centre-line velocities (experiment and FE).
* Buchner (2002) dam-break wall pressure, p/(ρgH) vs t·sqrt(g/H).
* Bouscasse et al. (2013) series 5 shallow-water sway: elevation 0.05 m from the left wall
  vs t/T.
* SPHERIC Test 9 (Souto-Iglesias & Botia-Vera): the measured roll extrema of the water record
  T_1-94_A100mm (tuned liquid damper).
* SPHERIC Test 10 (Souto-Iglesias & Botia-Vera): statistics of the first four lateral-impact
  peaks at sensor 1 over ~100 repeats (mean, std, median, min, max).
* Akyildiz & Ünal (2006) 3D tank pitched 4° at 2 rad/s, 75 % full: pressure at transducers
  p2 and p8 (experiment, Fig. 5), kPa vs t.
"""

from __future__ import annotations

import math
from importlib import resources

import numpy as np

from .probes import impacts

G = 9.81


def load(name: str) -> tuple[list[str], np.ndarray]:
    """Column names and data of ``data/reference/<name>.csv`` (``#`` lines skipped)."""
    path = resources.files("sloshsph") / "data" / "reference" / f"{name}.csv"
    lines = [line for line in path.read_text(encoding="utf-8").splitlines()
             if line.strip() and not line.startswith("#")]
    header = lines[0].split(",")
    data = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
    return header, data


def koshizuka_front(L: float) -> tuple[np.ndarray, np.ndarray]:
    """Measured front (t [s], x [m]) for a column of width ``L`` [m] (Koshizuka & Oka 1996)."""
    _, data = load("damBreak_KoshizukaOka1996_front_exp_pysph")
    return data[:, 0] / math.sqrt(2 * G / L), data[:, 1] * L


def lobovsky_sensor(index: int, H: float = 0.3, rho: float = 997.0):
    """Lobovsky et al. (2014) sensor ``index`` (1–4): (t [s], p [Pa]) or, for sensor 2,
    (t [s], p2.5 [Pa], median [Pa], p97.5 [Pa])."""
    scale_t = math.sqrt(H / G)
    scale_p = rho * G * H
    if index == 2:
        _, data = load("damBreak_Lobovsky2014_H300_sensor2_percentiles_aquagpusph")
        return data[:, 0] * scale_t, data[:, 1] * scale_p, data[:, 2] * scale_p, data[:, 3] * scale_p
    _, data = load(f"damBreak_Lobovsky2014_H300_sensor{index}_pysph")
    return data[:, 0] * scale_t, data[:, 1] * scale_p


def buchner_pressure() -> tuple[np.ndarray, np.ndarray]:
    """Buchner (2002) far-wall pressure at 0.2H: (t·sqrt(g/H), p/(ρgH)), sorted in time."""
    _, data = load("damBreak_Buchner2002_pressure_pysph")
    data = data[np.argsort(data[:, 0], kind="stable")]
    return data[:, 0], data[:, 1]


def bouscasse_elevation(period: float) -> tuple[np.ndarray, np.ndarray]:
    """Bouscasse et al. (2013) series 5: measured elevation above the still level 0.05 m from
    the left wall, (t [s], eta [m]), for the excitation ``period`` [s]."""
    _, data = load("slosh_Bouscasse2013_series5_elevation_pysph")
    data = data[np.argsort(data[:, 0], kind="stable")]
    return data[:, 0] * period, data[:, 1]


def spheric10_peaks() -> dict[str, np.ndarray]:
    """SPHERIC 10 first-four impact peaks at sensor 1: arrays mean, std, median, min, max [Pa]."""
    _, data = load("spheric10_lateral_water_first4_peaks_stats")
    return {"mean": data[:, 1] * 100.0, "std": data[:, 2] * 100.0, "median": data[:, 3] * 100.0,
            "min": data[:, 4] * 100.0, "max": data[:, 5] * 100.0}


def kleefsman_pressure(sensor: str, rho: float = 1000.0, H: float = 0.55) -> tuple[np.ndarray, np.ndarray]:
    """Kleefsman et al. (2005), SPHERIC 2: measured pressure on the box, sensor ``"P1"`` or
    ``"P3"``, as (t [s], p [Pa]) from t·sqrt(g/H) and p/(ρgH), H = 0.55 m the column height."""
    _, data = load(f"damBreak3D_Kleefsman2005_pressure_{sensor}_pysph")
    data = data[np.argsort(data[:, 0], kind="stable")]
    return data[:, 0] * math.sqrt(H / G), data[:, 1] * rho * G * H


def kleefsman_heights() -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Kleefsman et al. (2005), SPHERIC 2: measured water heights, gauge name (published
    numbering H1–H4) → (t [s], h [m])."""
    names, data = load("damBreak3D_Kleefsman2005_water_heights_lethe")
    return {name: (data[:, 0], data[:, k]) for k, name in enumerate(names) if k > 0}


def akyildiz_pressure(sensor: str) -> tuple[np.ndarray, np.ndarray]:
    """Akyildiz & Ünal (2006), the unbaffled tank pitched 4° at 2 rad/s: measured pressure at
    transducer ``"p2"`` or ``"p8"`` as (t [s], p [Pa])."""
    _, data = load(f"slosh3D_AkyildizUnal2006_pitch4deg_{sensor}_pysph")
    return data[:, 0], data[:, 1] * 1000.0


def probe_references(case) -> dict:
    """Reference curves for a built-in case's probes: name → (t, value, label)."""
    name = case.case.name
    refs = {}
    if name == "dam-break-koshizuka":
        L = case.derived.fill_boxes[0][1]
        t, x = koshizuka_front(L)
        refs["front"] = (t, x, "Koshizuka & Oka (1996)")
    elif name == "dam-break-lobovsky":
        for k in (1, 2, 3, 4):
            series = lobovsky_sensor(k, rho=case.fluid.density)
            refs[f"sensor{k}"] = (series[0], series[2] if k == 2 else series[1],
                                  f"Lobovsky et al. (2014) sensor {k}" + (" median" if k == 2 else ""))
    elif name == "kleefsman-2005":
        for sensor in ("P1", "P3"):
            t, p = kleefsman_pressure(sensor, rho=case.fluid.density)
            refs[sensor] = (t, p, f"Kleefsman et al. (2005) {sensor}")
        for gauge, (t, height) in kleefsman_heights().items():
            refs[gauge] = (t, height, f"Kleefsman et al. (2005) {gauge}")
    elif name == "akyildiz-2006-pitch":
        for sensor in ("p2", "p8"):
            t, p = akyildiz_pressure(sensor)
            refs[sensor] = (t, p, f"Akyildiz & Ünal (2006) {sensor}")
    return refs


def spheric10_comparison(t: np.ndarray, p: np.ndarray, average: float = 0.005,
                         threshold: float = 910.0) -> list[dict]:
    """The first four impacts of a simulated SPHERIC 10 sensor-1 history against the
    experiment's repeat-to-repeat statistics.

    The signal is averaged over ``average`` seconds (0: raw samples), impacts are found by
    :func:`sloshsph.probes.impacts` (threshold ρgH ≈ 910 Pa at the 93 mm fill).  The four
    roll cycles with the largest pressure impulse (events more than half a roll period,
    0.8 s, apart) are the four impacts; each reports the highest peak among its events
    within 0.4 s (a long tail split from its spike belongs to the same impact, a lone splash
    spike does not make an impact).  They are matched, in time order, to the experiment's
    peaks 1–4.  Returns
    per impact: time, simulated peak, experimental mean/std/min/max, z-score and whether the
    peak lies within mean ± 2σ and within the observed range.
    """
    samples = max(1, int(round(average / float(np.median(np.diff(t)))))) if average > 0 else 1
    smooth = np.convolve(p, np.ones(samples) / samples, mode="same") if samples > 1 else p
    events = impacts(t, smooth, threshold)
    anchors: list[dict] = []
    for ev in sorted(events, key=lambda ev: -ev["impulse"]):
        if len(anchors) < 4 and all(abs(ev["time"] - other["time"]) > 0.8 for other in anchors):
            anchors.append(ev)
    main = []
    for anchor in sorted(anchors, key=lambda ev: ev["time"]):
        near = [ev for ev in events if abs(ev["time"] - anchor["time"]) <= 0.4]
        best = max(near, key=lambda ev: ev["peak"])
        main.append(dict(best, impulse=sum(ev["impulse"] for ev in near)))
    ref = spheric10_peaks()
    rows = []
    for k, ev in enumerate(main):
        mean, std = ref["mean"][k], ref["std"][k]
        rows.append({"impact": k + 1, "time": ev["time"], "peak": ev["peak"], "impulse": ev["impulse"],
                     "exp_mean": mean, "exp_std": std, "exp_min": ref["min"][k], "exp_max": ref["max"][k],
                     "z": (ev["peak"] - mean) / std,
                     "within_2sigma": bool(abs(ev["peak"] - mean) <= 2 * std),
                     "within_range": bool(ref["min"][k] <= ev["peak"] <= ref["max"][k])})
    return rows


def spheric9_water_roll() -> tuple[np.ndarray, np.ndarray]:
    """SPHERIC Test 9's measured roll, water at 92 mm, T = 1.94 s, A = 100 mm (Souto-Iglesias &
    Botia-Vera; record T_1-94_A100mm): the extrema (t [s], θ [deg]) of the record — every
    maximum and minimum up to 40 s, the maxima after, to 88.7 s."""
    _, data = load("spheric9_T1-94_A100mm_water_roll_extrema_exp")
    return data[:, 0], data[:, 1]


def spheric9_mass_position():
    """The moving mass's measured ξ(t) of SPHERIC Test 9's record T_1-94_A100mm (the packaged
    motion table, see its header) as a function t → (ξ [m], ξ' [m/s]): the table law a case
    file's ``position = {type = "table", ...}`` builds (natural cubic spline, last value held)."""
    from .structure import Law, LawOptions

    law = Law(LawOptions(type="table", file="spheric9_T1-94_A100mm_xi.csv", skip_rows=1), "", "spheric9")

    def xi(t: float) -> tuple[float, float]:
        f, f1, _ = law.at(t)
        return f, f1
    return xi
