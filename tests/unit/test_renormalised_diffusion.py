"""The δ-SPH diffusion of Antuono et al. (2010) with the renormalised density gradient
(physics.renormalisation): the gradient is exact for a linear field, also where the free
surface cuts the kernel, so the diffusion of a linearly stratified (hydrostatic) density is
zero; it is a flux between particles (conserves Σ V_i ρ_i); and it still damps noise."""

import numpy as np
import pytest

from sloshsph.boundaries import NoRepulsion
from sloshsph.kernels import KERNELS
from sloshsph.neighbors import CellGrid
from sloshsph.physics.rates import (DIFFUSION_ANTUONO, DIFFUSION_MOLTENI, PairConstants, compute_rates,
                                    compute_rates_gather)
from sloshsph.physics.renormalisation import density_gradient

KID = KERNELS["wendland_c2"].kid
DX, C0, RHO0 = 0.01, 20.0, 1000.0
H = 1.5 * DX


def lattice(nx=16, ny=10):
    """A block of liquid on a square lattice: free surface on all four sides."""
    gx, gy = np.meshgrid(np.arange(nx) * DX, np.arange(ny) * DX, indexing="ij")
    return np.column_stack([gx.ravel(), gy.ravel()])


def _grid(x):
    grid = CellGrid.covering(x.min(0) - 0.1, x.max(0) + 0.1, 2 * H, len(x))
    grid.build(x)
    return grid


def drho_of(x, rho, diffusion, gather=False):
    n = len(x)
    m = np.full(n, RHO0 * DX * DX)
    constants = PairConstants(kid=KID, support2=4.0, symmetrize_max=False, uniform_h=True, alpha=0.0, beta=0.0,
                              nu=0.0, eps_xsph=0.0, diffusion=diffusion, delta_c0=0.1 * C0,
                              rho0_over_b=7.0 / C0 ** 2, rho0=RHO0, inv_gamma=1.0 / 7.0, wall_continuity=False)
    acc, drho = np.zeros((n, 2)), np.zeros(n)
    fn = compute_rates_gather if gather else compute_rates
    fn(x, np.zeros((n, 2)), np.zeros((n, 2)), rho, np.zeros(n), np.full(n, C0), m, np.full(n, H),
       np.zeros(n, np.int8), _grid(x), constants, (0.0, 0.0), NoRepulsion(), acc, drho, np.zeros((0, 2)),
       np.zeros(n))
    return drho, m


def test_the_renormalised_gradient_is_exact_for_a_linear_field():
    """On every particle of the block, corners and surface rows included (cut kernels), the
    gradient of ρ = ρ0 + a·x + b·y is (a, b) to round-off (1e-9 relative)."""
    x = lattice()
    n = len(x)
    a, b = 3.0, -40.0
    rho = RHO0 + a * x[:, 0] + b * x[:, 1]
    out = np.full((n, 2), np.nan)
    density_gradient(x, rho, np.full(n, RHO0 * DX * DX), np.full(n, H), np.zeros(n, np.int8), _grid(x), KID, 2.0,
                     out)
    assert np.allclose(out, [a, b], rtol=0, atol=1e-9 * abs(b))


def test_a_linearly_stratified_density_is_not_diffused():
    """Hydrostatic stratification ρ = ρ0(1 + g·(H − y)/c0²): Antuono's term is zero to round-off;
    Molteni's is not (it diffuses the stratification away at the surface and bottom rows)."""
    x = lattice()
    rho = RHO0 * (1 + 9.81 * (x[:, 1].max() - x[:, 1]) / C0 ** 2)
    antuono, _ = drho_of(x, rho, DIFFUSION_ANTUONO)
    molteni, _ = drho_of(x, rho, DIFFUSION_MOLTENI)
    assert np.max(np.abs(molteni)) > 1.0  # kg/m³/s: a real drift
    assert np.max(np.abs(antuono)) <= 1e-8 * np.max(np.abs(molteni))


def test_it_is_a_flux_and_damps_noise():
    """Random density noise: Σ V_i dρ_i/dt = 0 to round-off (mass moves between particles), and
    the noise decays: Σ V_i (ρ_i − ρ̄) dρ_i/dt < 0.  The gather form agrees (1e-9)."""
    x = lattice()
    rng = np.random.default_rng(5)
    rho = RHO0 + rng.normal(0, 1.0, len(x))
    drho, m = drho_of(x, rho, DIFFUSION_ANTUONO)
    vol = m / rho
    assert abs(np.sum(vol * drho)) <= 1e-12 * np.sum(vol * np.abs(drho))
    assert np.sum(vol * (rho - rho.mean()) * drho) < 0
    gather, _ = drho_of(x, rho, DIFFUSION_ANTUONO, gather=True)
    assert np.max(np.abs(drho - gather)) <= 1e-9 * np.max(np.abs(drho))


@pytest.mark.parametrize("spacing", [1.0, 4.0])
def test_isolated_particles_fall_back_to_molteni(spacing):
    """A pair alone (a singular renormalisation matrix) gets no gradient, so the term is
    Molteni's 2(ρ_j − ρ_i) (exact equality); beyond the support, nothing."""
    x = np.array([[0.0, 0.0], [spacing * DX, 0.0]])
    rho = np.array([1000.0, 1005.0])
    antuono, _ = drho_of(x, rho, DIFFUSION_ANTUONO)
    molteni, _ = drho_of(x, rho, DIFFUSION_MOLTENI)
    assert np.array_equal(antuono, molteni)
