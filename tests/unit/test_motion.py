"""Rigid tank motion: laws, derivatives, tables, and wall particles that follow them."""

import math

import numpy as np
import pytest

from sloshsph.setup import resolve_case
from sloshsph.engine import Engine
from sloshsph.frames import inverse_transform, transform
from sloshsph.motion import CriticallyDamped, Piecewise, Roll, Sinusoid, Table
from sloshsph.state import WALL


def numerical_derivatives(motion, t, eps=1e-5):
    k0, kp, km = motion.at(t), motion.at(t + eps), motion.at(t - eps)
    dv = (kp.d - km.d) / (2 * eps)
    da = (kp.d - 2 * k0.d + km.d) / eps ** 2
    om = (kp.theta - km.theta) / (2 * eps)
    al = (kp.theta - 2 * k0.theta + km.theta) / eps ** 2
    return k0, dv, da, om, al


@pytest.mark.parametrize("motion", [
    Sinusoid("x", 0.05, 1.3, 30.0, 0.0),
    Sinusoid("y", 0.02, 0.8, 0.0, 1.5),
    Roll(4.0, 1.63, 0.0, 0.5),
    Piecewise([(1.0, Sinusoid("x", 0.01, 0.7, 0.0, 0.4)), (3.0, CriticallyDamped("x", -0.06, 12.0))]),
])
@pytest.mark.parametrize("t", [0.13, 0.37, 0.81, 1.7, 2.4])
def test_velocity_and_acceleration_are_the_derivatives(motion, t):
    k, dv, da, om, al = numerical_derivatives(motion, t)
    assert np.allclose(k.dv, dv, atol=1e-7) and np.allclose(k.da, da, atol=2e-4)
    assert math.isclose(k.omega, om, abs_tol=1e-7) and math.isclose(k.alpha, al, abs_tol=2e-4)


def test_piecewise_is_continuous_in_position_and_velocity():
    first = Sinusoid("x", 0.01, 2.443, 0.0, 2.0)
    stroke = Piecewise([(6.21, first), (9.0, CriticallyDamped("x", -0.06, 12.0))])
    before, after = stroke.at(6.21 - 1e-9), stroke.at(6.21 + 1e-9)
    assert np.allclose(before.d, after.d, atol=1e-8) and np.allclose(before.dv, after.dv, atol=1e-6)
    assert math.isclose(stroke.at(8.9).d[0], -0.06, abs_tol=1e-4)  # reaches the target


def test_ramp_starts_from_rest():
    k = Sinusoid("x", 0.05, 1.0, 0.0, 2.0).at(0.0)
    assert np.allclose([k.d, k.dv, k.da], 0.0)


def test_table_reproduces_samples_and_has_consistent_velocity():
    t = np.linspace(0, 2, 401)
    x = 0.03 * np.sin(2 * np.pi * t / 0.9)
    theta = 3.0 * np.sin(2 * np.pi * t / 1.1)
    table = Table(t, {"x": x, "theta": theta})
    for k in [0, 57, 200, 399]:
        state = table.at(t[k])
        assert math.isclose(state.d[0], x[k], abs_tol=1e-12)
        assert math.isclose(state.theta, math.radians(theta[k]), abs_tol=1e-12)
    state = table.at(0.5)
    assert math.isclose(state.dv[0], 0.03 * 2 * np.pi / 0.9 * np.cos(2 * np.pi * 0.5 / 0.9), rel_tol=1e-4)


def test_transform_round_trip_and_sign_convention():
    pts = np.array([[0.0, 0.0], [0.9, 0.0], [0.45, 0.3]])
    k = Roll(10.0, 1.0, 90.0, 0.0).at(0.0)  # θ = +10°: counter-clockwise
    pivot = np.array([0.45, 0.0])
    lab = transform(pts, k, pivot)
    assert lab[0, 1] < 0 < lab[1, 1]  # the left wall goes down (SPHERIC 10 convention)
    assert np.allclose(inverse_transform(lab, k, pivot), pts, atol=1e-14)


