"""Renormalisation: the density gradient of Antuono et al.'s (2010) δ-SPH diffusion and the
kernel-gradient correction of Bonet & Lok (1999).

* ⟨∇ρ⟩^L_i = L_i Σ_j (ρ_j − ρ_i) ∇_i W_ij V_j with L_i = [Σ_j V_j ∇_i W_ij ⊗ x_ji]⁻¹
  (Randles & Libersky 1996) over the fluid neighbours: exact for a linear density, so the
  δ-SPH term ψ_ij = 2(ρ_j − ρ_i) − (⟨∇ρ⟩^L_i + ⟨∇ρ⟩^L_j)·x_ji keeps the hydrostatic density
  (Antuono et al. 2010, Comput. Phys. Commun. 181:532-549); a near-singular L gives a zero
  gradient, i.e. Molteni & Colagrossi's (2009) term for that particle;
* L_i over all neighbours, walls included, corrects the pressure term's kernel gradient
  (Bonet & Lok 1999, Comput. Methods Appl. Mech. Engrg. 180:97-115).

The corrections array is (N, 12) in any dimension: ⟨∇ρ⟩^L (3 columns) and L_i row by row (9)
(:func:`width`); 3×3 matrices are inverted by their cofactors (:func:`_particle_3d`).  The
formulas written out: the docs' "Walls and schemes" page.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ..kernels import kernel_w_f_inv, pair_smoothing_length
from ..neighbors import block_slice, block_slices
from ..state import FLUID
from ..vectors import row, vadd, vdot, vscale, vsub, vzero

MIN_DETERMINANT = 0.05  # |det A| below this (≈ 1 in a full support): no correction there
# 3D: the same bar on the eigenvalues' geometric mean |det A|^(1/d) (√0.05 = 0.22).  Measured on
# a cubic lattice (Wendland, h = 1.5 dx): det A = 0.19–0.28 on a face, 0.058–0.071 along an edge
# and 0.017 at a corner (geometric mean 0.26: corrected, as a 2D corner's 0.124, mean 0.35, is)
MIN_DETERMINANT_3D = MIN_DETERMINANT ** 1.5
GRADIENT, MATRIX = 0, 2  # columns of the corrections array: ⟨∇ρ⟩^L (2), then L_i row by row (4)
WIDTH = 6


def width(dim: int) -> int:
    """Columns of the corrections array in ``dim`` dimensions: the gradient's d, then L_i's d²."""
    return dim + dim * dim


@njit(cache=True, error_model="numpy", fastmath=True)
def _particle(i, x, rho, vol, h, kind, cell_of, cell_start, order, like, reach, kid, support, symmetrize_max):
    """(⟨∇ρ⟩^L_i over the fluid neighbours, the inverse of A_i over all neighbours as its four
    entries) of fluid particle ``i`` (2D); zero gradient and the identity where the matrix
    concerned is nearly singular."""
    dim = len(like)
    x_i = row(x, i, like)
    rho_i = rho[i]
    f00 = 0.0  # A over the fluid neighbours (the density gradient's)
    f01 = 0.0
    f10 = 0.0
    f11 = 0.0
    w00 = 0.0  # the walls' part of A (the kernel-gradient correction's A is fluid + walls)
    w01 = 0.0
    w10 = 0.0
    w11 = 0.0
    s = vzero(like)
    for part in range(block_slices(like, reach)):
        start, stop = block_slice(cell_of[i], part, like, cell_start, reach)
        for kk in range(start, stop):
            j = order[kk]
            if j == i:
                continue
            xij = vsub(x_i, row(x, j, like))
            r2 = vdot(xij, xij)
            hij = pair_smoothing_length(h[i], h[j], symmetrize_max)  # as the pair terms
            if r2 >= (support * hij) ** 2:
                continue
            _, f = kernel_w_f_inv(kid, math.sqrt(r2), 1.0 / hij, dim)
            g = vscale(vol[j] * f, xij)  # V_j ∇_i W_ij
            # A = Σ V_j ∇_i W_ij ⊗ x_ji, x_ji = −x_ij
            if kind[j] == FLUID:
                s = vadd(s, vscale(rho[j] - rho_i, g))
                f00 -= g[0] * xij[0]
                f01 -= g[0] * xij[1]
                f10 -= g[1] * xij[0]
                f11 -= g[1] * xij[1]
            else:
                w00 -= g[0] * xij[0]
                w01 -= g[0] * xij[1]
                w10 -= g[1] * xij[0]
                w11 -= g[1] * xij[1]
    grad = vzero(like)
    det = f00 * f11 - f01 * f10
    if abs(det) >= MIN_DETERMINANT:
        # Σ V_j (ρ_j − ρ_i) ∇_i W = A·∇ρ for a linear field, so ∇ρ = A⁻¹·s
        inv = 1.0 / det
        grad = (inv * (f11 * s[0] - f01 * s[1]), inv * (-f10 * s[0] + f00 * s[1]))
    a00 = f00 + w00
    a01 = f01 + w01
    a10 = f10 + w10
    a11 = f11 + w11
    det = a00 * a11 - a01 * a10
    if abs(det) < MIN_DETERMINANT:
        return grad, 1.0, 0.0, 0.0, 1.0
    inv = 1.0 / det
    return grad, inv * a11, -inv * a01, -inv * a10, inv * a00


@njit(cache=True, error_model="numpy", fastmath=True, parallel=True)
def _corrections(x, rho, m, h, kind, cell_of, cell_start, order, like, reach, kid, support, symmetrize_max, out):
    n = x.shape[0]
    vol = m / rho
    for i in prange(n):
        if kind[i] != FLUID:
            out[i, 0] = 0.0
            out[i, 1] = 0.0
            out[i, 2] = 1.0
            out[i, 3] = 0.0
            out[i, 4] = 0.0
            out[i, 5] = 1.0
            continue
        result = _particle(i, x, rho, vol, h, kind, cell_of, cell_start, order, like, reach, kid, support,
                           symmetrize_max)
        out[i, 0] = result[0][0]
        out[i, 1] = result[0][1]
        out[i, 2] = result[1]
        out[i, 3] = result[2]
        out[i, 4] = result[3]
        out[i, 5] = result[4]


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def _inverse_3(a):
    """(det a, the inverse of the 3×3 matrix ``a`` by its cofactors: inv[c, r] = C_rc/det)."""
    inv = np.empty((3, 3))
    for r in range(3):
        r1 = (r + 1) % 3
        r2 = (r + 2) % 3
        for c in range(3):
            c1 = (c + 1) % 3
            c2 = (c + 2) % 3
            inv[c, r] = a[r1, c1] * a[r2, c2] - a[r1, c2] * a[r2, c1]
    det = a[0, 0] * inv[0, 0] + a[0, 1] * inv[1, 0] + a[0, 2] * inv[2, 0]
    if det != 0.0:
        for r in range(3):
            for c in range(3):
                inv[r, c] /= det
    return det, inv


@njit(cache=True, error_model="numpy", fastmath=True)
def _particle_3d(i, x, rho, vol, h, kind, cell_of, cell_start, order, like, reach, kid, support, symmetrize_max,
                 out):
    """:func:`_particle` in 3D, written into ``out[i]`` (12 columns): the fluid neighbours'
    A_f and density sum, the walls' part of A, the 3×3 inverses where |det| allows."""
    x_i = row(x, i, like)
    rho_i = rho[i]
    fa = np.zeros((3, 3))  # A over the fluid neighbours
    wa = np.zeros((3, 3))  # the walls' part
    s = np.zeros(3)
    for part in range(block_slices(like, reach)):
        start, stop = block_slice(cell_of[i], part, like, cell_start, reach)
        for kk in range(start, stop):
            j = order[kk]
            if j == i:
                continue
            xij = vsub(x_i, row(x, j, like))
            r2 = vdot(xij, xij)
            hij = pair_smoothing_length(h[i], h[j], symmetrize_max)
            if r2 >= (support * hij) ** 2:
                continue
            _, f = kernel_w_f_inv(kid, math.sqrt(r2), 1.0 / hij, 3)
            g = vscale(vol[j] * f, xij)  # V_j ∇_i W_ij
            target = fa if kind[j] == FLUID else wa
            if kind[j] == FLUID:
                for a in range(3):
                    s[a] += (rho[j] - rho_i) * g[a]
            for a in range(3):  # A = Σ V_j ∇_i W_ij ⊗ x_ji, x_ji = −x_ij
                for b in range(3):
                    target[a, b] -= g[a] * xij[b]
    det, inv = _inverse_3(fa)
    for a in range(3):
        out[i, a] = 0.0
        if abs(det) >= MIN_DETERMINANT_3D:
            out[i, a] = inv[a, 0] * s[0] + inv[a, 1] * s[1] + inv[a, 2] * s[2]
    det, inv = _inverse_3(fa + wa)
    for a in range(3):
        for b in range(3):
            out[i, 3 + 3 * a + b] = inv[a, b] if abs(det) >= MIN_DETERMINANT_3D else (1.0 if a == b else 0.0)


