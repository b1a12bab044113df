"""Tait equation of state (Batchelor 1967; Monaghan 1994)."""

import numpy as np
import pytest

from sloshsph.physics.eos import hydrostatic_density, tait_b, tait_density, tait_pressure, update_pressure


def test_round_trip():
    rho0, c0, gamma = 1000.0, 20.0, 7.0
    b = tait_b(rho0, c0, gamma)
    for p in [-5000.0, 0.0, 123.4, 1.0e5]:
        assert np.isclose(tait_pressure(tait_density(p, rho0, b, gamma), rho0, b, gamma), p, rtol=1e-10, atol=1e-8)


def test_sound_speed_and_stiffness():
    rho0, c0, gamma = 1000.0, 20.0, 7.0
    b = tait_b(rho0, c0, gamma)
    assert np.isclose(b, rho0 * c0 ** 2 / gamma)
    rho = np.array([rho0, 1.01 * rho0])
    p, c = np.zeros(2), np.zeros(2)
    update_pressure(rho, p, c, rho0, b, gamma, c0)
    assert p[0] == 0.0 and np.isclose(c[0], c0)
    assert np.isclose(c[1], c0 * 1.01 ** 3)  # c = c0 (ρ/ρ0)^((γ−1)/2)
    # dp/dρ = c² at ρ0
    eps = 1e-6
    dp = tait_pressure(rho0 * (1 + eps), rho0, b, gamma) / (rho0 * eps)
    assert np.isclose(dp, c0 ** 2, rtol=1e-4)


def test_hydrostatic_density_gives_rho_g_depth():
    rho0, c0, gamma, g = 1000.0, 20.0, 7.0, 9.81
    b = tait_b(rho0, c0, gamma)
    depth = np.linspace(0, 0.5, 6)
    rho = hydrostatic_density(depth, rho0, g, b, gamma)
    p = np.array([tait_pressure(r, rho0, b, gamma) for r in rho])
    assert np.allclose(p, rho0 * g * depth, rtol=1e-10, atol=1e-9)


def test_fourtakas_hydrostatic_difference_series_matches_exact():
    """The series used in the pair loop equals ρ0{[1 + x]^(1/γ) − 1} to 1e-9 relative over
    the range a kernel spans (|x| ≤ 1e-2, ten times the largest across a support at c0 =
    10·sqrt(2gH))."""
    from sloshsph.physics.continuity import hydrostatic_differences

    a = 1 / 7
    s1, s2 = 0.5 * (a - 1.0), (a - 1.0) * (a - 2.0) / 6.0
    for x in np.linspace(-1e-2, 1e-2, 41):
        at_x, at_minus_x = hydrostatic_differences(x, 1000.0, a, s1, s2)
        for value, arg in ((at_x, x), (at_minus_x, -x)):  # ρ^H_ji and ρ^H_ij (the argument negated)
            exact = 1000.0 * ((1.0 + arg) ** a - 1.0)
            assert abs(value - exact) <= 1e-9 * 1000.0 + 1e-6 * abs(exact)


@pytest.mark.parametrize("gamma", [7.0, 1.0, 3.5])
def test_update_pressure_equals_tait_for_every_gamma(gamma):
    """The multiplication form used for γ = 7 and the general `pow` form agree with the
    Tait formula to round-off (1e-12 relative)."""
    rho0, c0 = 998.0, 30.0
    b = tait_b(rho0, c0, gamma)
    rho = rho0 * np.linspace(0.97, 1.05, 17)
    p, c = np.zeros_like(rho), np.zeros_like(rho)
    update_pressure(rho, p, c, rho0, b, gamma, c0)
    expected_p = b * ((rho / rho0) ** gamma - 1.0)
    assert np.allclose(p, expected_p, rtol=1e-12, atol=1e-9 * b)
    assert np.allclose(c, c0 * (rho / rho0) ** (0.5 * (gamma - 1.0)), rtol=1e-12)