@pytest.mark.parametrize("motion", [
    ["motion.type='sinusoid'", "motion.amplitude=0.05", "motion.period=1.3", "motion.phase=20.0"],
    ["motion.type='roll'", "motion.amplitude=5.0", "motion.period=1.5", "motion.phase=45.0"],
])
def test_wall_particles_and_probes_follow_the_tank_to_round_off(motion):
    case = resolve_case("hydrostatic", motion + ["output.snapshots=false"], dx=0.02)
    engine = Engine(case)
    s = engine.particles
    walls = s.kind == WALL
    for t in [0.0, 0.31, 0.77]:
        engine.place_walls(t)
        k = engine.motion.at(t)
        expected = transform(s.x_tank[walls], k, engine.pivot)
        assert np.allclose(s.x[walls], expected, rtol=0, atol=1e-13)
        r = s.x[walls] - engine.pivot - k.d
        v = k.dv + k.omega * np.column_stack([-r[:, 1], r[:, 0]])
        assert np.allclose(s.v[walls], v, rtol=0, atol=1e-12)
        # a probe defined in the tank frame maps back to itself
        probe = np.array([[0.0, 0.05]])
        assert np.allclose(engine.to_tank_frame(engine.to_lab_frame(probe)), probe, atol=1e-14)


def test_impact_detection_peak_time_and_impulse():
    """Two Gaussian pulses on a ripple: two impacts, peak within 2 %, its time within 3 ms, the
    impulse ∫p dt of each within 2 % of the pulse's integral over its span."""
    from sloshsph.probes import impacts

    t = np.arange(0.0, 4.0, 1e-3)
    pulses = [(1.0, 5000.0, 0.01), (3.0, 3000.0, 0.02)]
    p = sum(a * np.exp(-0.5 * ((t - t0) / s) ** 2) for t0, a, s in pulses)
    p = p + 50.0 * np.sin(2 * np.pi * 40 * t)  # acoustic ripple below the threshold
    events = impacts(t, p, threshold=1000.0)
    assert len(events) == 2
    for ev, (t0, a, s) in zip(events, pulses):
        assert abs(ev["time"] - t0) <= 3e-3 and abs(ev["peak"] / a - 1) < 0.02  # the ripple shifts a broad peak by ~2 ms
        span = (t >= ev["start"]) & (t <= ev["start"] + ev["duration"])
        assert abs(ev["impulse"] / np.trapezoid(p[span], t[span]) - 1) < 0.02
        assert 0 < ev["rise_time"] < 3 * s


def test_impact_ripples_within_separation_are_one_impact():
    from sloshsph.probes import impacts

    t = np.arange(0.0, 1.0, 1e-3)
    p = np.where((t > 0.5) & (t < 0.53), 4000.0 * (np.sin(2 * np.pi * 200 * t) > 0), 0.0)
    assert len(impacts(t, p, 1000.0, separation=0.05)) == 1
    assert len(impacts(t, p, 1000.0, separation=0.0)) > 1


def test_grid_follows_a_tank_whose_motion_is_not_known_in_advance():
    """A motion known only as it happens (``known_in_advance = False``, a tank moved by its
    water) gets a grid over the tank where it is; when the tank (with its water) moves out of
    it, the next evaluation rebuilds the grid around it, every particle inside."""
    from sloshsph.frames import Kinematics
    from sloshsph.motion import Motion

    class Drifting(Motion):
        known_in_advance = False

        def at(self, t):
            k = Kinematics.rest()
            k.d[0], k.dv[0] = 2.0 * t * t, 4.0 * t  # 2 m/s² to the right
            return k

    case = resolve_case("hydrostatic", ["motion.type='sinusoid'", "motion.amplitude=0.01", "output.snapshots=false"],
                        dx=0.02)
    engine = Engine(case)
    engine.motion = Drifting()
    engine.grid = engine._make_grid()
    first = engine.grid.upper.copy()
    engine.place_walls(0.5, move_fluid=True)  # the tank and its water have moved 0.5 m: out of the grid
    engine.evaluate()
    lower, upper = engine.box()
    assert upper[0] > first[0] + 0.4 and lower[0] > 0.0  # around the tank where it is now
    s = engine.particles
    assert np.all(s.x >= lower) and np.all(s.x <= upper)
    assert engine.escaped().size == 0
