"""Riemann-solver SPH (Zhang, Hu & Adams 2017): two-particle and lattice checks of the
interface pressure P*, its limiter, and the solver's density flux (physics.momentum,
physics.continuity), through the production pair loop."""

import numpy as np
import pytest

from sloshsph.boundaries import NoRepulsion
from sloshsph.kernels import KERNELS, kernel_values
from sloshsph.neighbors import CellGrid
from sloshsph.physics.rates import (RIEMANN_FULL, RIEMANN_LOW_DISSIPATION, RIEMANN_NONE, PairConstants,
                                    compute_rates)

KID = KERNELS["wendland_c2"].kid
H, M, C0 = 0.013, 0.1, 20.0


def rates(x, v, rho, p, riemann=RIEMANN_LOW_DISSIPATION, eta=3.0, alpha=0.0):
    """acc and dρ/dt of a few fluid particles without gravity."""
    x = np.asarray(x, float)
    n = len(x)
    grid = CellGrid.covering(x.min(0) - 0.1, x.max(0) + 0.1, 2 * H, n)
    grid.build(x)
    acc, drho = np.zeros((n, 2)), np.zeros(n)
    constants = PairConstants(kid=KID, support2=4.0, symmetrize_max=False, uniform_h=True, alpha=alpha, beta=0.0,
                              nu=0.0, eps_xsph=0.0, diffusion=0, delta_c0=0.0, rho0_over_b=7.0 / C0 ** 2,
                              rho0=1000.0, inv_gamma=1.0 / 7.0, wall_continuity=False, riemann=riemann,
                              riemann_eta=eta, c0=C0)
    v = np.asarray(v, float)
    compute_rates(x, v, v, np.asarray(rho, float), np.asarray(p, float), np.full(n, C0), np.full(n, M),
                  np.full(n, H), np.zeros(n, np.int8), grid, constants, (0.0, 0.0), NoRepulsion(), acc, drho,
                  np.zeros((0, 2)), np.zeros(n))
    return acc, drho


def _dwdr(r):
    return kernel_values(KID, np.array([r]), H)[1][0]


def test_at_rest_it_is_the_classic_pressure_term():
    """v = 0: P* = (p_i + p_j)/2, so −2m·P*/(ρ_iρ_j)·∇W equals the classic −m(p_i/ρ_i² + p_j/ρ_j²)∇W
    when ρ_i = ρ_j (exact algebra: round-off tolerance)."""
    x = [[0, 0], [0.01, 0]]
    a_r, _ = rates(x, [[0, 0], [0, 0]], [1000, 1000], [500, 900])
    a_c, _ = rates(x, [[0, 0], [0, 0]], [1000, 1000], [500, 900], riemann=RIEMANN_NONE)
    assert np.allclose(a_r, a_c, rtol=1e-12, atol=0)
    # ∇_0 W_01 = (dW/dr)·x_01/r = (−dW/dr, 0): particle 0 is pushed towards −x
    expected = -M * 2 * 0.5 * (500 + 900) / 1000 ** 2 * (-_dwdr(0.01))
    assert a_r[0, 0] == pytest.approx(expected, rel=1e-12) and a_r[0, 0] < 0


@pytest.mark.parametrize("riemann", [RIEMANN_LOW_DISSIPATION, RIEMANN_FULL])
def test_approach_adds_the_limited_dissipation(riemann):
    """Two particles approaching at 2u: U_L − U_R = 2u, P* − p̄ = ρ̄·β·u with β = min(η·2u, c0)
    (limited) or c0 (full) — the exact value of eq. 10/11 of Zhang et al. (2017)."""
    u, r = 0.5, 0.01
    x = [[0, 0], [r, 0]]
    acc, _ = rates(x, [[u, 0], [-u, 0]], [1000, 1000], [0, 0], riemann=riemann)
    beta = min(3.0 * 2 * u, C0) if riemann == RIEMANN_LOW_DISSIPATION else C0
    p_star = 1000 * beta * 2 * u / 2
    # ∇_0 W_01 = dW/dr·x_01/r = −dW/dr along +x: particle 0 pushed to −x
    expected = -M * 2 * p_star / 1000 ** 2 * (-_dwdr(r))
    assert acc[0, 0] == pytest.approx(expected, rel=1e-12)
    assert acc[0, 0] < 0 < acc[1, 0] and acc[0, 0] == pytest.approx(-acc[1, 0], rel=1e-12)


def test_the_limiter_leaves_expansion_undamped():
    """Receding pairs: β = 0 with the limiter (no dissipation), β = c0 without (a pull)."""
    x = [[0, 0], [0.01, 0]]
    v = [[-0.5, 0], [0.5, 0]]
    acc, _ = rates(x, v, [1000, 1000], [0, 0])
    assert np.all(acc == 0)
    acc_full, _ = rates(x, v, [1000, 1000], [0, 0], riemann=RIEMANN_FULL)
    assert acc_full[0, 0] > 0 > acc_full[1, 0]  # the full solver resists the expansion


def test_density_flux_runs_from_high_to_low_pressure_and_is_conservative():
    """At rest the Riemann velocity v* = (p_i − p_j)/(2ρ̄c0)·e_ij makes dρ_i/dt = ρ_i V_j (p_i − p_j)
    (dW/dr)/(ρ̄ c0): the high-pressure particle loses density, and Σ V_i dρ_i/ρ_i = 0 (a flux)."""
    r = 0.01
    _, drho = rates([[0, 0], [r, 0]], [[0, 0], [0, 0]], [1000, 1000], [2000, 0])
    expected = 1000 * (M / 1000) * 2000 * _dwdr(r) / (1000 * C0)
    assert drho[0] == pytest.approx(expected, rel=1e-12) and drho[0] < 0 < drho[1]
    rng = np.random.default_rng(3)
    x = rng.uniform(0, 0.05, (60, 2))
    rho = rng.uniform(995, 1005, 60)
    _, drho = rates(x, np.zeros((60, 2)), rho, rng.uniform(-500, 3000, 60))
    volume_rate = np.sum(M / rho * drho / rho)
    assert abs(volume_rate) <= 1e-12 * np.sum(M / rho * np.abs(drho) / rho)


def test_momentum_is_conserved_in_a_disordered_cloud():
    """P* is symmetric in the pair, so Σ m·a = 0 to round-off (1e-12 of Σ m|a|)."""
    rng = np.random.default_rng(7)
    n = 80
    x = rng.uniform(0, 0.06, (n, 2))
    acc, _ = rates(x, rng.normal(0, 1, (n, 2)), rng.uniform(990, 1010, n), rng.uniform(-500, 3000, n))
    assert np.linalg.norm(M * acc.sum(0)) <= 1e-12 * M * np.abs(acc).sum()
    assert np.abs(acc).sum() > 0


def test_uniform_lattice_at_uniform_pressure_feels_no_force():
    """Interior of a uniform lattice at rest with uniform p: Σ_j ∇W_ij = 0 by symmetry, so the
    Riemann form (like the classic one) gives no acceleration and no density rate
    (round-off: 1e-9 of a single pair's term)."""
    dx = 0.01
    g = np.arange(-4, 5) * dx
    x = np.array([[a, b] for a in g for b in g])
    n = len(x)
    acc, drho = rates(x, np.zeros((n, 2)), np.full(n, 1000.0), np.full(n, 1500.0))
    centre = np.argmin(np.hypot(x[:, 0], x[:, 1]))
    single = M * 2 * 1500 / 1000 ** 2 * abs(_dwdr(dx))
    assert np.abs(acc[centre]).max() <= 1e-9 * single and abs(drho[centre]) <= 1e-9
