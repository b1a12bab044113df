"""Issue 21's first brick: the gather form of the rates (the reference every production loop is
checked against) in three dimensions, against the same sums written out pair by pair in NumPy
over all pairs (no cell list).  Tolerance 1e-9 of the largest magnitude: the same terms in
another summation order."""

import numpy as np

from sloshsph.boundaries import NoRepulsion
from sloshsph.kernels import KERNELS, kernel_values
from sloshsph.neighbors import CellGrid
from sloshsph.physics.rates import DIFFUSION_MOLTENI, PairConstants, compute_rates_gather

KID = KERNELS["wendland_c2"].kid
H, C0, RHO0 = 0.015, 20.0, 1000.0


def _cloud(n=400, seed=3):
    rng = np.random.default_rng(seed)
    x = rng.uniform(0, 0.08, (n, 3))
    v = rng.normal(0, 0.5, (n, 3))
    rho = rng.uniform(995, 1005, n)
    p = C0 ** 2 * (rho - RHO0)
    return x, v, rho, p, np.full(n, RHO0 * 0.01 ** 3)


def _reference(x, v, rho, p, m, alpha, delta):
    """dv/dt and dρ/dt of Monaghan (1992) with Π and Molteni & Colagrossi's (2009) δ term,
    summed over every pair inside the support (FORMULAS.md)."""
    xij = x[:, None, :] - x[None, :, :]
    r = np.linalg.norm(xij, axis=2)
    inside = (r < 2 * H) & (r > 0)
    _, dw = kernel_values(KID, np.where(inside, r, H).ravel(), H, dim=3)
    F = np.where(inside, dw.reshape(r.shape) / np.where(inside, r, 1.0), 0.0)
    grad = F[:, :, None] * xij
    vij = v[:, None, :] - v[None, :, :]
    vdotx = np.einsum("ija,ija->ij", vij, xij)
    mu = H * vdotx / (r ** 2 + 0.01 * H ** 2)
    pi_ij = np.where(mu < 0, -alpha * C0 * mu / (0.5 * (rho[:, None] + rho[None, :])), 0.0)
    P = p / rho ** 2
    factor = P[:, None] + P[None, :] + pi_ij
    acc = -np.einsum("j,ij,ija->ia", m, factor, grad)
    drho = np.einsum("j,ija,ija->i", m, vij, grad)
    diff = 2 * delta * H * C0 * (-F * r ** 2) / (r ** 2 + 0.01 * H ** 2)
    drho += np.einsum("ij,j,ij->i", diff, m / rho, rho[None, :] - rho[:, None])
    return acc, drho


def test_the_gather_rates_in_three_dimensions_equal_the_pairwise_sums():
    x, v, rho, p, m = _cloud()
    n = len(x)
    alpha, delta = 0.1, 0.1
    grid = CellGrid.covering(x.min(0) - 2 * H, x.max(0) + 2 * H, 2 * H, n)
    grid.build(x)
    constants = PairConstants(kid=KID, support2=4.0, symmetrize_max=False, uniform_h=True, alpha=alpha, beta=0.0,
                              nu=0.0, eps_xsph=0.0, diffusion=DIFFUSION_MOLTENI, delta_c0=delta * C0,
                              rho0_over_b=7.0 / C0 ** 2, rho0=RHO0, inv_gamma=1.0 / 7.0, wall_continuity=False)
    acc, drho = np.full((n, 3), np.nan), np.full(n, np.nan)
    compute_rates_gather(x, v, v, rho, p, np.full(n, C0), m, np.full(n, H), np.zeros(n, np.int8), grid, constants,
                         (0.0, 0.0, 0.0), NoRepulsion(), acc, drho, np.zeros((0, 3)), np.zeros(0))
    acc_ref, drho_ref = _reference(x, v, rho, p, m, alpha, delta)
    assert grid.dim == 3
    assert np.max(np.abs(acc - acc_ref)) <= 1e-9 * np.max(np.abs(acc_ref))
    assert np.max(np.abs(drho - drho_ref)) <= 1e-9 * np.max(np.abs(drho_ref))
    assert np.max(np.abs(acc_ref)) > 0 and np.max(np.abs(drho_ref)) > 0


def test_the_production_pair_loop_in_three_dimensions_equals_the_gather_form():
    """Each pair once, in coloured strips of first-axis slabs (neighbors.forward_slice in 3D):
    the same accelerations, density rates, XSPH corrections, μ_max and wall loads as the gather
    form, on a cloud with a floor of wall particles (1e-9 of each quantity's largest value)."""
    from sloshsph.physics.rates import compute_rates
    x, v, rho, p, m = _cloud(900, seed=5)
    n = len(x)
    kind = np.zeros(n, np.int8)
    kind[x[:, 2] < 0.012] = 1  # a floor
    v[kind == 1] = 0.0
    grid = CellGrid.covering(x.min(0) - 2 * H, x.max(0) + 2 * H, 2 * H, n)
    grid.build(x)
    constants = PairConstants(kid=KID, support2=4.0, symmetrize_max=False, uniform_h=True, alpha=0.05, beta=0.0,
                              nu=1e-4, eps_xsph=0.3, diffusion=DIFFUSION_MOLTENI, delta_c0=0.1 * C0,
                              rho0_over_b=7.0 / C0 ** 2, rho0=RHO0, inv_gamma=1.0 / 7.0, wall_continuity=False)
    out = []
    for fn in (compute_rates, compute_rates_gather):
        res = [np.full((n, 3), np.nan), np.full(n, np.nan), np.full((n, 3), np.nan), np.full(n, np.nan),
               np.full((n, 3), np.nan)]
        fn(x, v, v, rho, p, np.full(n, C0), m, np.full(n, H), kind, grid, constants, (0.0, 0.0, -9.81),
           NoRepulsion(), *res[:4], load=res[4])
        out.append(res)
    for a, b, label in zip(*out, ["acc", "drho", "xsph", "mu_max", "load"]):
        assert np.all(np.isfinite(a)), label
        assert np.max(np.abs(a - b)) <= 1e-9 * np.max(np.abs(b)), label
    assert np.max(np.abs(out[1][4][kind == 1])) > 0  # the floor carries a load
