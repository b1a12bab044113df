"""Sloshing against linear potential-flow theory (Faltinsen 1978; Faltinsen & Timokha 2009)."""

import math

import numpy as np
import pytest

from sloshsph.analytic import (fit_harmonics, natural_frequency, sway_elevation_amplitude,
                               sway_pressure_amplitude)
from sloshsph.setup import resolve_case
from sloshsph.api import run


def zero_crossing_periods(t, signal):
    s = signal - signal.mean()
    idx = np.nonzero((s[:-1] > 0) & (s[1:] <= 0))[0]
    tc = t[idx] - s[idx] * (t[idx + 1] - t[idx]) / (s[idx + 1] - s[idx])
    return np.diff(tc)


@pytest.fixture(scope="module")
def free_decay():
    case = resolve_case("linear-sloshing", ["output.snapshots=false"])
    return case, run(case, None, progress=False)


def test_first_mode_period_of_free_decay(free_decay):
    """Measured first-mode period within 2 % of 2π/ω1, ω1² = g·k1·tanh(k1·h), k1 = π/L."""
    case, result = free_decay
    L, h = case.tank.width, case.fill[0].depth
    t1 = 2 * math.pi / natural_frequency(L, h)
    t = result.series["time"]
    periods = zero_crossing_periods(t[t > 0.3], result.series["eta_left"][t > 0.3])
    measured = periods.mean()
    assert len(periods) >= 2
    assert abs(measured / t1 - 1.0) < 0.02, (measured, t1)


def test_forced_sway_below_resonance_matches_linear_theory():
    """Sway A·sin(ωt), A = 5 mm, ω = 0.6·ω1: the harmonic at ω of the elevation (x = 5 cm)
    and of the wall pressure (mid-depth) against the steady linear solution (Faltinsen 1978).

    The motion is ramped in over 2 periods; the fit over the next 4 periods includes the free
    first mode (the transient) so that it does not leak into the forced amplitude.
    Tolerance 8 % on the in-phase amplitude (the free-decay period is 1.4 % short at this
    resolution, and the 1 kHz pressure carries acoustic noise) and the quadrature part below
    10 % of it (phase within 6°; linear theory has no damping, the response is in phase).
    """
    L, h, A = 0.5, 0.2, 0.005
    w1 = natural_frequency(L, h)
    w = 0.6 * w1
    T = 2 * math.pi / w
    case = resolve_case("linear-sloshing", [
        "output.snapshots=false", "fill.0.wave_amplitude=0.0", "motion.type='sinusoid'",
        "motion.direction='x'", f"motion.amplitude={A}", f"motion.period={T}",
        f"motion.ramp={2 * T}", f"time.end={6 * T}"])
    result = run(case, None, progress=False)
    t = result.series["time"]
    keep = t > 2 * T
    (a_eta, b_eta), _ = fit_harmonics(t[keep], result.series["eta_left"][keep], [w, w1])
    (a_p, b_p), _ = fit_harmonics(t[keep], result.series["p_left"][keep], [w, w1])
    eta_theory = sway_elevation_amplitude(case.probe[0].x, L, h, A, w)
    sample_x = case.derived.h  # the transducer samples one h inside the wall
    p_theory = sway_pressure_amplitude(sample_x, case.probe[1].position[1], L, h, A, w,
                                       rho=case.fluid.density)
    assert abs(a_eta / eta_theory - 1.0) < 0.08, (a_eta, eta_theory)
    assert abs(a_p / p_theory - 1.0) < 0.08, (a_p, p_theory)
    assert abs(b_eta) < 0.1 * abs(a_eta) and abs(b_p) < 0.1 * abs(a_p)
    assert result.summary["leaked_particles"] == 0


def test_spheric10_impact_sequence_coarse():
    """SPHERIC benchmark 10 at dx = 8 mm (12 particles over the fill; the 4 mm comparison with
    the experiment's peak statistics is validation/spheric10.py): one left-wall impact per
    roll cycle — four main impacts, spaced by the roll period 1.63 s within 3 % — and their
    5 ms-averaged peaks inside half the smallest and 1.5× the largest of the ~100 measured
    repeats (coarse resolution: impact peaks are not converged here)."""
    from sloshsph.reference import spheric10_comparison

    case = resolve_case("spheric-10", ["output.snapshots=false"], dx=0.008)
    result = run(case, None, progress=False)
    rows = spheric10_comparison(result.series["time"], result.series["sensor1"], average=0.005)
    assert len(rows) == 4
    spacing = np.diff([r["time"] for r in rows])
    assert np.all(np.abs(spacing / 1.63 - 1.0) < 0.03), spacing
    for r in rows:
        assert 0.5 * r["exp_min"] <= r["peak"] <= 1.5 * r["exp_max"], r
    assert result.summary["leaked_particles"] == 0
