"""Particle shifting and free-surface detection (sloshsph.physics.shifting) on lattices.

A uniform lattice is a fixed point of shifting (∇C = 0 by symmetry: |δu| below 1e-9 of the
velocity scale, round-off); inside a liquid λ ≈ 1 (Marrone et al. 2010: measured 0.99-1.01
for the Wendland C2 kernel at h = 1.5 Δx) and on a flat free surface λ < 0.55; a flat surface
is not shifted along its normal; a displaced particle is shifted back towards its lattice
site (the shift regularises); no particle is shifted towards a wall."""

import numpy as np
import pytest

from sloshsph.kernels import KERNELS, kernel_values
from sloshsph.neighbors import CellGrid
from sloshsph.physics.shifting import SHIFT_DELTA_PLUS, SHIFT_LIND, add_shifting
from sloshsph.state import FLUID, WALL

DX = 0.01
H = 1.5 * DX
KID = KERNELS["wendland_c2"].kid
SUPPORT = KERNELS["wendland_c2"].support


def lattice(nx, ny, x0=0.0, y0=0.0):
    gx, gy = np.meshgrid(x0 + DX * (np.arange(nx) + 0.5), y0 + DX * (np.arange(ny) + 0.5), indexing="ij")
    return np.column_stack([gx.ravel(), gy.ravel()])


def shift(x, kind, v=None, law=SHIFT_DELTA_PLUS):
    n = len(x)
    v = np.zeros((n, 2)) + [1.0, 0.0] if v is None else v
    m, rho, h = np.full(n, 1000.0 * DX * DX), np.full(n, 1000.0), np.full(n, H)
    grid = CellGrid.covering(x.min(0) - 0.05, x.max(0) + 0.05, SUPPORT * H, n)
    grid.build(x)
    out, lam = np.zeros((n, 2)), np.zeros(n)
    add_shifting(x, v, m, rho, h, kind.astype(np.int8), grid, KID, SUPPORT, DX, law, 1.0, out, lam)
    return out, lam


@pytest.mark.parametrize("law", [SHIFT_LIND, SHIFT_DELTA_PLUS])
def test_a_uniform_lattice_is_not_shifted_and_its_surface_is_found(law):
    x = lattice(30, 30)
    out, lam = shift(x, np.full(len(x), FLUID), law=law)
    inner = np.all((x > 4 * DX) & (x < 26 * DX), axis=1)
    scale = 4 * H * 1.0  # |δu| ≈ 4·h·U_max·|∇C|, |∇C| ~ 1/h
    assert np.max(np.abs(out[inner])) < 1e-9 * scale / H
    assert np.all(np.abs(lam[inner] - 1.0) < 0.02)
    top = x[:, 1] > 29 * DX
    assert np.all(lam[top] < 0.55)  # the edge rows are free surface


def test_a_flat_free_surface_is_not_shifted_off():
    """A slab 60 × 12: the rows under its top are not moved across the surface."""
    x = lattice(60, 12)
    out, lam = shift(x, np.full(len(x), FLUID))
    middle = (x[:, 0] > 10 * DX) & (x[:, 0] < 50 * DX)
    assert np.max(np.abs(out[middle, 1])) < 1e-9  # no normal shift anywhere along the flat surface
    assert np.max(np.abs(out[middle, 0])) < 1e-9  # nor a tangential one (symmetry)


def test_a_displaced_particle_is_shifted_back_towards_its_site():
    x = lattice(30, 30)
    centre = int(np.argmin(np.sum((x - 15 * DX) ** 2, axis=1)))
    x[centre, 0] += 0.2 * DX
    out, _ = shift(x, np.full(len(x), FLUID))
    assert out[centre, 0] < 0.0 and abs(out[centre, 1]) < 1e-3 * abs(out[centre, 0])
    # iterated (positions only), the disorder decays: its nearest neighbour, 0.8 Δx away at the
    # start, is back at a lattice spacing (measured 0.997 Δx after 50 iterations)
    for _ in range(50):
        out, _ = shift(x, np.full(len(x), FLUID))
        x += 1e-3 * out
    d = np.sqrt(np.sum((x - x[centre]) ** 2, axis=1))
    d[centre] = np.inf
    assert d.min() > 0.98 * DX


def test_nothing_is_shifted_towards_a_wall():
    """Fluid over a sparse wall row (spacing 2Δx): the kernel deficiency below pulls ∇C upwards,
    so a plain shift would push the first rows into the wall; none moves down."""
    fluid = lattice(40, 10, y0=DX)
    wall = np.column_stack([DX * np.arange(0, 40, 2) + 0.5 * DX, np.full(20, 0.5 * DX)])
    x = np.vstack([fluid, wall])
    kind = np.r_[np.full(len(fluid), FLUID), np.full(len(wall), WALL)]
    out, lam = shift(x, kind)
    bottom = (kind == FLUID) & (x[:, 1] < 4 * DX)
    assert np.all(out[bottom, 1] >= -1e-12)
    middle = bottom & (x[:, 0] > 5 * DX) & (x[:, 0] < 35 * DX)  # away from the open sides
    assert np.all(lam[middle] > 0.55)  # beside a wall is not a free surface
    assert np.any(out[middle, 1] == 0.0)  # the downward push was there, and removed
    # that push, independently: ∇C_y = Σ V_j ∂W/∂y_i > 0 on the first row (the sparse wall below),
    # so −D∇C would move it down — the shift it gets instead has no downward part
    first = np.nonzero(middle & (x[:, 1] < 2 * DX))[0]
    for i in first:
        d = x[i] - x
        r = np.sqrt((d ** 2).sum(axis=1))
        near = (r > 0) & (r < SUPPORT * H)
        _, dw = kernel_values(KID, r[near], H)
        grad_y = np.sum(DX * DX * dw * d[near, 1] / r[near])  # V_j = m/ρ = Δx²
        assert grad_y > 0.0 and out[i, 1] >= -1e-12


