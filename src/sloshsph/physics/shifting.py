"""Particle shifting with a free-surface treatment, and free-surface detection.

Shifting moves each fluid particle a little away from where its neighbours crowd, so the
distribution stays regular (no clumping, voids or tensile instability); it is a shifting
velocity δu_i in the position update only, beside XSPH.  Its direction is the concentration
gradient ∇C_i = Σ_j V_j [1 + R (W_ij / W(Δx))^n] ∇_i W_ij (Lind et al. 2012; anti-clumping
weight of Monaghan 2000):

* ``"lind"`` — δu_i = −A h |u_i| ∇C_i, R = 0 (Lind et al. 2012; Skillen et al. 2013);
* ``"delta_plus"`` — δu_i = −4 h U_max ∇C_i, R = 0.2, n = 4 (δ+-SPH, Sun et al. 2017).

The free surface is found by the smallest eigenvalue λ_i of Σ_j V_j (x_j − x_i) ⊗ ∇_i W_ij
(Marrone et al. 2010): λ < 0.55 is not shifted, 0.55 ≤ λ < 0.9 is shifted tangentially only
(Sun et al. 2017's thresholds).  No particle is shifted towards a wall (this project's
safeguard).  Full statement and references: the docs' "Walls and schemes" page.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ..kernels import kernel_w_dw, kernel_w_f_inv
from ..neighbors import block_slice, block_slices
from ..state import FLUID
from ..vectors import add_row, row, vadd, vdot, vscale, vsub, vzero

SHIFT_NONE, SHIFT_LIND, SHIFT_DELTA_PLUS = 0, 1, 2
SHIFTING = {"none": SHIFT_NONE, "lind": SHIFT_LIND, "delta_plus": SHIFT_DELTA_PLUS}
SURFACE, NEAR_SURFACE = 0.55, 0.9  # λ thresholds (Sun et al. 2017)
ANTI_CLUMP_R, ANTI_CLUMP_N = 0.2, 4


@njit(cache=True, inline="always")
def _min_eigenvalue(a, b, c, d):
    """Smallest eigenvalue of the symmetrised 2×2 matrix [[a, b], [c, d]]."""
    off = 0.5 * (b + c)
    mean = 0.5 * (a + d)
    half = 0.5 * (a - d)
    return mean - math.sqrt(half * half + off * off)


@njit(cache=True, inline="always")
def _min_eigenvalue_3(a00, a01, a02, a10, a11, a12, a20, a21, a22):
    """Smallest eigenvalue of the symmetrised 3×3 matrix [[a00, a01, a02], …]: the closed form of
    a real symmetric matrix's eigenvalues, A = q·I + p·B with det(B)/2 = cos 3φ (Smith 1961,
    Commun. ACM 4:168)."""
    b01, b02, b12 = 0.5 * (a01 + a10), 0.5 * (a02 + a20), 0.5 * (a12 + a21)
    q = (a00 + a11 + a22) / 3.0
    off = b01 * b01 + b02 * b02 + b12 * b12
    c00, c11, c22 = a00 - q, a11 - q, a22 - q
    p2 = (c00 * c00 + c11 * c11 + c22 * c22 + 2.0 * off) / 6.0
    if p2 <= 0.0:
        return q
    p = math.sqrt(p2)
    det = (c00 * (c11 * c22 - b12 * b12) - b01 * (b01 * c22 - b12 * b02) + b02 * (b01 * b12 - c11 * b02))
    half = 0.5 * det / (p2 * p)
    half = min(1.0, max(-1.0, half))
    phi = math.acos(half) / 3.0
    return q + 2.0 * p * math.cos(phi + 2.0 * math.pi / 3.0)


@njit(cache=True, error_model="numpy", fastmath=True)
def _particle(i, x, vol, h, kind, cell_of, cell_start, order, like, reach, kid, support, inv_w_dx, uniform):
    """(∇C_i with the anti-clumping weight, the plain ∇C_i, the wall direction n_w, λ_i) of
    fluid particle ``i`` (``uniform``: one h for all, no division per pair)."""
    dim = len(like)
    inv_h0 = 1.0 / h[i]
    reach2 = (support * h[i]) ** 2
    x_i = row(x, i, like)
    h_i = h[i]
    grad_w = vzero(like)
    grad = vzero(like)
    wall = vzero(like)
    l00 = 0.0
    l01 = 0.0
    l10 = 0.0
    l11 = 0.0
    l02 = l12 = l20 = l21 = l22 = 0.0  # 3D only
    for part in range(block_slices(like, reach)):
        start, stop = block_slice(cell_of[i], part, like, cell_start, reach)
        for k in range(start, stop):
            j = order[k]
            xij = vsub(x_i, row(x, j, like))
            r2 = vdot(xij, xij)
            if uniform:
                if r2 >= reach2 or j == i:
                    continue
                inv_hij = inv_h0
            else:
                hij = 0.5 * (h_i + h[j])
                reach_ij = support * hij
                if r2 >= reach_ij * reach_ij or j == i:
                    continue
                inv_hij = 1.0 / hij
            r = math.sqrt(r2)
            w, f = kernel_w_f_inv(kid, r, inv_hij, dim)
            g = vscale(vol[j] * f, xij)  # V_j ∇_i W_ij, ∇_i W_ij = F·x_ij
            ratio = w * inv_w_dx
            ratio2 = ratio * ratio
            grad = vadd(grad, g)
            grad_w = vadd(grad_w, vscale(1.0 + ANTI_CLUMP_R * ratio2 * ratio2, g))
            if kind[j] != FLUID:
                wall = vadd(wall, g)
            # L_i = Σ V_j (x_j − x_i) ⊗ ∇_i W_ij = −Σ x_ij ⊗ g
            l00 -= xij[0] * g[0]
            l01 -= xij[0] * g[1]
            l10 -= xij[1] * g[0]
            l11 -= xij[1] * g[1]
            if dim == 3:
                l02 -= xij[0] * g[2]
                l12 -= xij[1] * g[2]
                l20 -= xij[2] * g[0]
                l21 -= xij[2] * g[1]
                l22 -= xij[2] * g[2]
    if dim == 3:
        return grad_w, grad, wall, _min_eigenvalue_3(l00, l01, l02, l10, l11, l12, l20, l21, l22)
    return grad_w, grad, wall, _min_eigenvalue(l00, l01, l10, l11)


@njit(cache=True, error_model="numpy", fastmath=True, parallel=True)
def _shift(x, v, vol, h, kind, cell_of, cell_start, order, like, reach, kid, support, inv_w_dx, law, coefficient,
           u_max, out, lam, uniform):
    n = x.shape[0]
    for i in prange(n):
        if kind[i] != FLUID:
            lam[i] = 1.0
            continue
        grad_w, grad, wall, lam_i = _particle(i, x, vol, h, kind, cell_of, cell_start, order, like, reach, kid,
                                              support, inv_w_dx, uniform)
        lam[i] = lam_i
        if lam_i < SURFACE:
            continue  # a surface particle stays where it is
        if law == SHIFT_LIND:
            speed = math.sqrt(vdot(row(v, i, like), row(v, i, like)))
            du = vscale(-coefficient * h[i] * speed, grad)
        else:
            du = vscale(-coefficient * 4.0 * h[i] * u_max, grad_w)
        if lam_i < NEAR_SURFACE:  # keep the tangential part only
            norm = math.sqrt(vdot(grad, grad))
            if norm > 0.0:
                nrm = vscale(-1.0 / norm, grad)
                du = vsub(du, vscale(vdot(du, nrm), nrm))
        wn = math.sqrt(vdot(wall, wall))
        if wn > 0.0:  # never towards a wall
            nw = vscale(1.0 / wn, wall)
            towards = vdot(du, nw)
            if towards > 0.0:
                du = vsub(du, vscale(towards, nw))
        add_row(out, i, du)  # beside the XSPH correction already there


@njit(cache=True, error_model="numpy", fastmath=True, parallel=True)
def _prepare(v, m, rho, kind, vol):
    """V_j = m_j/ρ_j of every particle into ``vol``; the largest fluid speed."""
    n = v.shape[0]
    u2 = 0.0
    for i in prange(n):
        vol[i] = m[i] / rho[i]
    for i in range(n):
        if kind[i] == FLUID:
            s = v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1]
            if v.shape[1] == 3:
                s += v[i, 2] * v[i, 2]
            if s > u2:
                u2 = s
    return math.sqrt(u2)


def add_shifting(x, v, m, rho, h, kind, grid, kid, support, dx, law, coefficient, out, lam, vol=None):
    """Add the shifting velocity [m/s] of every fluid particle to ``out`` (N, dim), the
    position-only correction the integrators drift with; write λ_i into ``lam`` (N,).
    ``vol`` (N,): work space for the particles' volumes."""
    if vol is None or vol.shape[0] != x.shape[0]:
        vol = np.empty(x.shape[0])
    u_max = _prepare(v, m, rho, kind, vol)
    w_dx, _ = kernel_w_dw(kid, dx, float(np.max(h)), x.shape[1])
    uniform = bool(h.min() == h.max())
    _shift(x, v, vol, h, kind, *grid.arrays(), kid, support, 1.0 / w_dx, law, coefficient, u_max, out, lam, uniform)
