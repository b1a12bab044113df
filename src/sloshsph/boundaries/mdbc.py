"""Modified dynamic boundary conditions, mDBC (English et al. 2022, Comp. Part. Mech. 9:1–15;
DualSPHysics 5).

The wall particles sit where the dynamic ones do, but before every rate evaluation their
density is read from the fluid at each particle's ghost node, its mirror image across the wall
surface (:func:`sloshsph.geometry.ghost_offsets`), and carried back by the gradient there,
ρ_w = ρ_g + (x_w − x_g)·∇ρ_g, with ρ_g and ∇ρ_g from the first-order consistent interpolation
over the ghost's fluid neighbours (Liu & Liu 2006, Appl. Numer. Math. 56).  A near-singular
system falls back to the Shepard mean; ρ_w ≥ ρ0, so a wall never attracts.  Why (the dynamic
walls' gap), the system written out, and the thin-plate limit: the docs' "Walls and schemes"
page.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ..kernels import kernel_w_dw, pair_smoothing_length
from ..neighbors import block_slice, block_slices, cell_index
from ..state import FLUID
from ..vectors import matvec_row, row, vadd, vdot, vsub
from .treatment import WallTreatment

CHUNK = 64  # wall particles per parallel task (one scratch system each)
DET_MIN = 1.0e-3  # |det| of the h-scaled system below which the Shepard mean is used (English et al. 2022)


class ModifiedDynamic(WallTreatment):
    name = "mdbc"
    reference = "English et al. (2022)"
    ghost_nodes = True  # its particles carry ghost offsets (Particles.ghost); prepare takes the tank's rotation

    def has_pressure(self, sph) -> bool:
        return True

    def pressure_rule(self, sph) -> str:
        return "mirrored"

    def prepare(self, particles, wall_acc, v_visc, grid, kernel_id: int, support: float, symmetrize_max: bool,
                gravity: tuple, eos: tuple, no_slip: bool, sph, rotation=None) -> None:
        """The walls' density and pressure from their ghost nodes (module docstring);
        ``rotation``: the tank's rotation matrix (dim × dim), which turns the tank-frame ghost
        offsets into the laboratory's."""
        s = particles
        dim = s.dim
        rot = np.ascontiguousarray(np.eye(dim) if rotation is None else rotation, dtype=float).reshape(1, dim * dim)
        rho0, b, gamma = eos
        fluid_start, fluid_order = grid.of_kind(s.kind, FLUID)
        mirrored_wall_density(s.x, s.m, s.rho, s.p, s.h, s.kind, s.ghost, rot, fluid_start, fluid_order,
                              grid.counts, grid.reach,
                              grid.origin, 1.0 / grid.size, kernel_id, support, symmetrize_max, rho0, b, gamma,
                              DET_MIN)


TREATMENT = ModifiedDynamic()


@njit(cache=True, error_model="numpy", fastmath=True, parallel=True)
def mirrored_wall_density(x, m, rho, p, h, kind, ghost, rot, fluid_start, fluid_order, like, reach, origin,
                          inv_size, kid, support, symmetrize_max, rho0, b, gamma, det_min):
    """Set ``rho`` and ``p`` of every wall particle from the fluid at its ghost node
    x_g = x_w + R·``ghost`` (in place; module docstring).  ``rot``: R row by row, (1, dim²);
    ``fluid_start``, ``fluid_order``: the binning of the fluid particles alone
    (:meth:`sloshsph.neighbors.CellGrid.of_kind`)."""
    n = x.shape[0]
    dim = len(like)
    size = dim + 1
    support2 = support * support
    chunks = (n + CHUNK - 1) // CHUNK
    for chunk in prange(chunks):  # the system's scratch once per chunk, not per particle
        a = np.empty((size, size))
        rhs = np.empty(size)
        for i in range(chunk * CHUNK, min(n, (chunk + 1) * CHUNK)):
            if kind[i] != FLUID:
                _wall_density(i, x, m, rho, p, h, ghost, rot, fluid_start, fluid_order, like, reach, origin,
                              inv_size, kid, support2, symmetrize_max, rho0, b, gamma, det_min, a, rhs)


