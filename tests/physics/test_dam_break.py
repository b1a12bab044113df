"""Dam breaks against experiments.

* Koshizuka & Oka (1996): surge-front position Z/L against t·sqrt(2g/L), for T ≤ 2.5.
* Lobovsky et al. (2014), H = 0.3 m: arrival time and first peak of the downstream-wall
  pressure at sensor 2 (15 mm) against the 2.5–97.5 % band of their ~100 repeats.
"""

import math

import numpy as np
import pytest

from sloshsph.setup import resolve_case
from sloshsph.reference import koshizuka_front, lobovsky_sensor
from sloshsph.api import run


@pytest.fixture(scope="module")
def koshizuka():
    case = resolve_case("dam-break-koshizuka", ["output.snapshots=false"], end_time=0.24)
    return case, run(case, None, progress=False)


def test_koshizuka_front(koshizuka):
    """Front within 15 % of the measurement and below the Ritter (1892) bound 2·sqrt(gH)·t.

    15 %: SPH (like the MPS of Koshizuka & Oka themselves) runs ahead of this experiment,
    whose gate took a finite time to open — the published simulations of this case scatter
    up to ~10–15 % above it by T = 2.5 — plus the ±3 % of the digitised data.
    """
    case, result = koshizuka
    L = case.derived.fill_boxes[0][1]
    H = case.derived.fill_boxes[0][3]
    t_exp, x_exp = koshizuka_front(L)
    keep = (t_exp * math.sqrt(2 * 9.81 / L) <= 2.5) & (t_exp > 0)
    sim = np.interp(t_exp[keep], result.series["time"], result.series["front"])
    ratio = sim / x_exp[keep]
    assert np.all(np.abs(ratio - 1.0) < 0.15), ratio
    ritter = L + 2.0 * math.sqrt(9.81 * H) * result.series["time"]
    assert np.all(result.series["front"] <= ritter + case.particles.dx)
    assert result.summary["leaked_particles"] == 0


@pytest.fixture(scope="module")
def lobovsky():
    case = resolve_case("dam-break-lobovsky", ["output.snapshots=false"], dx=0.005, end_time=0.55)
    return case, run(case, None, progress=False)


def _moving_average(signal, samples):
    return np.convolve(signal, np.ones(samples) / samples, mode="same")


def test_lobovsky_sensor2_arrival_first_peak_and_impulse(lobovsky):
    """Sensor 2 (15 mm) against the 2.5–97.5 % band of Lobovsky et al. (2014).

    Simulation and each percentile curve are averaged over the same 10 ms window: a point
    sample of weakly-compressible SPH carries acoustic noise (period ~2H/c0 ≈ 25 ms) that a
    real sensor face does not.  Tolerances at dx = 5 mm (60 particles over H):

    * arrival (p > ρgH/2) within 15 ms of the band's arrival window (the front crosses 1 m
      at ~3 m/s: 15 ms is ~4 % of the travel time);
    * first peak between 0.75× the 2.5 % curve and 1.5× the 97.5 % curve: impact peaks of
      coarse WCSPH overshoot (here ~+20 % above the band's top) and converge with dx;
    * pressure impulse ∫p dt over 0.42–0.52 s (Peregrine 2003) within 25 % of the median's.
    """
    case, result = lobovsky
    t_ref, low, median, high = lobovsky_sensor(2, rho=case.fluid.density)
    window = 0.010
    k_ref = int(round(window / (t_ref[1] - t_ref[0])))
    low, median, high = (_moving_average(a, k_ref) for a in (low, median, high))
    t = result.series["time"]
    raw = result.series["sensor2"]
    p = _moving_average(raw, int(round(window / case.output.probe_interval)))
    rgh = case.fluid.density * 9.81 * 0.3
    arrive_early = t_ref[np.argmax(high > 0.5 * rgh)]
    arrive_late = t_ref[np.argmax(low > 0.5 * rgh)]
    arrival = t[np.argmax(p > 0.5 * rgh)]
    assert arrive_early - 0.015 <= arrival <= arrive_late + 0.015, (arrival, arrive_early, arrive_late)
    first = (t >= arrival) & (t <= arrival + 0.04)
    peak = p[first].max()
    ref_window = (t_ref > arrive_early) & (t_ref < arrive_late + 0.04)
    assert 0.75 * low[ref_window].max() <= peak <= 1.5 * high[ref_window].max(), \
        (peak, low[ref_window].max(), high[ref_window].max())
    span = (t > 0.42) & (t < 0.52)
    span_ref = (t_ref > 0.42) & (t_ref < 0.52)
    impulse = np.trapezoid(raw[span], t[span])
    impulse_ref = np.trapezoid(median[span_ref], t_ref[span_ref])
    assert abs(impulse / impulse_ref - 1.0) < 0.25, (impulse, impulse_ref)
    assert result.summary["leaked_particles"] == 0
