"""The renormalised density gradient of the δ-SPH diffusion of Antuono et al. (2010).

Antuono, Colagrossi, Marrone & Molteni (2010, Comput. Phys. Commun. 181:532-549) write the
diffusive term of δ-SPH as

    D_i = δ h c0 Σ_j ψ_ij (x_ji·∇_i W_ij)/|x_ji|² V_j,
    ψ_ij = 2(ρ_j − ρ_i) − (⟨∇ρ⟩^L_i + ⟨∇ρ⟩^L_j)·x_ji ,

where the gradient is the renormalised one (Randles & Libersky 1996)

    ⟨∇ρ⟩^L_i = L_i Σ_j (ρ_j − ρ_i) ∇_i W_ij V_j,  L_i = [Σ_j V_j ∇_i W_ij ⊗ x_ji]⁻¹ .

L_i makes the gradient exact for a linear field (also where the kernel is cut by the free
surface), so ψ_ij vanishes for a density that varies linearly — the hydrostatic one — and
the term diffuses only the high-order (noisy) part: the hydrostatic density is kept without
the correction of Fourtakas et al. (2019).  The sums run over the fluid neighbours (the
diffusion acts between fluid particles only).  Where the matrix is nearly singular (a
particle with few, aligned neighbours: thin jets, droplets) the gradient is set to zero, and
the pair falls back to Molteni & Colagrossi's (2009) 2(ρ_j − ρ_i) for that particle's half.

The neighbour traversal is the 2D grid's (:func:`sloshsph.neighbors.row_slice`).
"""

from __future__ import annotations

import math

from numba import njit, prange

from ..kernels import kernel_w_f_inv
from ..neighbors import row_slice
from ..state import FLUID
from ..vectors import row, set_row, vadd, vdot, vscale, vsub, vzero

MIN_DETERMINANT = 0.05  # |det A| below this (≈ 1 in a full support): the gradient is set to 0


@njit(cache=True, error_model="numpy", fastmath=True)
def _gradient(i, x, rho, vol, h, kind, cell_of, cell_start, order, like, reach, kid, support):
    """⟨∇ρ⟩^L_i of fluid particle ``i`` (2D), or zero where the matrix is nearly singular."""
    dim = len(like)
    x_i = row(x, i, like)
    rho_i = rho[i]
    a00 = 0.0
    a01 = 0.0
    a10 = 0.0
    a11 = 0.0
    s = vzero(like)
    for part in range(2 * reach + 1):
        start, stop = row_slice(cell_of[i], part, like[0], like[1], cell_start, reach)
        for kk in range(start, stop):
            j = order[kk]
            if j == i or kind[j] != FLUID:
                continue
            xij = vsub(x_i, row(x, j, like))
            r2 = vdot(xij, xij)
            hij = 0.5 * (h[i] + h[j])
            if r2 >= (support * hij) ** 2:
                continue
            _, f = kernel_w_f_inv(kid, math.sqrt(r2), 1.0 / hij, dim)
            g = vscale(vol[j] * f, xij)  # V_j ∇_i W_ij
            s = vadd(s, vscale(rho[j] - rho_i, g))
            # A = Σ V_j ∇_i W_ij ⊗ x_ji, x_ji = −x_ij
            a00 -= g[0] * xij[0]
            a01 -= g[0] * xij[1]
            a10 -= g[1] * xij[0]
            a11 -= g[1] * xij[1]
    det = a00 * a11 - a01 * a10
    if abs(det) < MIN_DETERMINANT:
        return vzero(like)
    # Σ V_j (ρ_j − ρ_i) ∇_i W = A·∇ρ for a linear field, so ∇ρ = A⁻¹·s
    inv = 1.0 / det
    return (inv * (a11 * s[0] - a01 * s[1]), inv * (-a10 * s[0] + a00 * s[1]))


@njit(cache=True, error_model="numpy", fastmath=True, parallel=True)
def _gradients(x, rho, m, h, kind, cell_of, cell_start, order, like, reach, kid, support, out):
    n = x.shape[0]
    vol = m / rho
    for i in prange(n):
        if kind[i] == FLUID:
            set_row(out, i, _gradient(i, x, rho, vol, h, kind, cell_of, cell_start, order, like, reach, kid,
                                      support))
        else:
            set_row(out, i, vzero(like))


def density_gradient(x, rho, m, h, kind, grid, kid, support, out) -> None:
    """The renormalised density gradient ⟨∇ρ⟩^L of every fluid particle [kg/m⁴] into ``out``
    (N, dim; zero for walls and where the renormalisation matrix is nearly singular)."""
    if x.shape[1] != 2:
        raise NotImplementedError("the renormalised density gradient is two-dimensional for now")
    _gradients(x, rho, m, h, kind, *grid.arrays(), kid, support, out)
