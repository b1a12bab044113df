"""Kernel normalisation, first moments and derivative (FORMULAS.md; Monaghan 2005 §2)."""

import numpy as np
import pytest

from sloshsph.kernels import KERNELS, kernel_values


def lattice(dx, n=15):
    g = (np.arange(-n, n + 1)) * dx
    xx, yy = np.meshgrid(g, g)
    return np.column_stack([xx.ravel(), yy.ravel()])


# the thesis' h = 1.2Δx for the cubic spline and Gaussian; Wendland C2 is used from 1.4Δx
# (default 1.5Δx): at 1.3Δx its gradient moment is 0.974, at 1.2Δx its sum 1.018 (quadrature error)
CASES = [("cubic_spline", 1.2), ("cubic_spline", 1.5), ("gaussian", 1.2), ("gaussian", 1.5),
         ("wendland_c2", 1.4), ("wendland_c2", 1.5)]


def test_every_kernel_is_checked():
    assert {name for name, _ in CASES} == set(KERNELS)


@pytest.mark.parametrize("name,h_factor", CASES)
def test_partition_of_unity_and_first_moment_on_lattice(name, h_factor):
    """Σ V_j W_ij = 1 and Σ V_j x_ji ⊗ ∇W_ij = I to 1 % on a regular lattice (FORMULAS.md:
    the cubic spline at h = 1.2Δx gives 0.9998 and 0.991)."""
    kernel = KERNELS[name]
    dx = 0.01
    h = h_factor * dx
    pts = lattice(dx)
    r = np.hypot(pts[:, 0], pts[:, 1])
    w, dw = kernel_values(kernel.kid, r, h)
    vol = dx * dx
    assert abs(np.sum(vol * w) - 1.0) < 0.01
    safe = np.where(r > 0, r, 1.0)
    grad = (dw / safe)[:, None] * (-pts)  # ∇_i W_ij with x_ij = x_i − x_j = −x_j (i at origin)
    moment = np.einsum("k,ka,kb->ab", np.full(len(r), vol), pts, grad)  # x_ji = x_j
    assert np.allclose(moment, np.eye(2), atol=0.01)


@pytest.mark.parametrize("name", list(KERNELS))
def test_derivative_matches_finite_difference(name):
    kernel = KERNELS[name]
    h = 0.013
    r = np.linspace(0.001, kernel.support * h * 0.999, 200)
    eps = 1e-7
    w_plus, _ = kernel_values(kernel.kid, r + eps, h)
    w_minus, _ = kernel_values(kernel.kid, r - eps, h)
    _, dw = kernel_values(kernel.kid, r, h)
    fd = (w_plus - w_minus) / (2 * eps)
    assert np.allclose(dw, fd, rtol=1e-4, atol=1e-6 * np.abs(dw).max())
    assert np.all(dw <= 0.0)


@pytest.mark.parametrize("name", list(KERNELS))
def test_compact_support(name):
    kernel = KERNELS[name]
    h = 0.02
    w, dw = kernel_values(kernel.kid, np.array([kernel.support * h, kernel.support * h * 1.5]), h)
    assert np.all(w == 0.0) and np.all(dw == 0.0)


def lattice_3d(dx, n=7):
    g = (np.arange(-n, n + 1)) * dx
    xx, yy, zz = np.meshgrid(g, g, g)
    return np.column_stack([xx.ravel(), yy.ravel(), zz.ravel()])


@pytest.mark.parametrize("name,h_factor", CASES)
def test_partition_of_unity_and_first_moment_on_a_3d_lattice(name, h_factor):
    """The 3D normalisations (issue 21): Σ V_j W_ij = 1 and Σ V_j x_ji ⊗ ∇W_ij = I on a cubic
    lattice, to 1 % as in 2D — 2 % for the cubic spline's gradient moment, whose lattice
    quadrature is coarser in 3D (measured 0.982 at h = 1.2Δx, 1.010 at 1.5Δx; its exact
    normalisation is checked by quadrature below)."""
    kernel = KERNELS[name]
    dx = 0.01
    h = h_factor * dx
    pts = lattice_3d(dx)
    r = np.linalg.norm(pts, axis=1)
    w, dw = kernel_values(kernel.kid, r, h, dim=3)
    vol = dx ** 3
    assert abs(np.sum(vol * w) - 1.0) < 0.01
    safe = np.where(r > 0, r, 1.0)
    grad = (dw / safe)[:, None] * (-pts)
    moment = np.einsum("k,ka,kb->ab", np.full(len(r), vol), pts, grad)
    assert np.allclose(moment, np.eye(3), atol=0.02 if name == "cubic_spline" else 0.01)


@pytest.mark.parametrize("name", list(KERNELS))
def test_3d_normalisation_integrates_to_one(name):
    """∫ W dV = 4π ∫ W(r) r² dr = 1 in 3D by quadrature (1e-6), independent of any lattice; the
    Gaussian, cut at 3h, misses its tail beyond q = 3: erfc(3) + (6/√π)·e⁻⁹ = 4.4·10⁻⁴."""
    from math import erfc, exp, pi, sqrt

    from scipy.integrate import quad
    kernel = KERNELS[name]
    h = 0.02
    value, _ = quad(lambda r: 4 * np.pi * r * r * kernel_values(kernel.kid, np.array([r]), h, dim=3)[0][0], 0,
                    kernel.support * h, limit=200)
    expected = 1.0 - (erfc(3.0) + 6.0 / sqrt(pi) * exp(-9.0)) if name == "gaussian" else 1.0
    assert abs(value - expected) < 1e-6