@njit(cache=True, error_model="numpy", fastmath=True, parallel=True)
def _corrections_3d(x, rho, m, h, kind, cell_of, cell_start, order, like, reach, kid, support, symmetrize_max, out):
    n = x.shape[0]
    vol = m / rho
    for i in prange(n):
        if kind[i] != FLUID:
            for c in range(12):
                out[i, c] = 0.0
            out[i, 3] = 1.0
            out[i, 7] = 1.0
            out[i, 11] = 1.0
            continue
        _particle_3d(i, x, rho, vol, h, kind, cell_of, cell_start, order, like, reach, kid, support,
                     symmetrize_max, out)


def corrections(x, rho, m, h, kind, grid, kid, support, out, symmetrize_max=False) -> None:
    """Per particle, into ``out`` (N, :func:`width`: 6 in 2D, 12 in 3D): the renormalised
    density gradient ⟨∇ρ⟩^L [kg/m⁴] (the first d columns; zero for walls and where A is nearly
    singular) and the kernel-gradient correction matrix L = A⁻¹ of Bonet & Lok (1999) row by row
    (the next d²; the identity for walls and where A is nearly singular).  Pairs use the pair
    terms' smoothing length (``symmetrize_max``: max(h_i, h_j), else the mean)."""
    dim = x.shape[1]
    if out.shape[1] != width(dim):
        raise ValueError(f"corrections: {dim}D needs {width(dim)} columns, not {out.shape[1]}")
    fill = _corrections if dim == 2 else _corrections_3d
    fill(x, rho, m, h, kind, *grid.arrays(), kid, support, symmetrize_max, out)