def test_shifting_changes_the_drift_only():
    """Through the engine (a dam break 0.1 s in, the column's corner running): the rates
    dv/dt and dρ/dt are bitwise the same with shifting on and off — shifting moves particles
    and changes neither velocities nor densities, so mass and momentum evolve as without it —
    a step shifts a particle by a small fraction of the spacing, and surface particles
    (λ < 0.55) get none."""
    import sloshsph as ss
    from sloshsph.setup import resolve_case

    case = resolve_case("dam-break-koshizuka", ["output.snapshots=false", "output.plots=false",
                                                "sph.shifting.type='delta_plus'"], dx=0.02, end_time=0.1)
    res = ss.run(case, progress=False)
    e = res.engine
    e.evaluate()  # once first: the run's last state carries the walls' rule of its step's start
    e.evaluate()
    pid = e.particles.pid.copy()
    acc, drho, shift = e.rates_now.acc.copy(), e.rates_now.drho.copy(), e.rates_now.dx_xsph.copy()
    lam = e.surface_lambda.copy()
    e._shifting = 0
    e.evaluate()
    assert np.array_equal(pid, e.particles.pid)  # no re-sort in between
    assert np.array_equal(acc, e.rates_now.acc) and np.array_equal(drho, e.rates_now.drho)
    s = e.particles
    fluid = s.kind == FLUID
    size = np.sqrt((shift[fluid] ** 2).sum(axis=1))
    # a small move per step: below 1 % of the spacing (measured 0.2 %)
    assert 0.0 < size.max() * e.time_step() < 0.01 * case.particles.dx
    assert np.all(size[lam[fluid] < 0.55] == 0.0) and np.any(lam[fluid] < 0.55)
    assert res.summary["leaked_particles"] == 0


def test_the_3d_surface_eigenvalue_is_the_smallest_of_the_symmetrised_matrix():
    """λ in 3D (Marrone et al. 2010 with the 3×3 L_i): the closed form against NumPy's
    symmetric eigensolver on random matrices, symmetrised as L_i is, to 1e-7 of the largest
    entry: the arccosine loses digits where two eigenvalues nearly meet (its argument near ±1:
    an error ~sqrt(ε) there, measured 1.0e-9), far below the 0.55 and 0.9 thresholds' needs."""
    from sloshsph.physics.shifting import _min_eigenvalue_3

    rng = np.random.default_rng(7)
    for _ in range(200):
        a = rng.normal(size=(3, 3))
        if rng.random() < 0.2:
            a = np.diag(rng.normal(size=3))  # the degenerate branches: diagonal, repeated
            a[1, 1] = a[0, 0]
        expected = np.linalg.eigvalsh(0.5 * (a + a.T))[0]
        assert _min_eigenvalue_3(*a.ravel()) == pytest.approx(expected, abs=1e-7 * max(1.0, np.abs(a).max()))


@pytest.mark.parametrize("law", [SHIFT_LIND, SHIFT_DELTA_PLUS])
def test_a_uniform_3d_lattice_is_not_shifted_and_its_surface_is_found(law):
    """The 2D lattice check in 3D: a 14³ block is a fixed point (round-off), λ ≈ 1 inside
    (within 0.02, as in 2D) and λ < 0.55 on its top face."""
    g = DX * (np.arange(14) + 0.5)
    x = np.column_stack([a.ravel() for a in np.meshgrid(g, g, g, indexing="ij")])
    n = len(x)
    v = np.zeros((n, 3)) + [1.0, 0.0, 0.0]
    m, rho, h = np.full(n, 1000.0 * DX ** 3), np.full(n, 1000.0), np.full(n, H)
    grid = CellGrid.covering(x.min(0) - 0.05, x.max(0) + 0.05, SUPPORT * H, n)
    grid.build(x)
    out, lam = np.zeros((n, 3)), np.zeros(n)
    add_shifting(x, v, m, rho, h, np.full(n, FLUID, np.int8), grid, KID, SUPPORT, DX, law, 1.0, out, lam)
    inner = np.all((x > 4 * DX) & (x < 10 * DX), axis=1)
    assert np.max(np.abs(out[inner])) < 1e-9 * 4 * H / H
    assert np.all(np.abs(lam[inner] - 1.0) < 0.02), (lam[inner].min(), lam[inner].max())
    top = (x[:, 2] > 13 * DX) & np.all((x[:, :2] > 4 * DX) & (x[:, :2] < 10 * DX), axis=1)
    assert np.all(lam[top] < 0.55), lam[top].max()