@njit(cache=True, error_model="numpy", fastmath=True)
def _wall_density(i, x, m, rho, p, h, ghost, rot, fluid_start, fluid_order, like, reach, origin, inv_size, kid,
                  support2, symmetrize_max, rho0, b, gamma, det_min, a, rhs):
    """:func:`mirrored_wall_density` for wall particle ``i``; ``a``, ``rhs``: scratch."""
    dim = len(like)
    size = dim + 1
    offset = matvec_row(rot, 0, 0, row(ghost, i, like))  # x_g − x_w, laboratory frame
    x_g = vadd(row(x, i, like), offset)
    inv_h = 1.0 / h[i]
    a[:] = 0.0
    rhs[:] = 0.0
    cell = cell_index(x_g, origin, inv_size, like)
    for part in range(block_slices(like, reach)):
        start, stop = block_slice(cell, part, like, fluid_start, reach)
        for k in range(start, stop):
            j = fluid_order[k]
            x_jg = vsub(row(x, j, like), x_g)
            r2 = vdot(x_jg, x_jg)
            hij = pair_smoothing_length(h[i], h[j], symmetrize_max)
            if r2 >= support2 * hij * hij:
                continue
            r = math.sqrt(r2)
            w, dw = kernel_w_dw(kid, r, hij, dim)
            vol = m[j] / rho[j]
            # ∇W at the ghost, times h: dW/dr·(x_g − x_j)/r·h
            g = -dw * h[i] / r if r > 0.0 else 0.0
            a[0, 0] += vol * w
            rhs[0] += m[j] * w
            for c in range(dim):
                a[0, c + 1] += vol * x_jg[c] * inv_h * w
                grad = g * x_jg[c]
                a[c + 1, 0] += vol * grad
                rhs[c + 1] += m[j] * grad
                for e in range(dim):
                    a[c + 1, e + 1] += vol * x_jg[e] * inv_h * grad
    if a[0, 0] <= 0.0:
        rho_w = rho0
    else:
        shepard = rhs[0] / a[0, 0]
        det = _solve(a, rhs, size)  # rhs ← (ρ_g, h∇ρ_g)
        rho_w = shepard
        if abs(det) >= det_min:
            rho_w = rhs[0]
            for c in range(dim):
                rho_w -= offset[c] * inv_h * rhs[c + 1]  # + (x_w − x_g)·∇ρ_g
    if rho_w < rho0:
        rho_w = rho0
    rho[i] = rho_w
    p[i] = b * ((rho_w / rho0) ** gamma - 1.0)


@njit(cache=True, error_model="numpy", fastmath=True)
def _solve(a, rhs, size):
    """Solve a·y = rhs in place (``rhs`` ← y) by Gaussian elimination with partial pivoting;
    returns det(a) (0 where singular, ``rhs`` then undefined)."""
    det = 1.0
    for c in range(size):
        pivot = c
        for r in range(c + 1, size):
            if abs(a[r, c]) > abs(a[pivot, c]):
                pivot = r
        if a[pivot, c] == 0.0:
            return 0.0
        if pivot != c:
            det = -det
            for e in range(size):
                a[c, e], a[pivot, e] = a[pivot, e], a[c, e]
            rhs[c], rhs[pivot] = rhs[pivot], rhs[c]
        det *= a[c, c]
        for r in range(c + 1, size):
            f = a[r, c] / a[c, c]
            for e in range(c, size):
                a[r, e] -= f * a[c, e]
            rhs[r] -= f * rhs[c]
    for c in range(size - 1, -1, -1):
        acc = rhs[c]
        for e in range(c + 1, size):
            acc -= a[c, e] * rhs[e]
        rhs[c] = acc / a[c, c]
    return det
