"""Wall-particle pressure extrapolated from the fluid (Adami, Hu & Adams 2012, eq. 27).

    p_w = [Σ_f p_f W_wf + (g − a_w)·Σ_f ρ_f x_wf W_wf] / Σ_f W_wf,   x_wf = x_w − x_f,

over the fluid neighbours ``f`` of each wall particle ``w`` (``a_w`` the wall's
acceleration); ``ρ_w`` follows from the inverse equation of state.  A wall particle with no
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
from ..neighbors import row_slice

FLUID = 0


@njit(cache=True, error_model="numpy", fastmath=True, parallel=True)
def extrapolate_wall_pressure(x, v, rho, p, h, kind, wall_acc, v_visc, no_slip, cell_of, cell_start, order, ncx,
                              ncy, reach, kid, support, symmetrize_max, gx, gy, rho0, b, gamma):
    """Set ``p``, ``rho`` and the viscous velocity ``v_visc`` of every wall particle from its
    fluid neighbours (in place); fluid particles get ``v_visc = v``."""
    n = x.shape[0]
    support2 = support * support
    for i in prange(n):
        v_visc[i, 0] = v[i, 0]
        v_visc[i, 1] = v[i, 1]
        if kind[i] == FLUID:
            continue
        sum_w = 0.0
        sum_vx = 0.0
        sum_vy = 0.0
        sum_pw = 0.0
        sum_rx = 0.0
        sum_ry = 0.0
        for row in range(2 * reach + 1):
            start, stop = row_slice(cell_of[i], row, ncx, ncy, cell_start, reach)
            for k in range(start, stop):
                j = order[k]
                if kind[j] != FLUID:
                    continue
                dx = x[i, 0] - x[j, 0]
                dy = x[i, 1] - x[j, 1]
                r2 = dx * dx + dy * dy
                hij = pair_smoothing_length(h[i], h[j], symmetrize_max)
                if r2 >= support2 * hij * hij:
                    continue
                w, _ = kernel_w_dw(kid, math.sqrt(r2), hij)
                sum_w += w
                sum_pw += p[j] * w
                sum_rx += rho[j] * dx * w
                sum_ry += rho[j] * dy * w
                sum_vx += v[j, 0] * w
                sum_vy += v[j, 1] * w
        if sum_w > 0.0:
            pw = (sum_pw + (gx - wall_acc[i, 0]) * sum_rx + (gy - wall_acc[i, 1]) * sum_ry) / sum_w
            if pw < -0.99 * b:
                pw = -0.99 * b
            p[i] = pw
            rho[i] = rho0 * (1.0 + pw / b) ** (1.0 / gamma)
            if no_slip:
                v_visc[i, 0] = 2.0 * v[i, 0] - sum_vx / sum_w
                v_visc[i, 1] = 2.0 * v[i, 1] - sum_vy / sum_w
        else:
            p[i] = 0.0
            rho[i] = rho0
