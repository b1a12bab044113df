"""Wall-particle pressure extrapolated from the fluid (Adami, Hu & Adams 2012, eq. 27).

    p_w = [Σ_f p_f W_wf + (g − a_w)·Σ_f ρ_f x_wf W_wf] / Σ_f W_wf,   x_wf = x_w − x_f,

over the fluid neighbours ``f`` of each wall particle ``w`` (``a_w`` the wall's
acceleration); ``ρ_w`` follows from the inverse equation of state, down to p_w = −0.99·B.  With
``sph.wall_tension = false`` p_w ≥ 0 (a wall does not pull the fluid), as DualSPHysics keeps the
density of its dynamic boundary particles ≥ ρ0 and TrixiParticles.jl the pressure of its dummy
particles ≥ 0.  A wall particle with no
fluid neighbour gets p = 0, ρ = ρ0.  For a no-slip wall the viscous terms see the wall
particle moving at ``2·v_w − Σ_f v_f W_wf / Σ_f W_wf`` (Adami et al. 2012, eq. 22–23), so
that the velocity interpolated at the wall surface is the wall's own.

With repulsive walls this replaces the virtual particles' zero pressure of Liu & Liu (2003)
(``sph.wall_pressure = "zero"``): the fluid next to the wall then sees a complete pressure
field, which removes the over-pressure of the first fluid layers, while the Coulomb or
Lennard-Jones force still stops penetration.
"""

import math

from numba import njit, prange

from ..kernels import kernel_w_dw, pair_smoothing_length
from ..neighbors import block_slice, block_slices
from ..state import FLUID
from ..vectors import row, set_row, vadd, vdiv, vdot, vscale, vsub, vzero


@njit(cache=True, error_model="numpy", fastmath=True, parallel=True)
def extrapolate_wall_pressure(x, v, rho, p, h, kind, wall_acc, v_visc, no_slip, cell_of, fluid_start, fluid_order,
                              like, reach, kid, support, symmetrize_max, gravity, rho0, b, gamma, p_floor):
    """Set ``p``, ``rho`` and the viscous velocity ``v_visc`` of every wall particle from its
    fluid neighbours (in place); fluid particles get ``v_visc = v``.  The pressure is kept
    ≥ ``p_floor`` (−0.99·B with tension, the default, where the inverse equation of state still
    has a density; 0 where a wall never pulls, ``sph.wall_tension = false``).  ``cell_of``: the
    grid's cell of every particle; ``fluid_start``, ``fluid_order``: the binning of the fluid
    particles alone (:meth:`sloshsph.neighbors.CellGrid.of_kind`)."""
    n = x.shape[0]
    dim = len(like)
    support2 = support * support
    for i in prange(n):
        v_i = row(v, i, like)
        set_row(v_visc, i, v_i)
        if kind[i] == FLUID:
            continue
        x_i = row(x, i, like)
        sum_w = 0.0
        sum_pw = 0.0
        sum_v = vzero(like)
        sum_r = vzero(like)
        for part in range(block_slices(like, reach)):
            start, stop = block_slice(cell_of[i], part, like, fluid_start, reach)
            for k in range(start, stop):
                j = fluid_order[k]
                xij = vsub(x_i, row(x, j, like))
                r2 = vdot(xij, xij)
                hij = pair_smoothing_length(h[i], h[j], symmetrize_max)
                if r2 >= support2 * hij * hij:
                    continue
                w, _ = kernel_w_dw(kid, math.sqrt(r2), hij, dim)
                sum_w += w
                sum_pw += p[j] * w
                sum_r = vadd(sum_r, vscale(w, vscale(rho[j], xij)))
                sum_v = vadd(sum_v, vscale(w, row(v, j, like)))
        if sum_w > 0.0:
            g_rel = vsub(gravity, row(wall_acc, i, like))
            pw = sum_pw
            for d in range(dim):  # (Σp W + (g − a)_x Σρx W) + (g − a)_y Σρy W, in this order
                pw += g_rel[d] * sum_r[d]
            pw = pw / sum_w
            if pw < p_floor:
                pw = p_floor
            p[i] = pw
            rho[i] = rho0 * (1.0 + pw / b) ** (1.0 / gamma)
            if no_slip:
                set_row(v_visc, i, vsub(vscale(2.0, v_i), vdiv(sum_v, sum_w)))
        else:
            p[i] = 0.0
            rho[i] = rho0
