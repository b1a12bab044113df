"""The fused pair loop: every rate of every particle in one pass over its neighbours.

For each destination particle ``i`` (in parallel, writing only ``out[i]``) the loop visits
the source particles ``j`` of the 3 × 3 block of cells around it and adds, per pair, the
terms documented in :mod:`sloshsph.physics.momentum`, :mod:`sloshsph.physics.continuity`
and the wall modules:

    dρ_i/dt = Σ_j m_j v_ij·∇_i W_ij  [+ δ-SPH diffusion, fluid pairs]
    dv_i/dt = −Σ_j m_j (p_i/ρ_i² + p_j/ρ_j² + Π_ij) ∇_i W_ij
              + Σ_j m_j 4ν (x_ij·∇_i W_ij)/((ρ_i+ρ_j)(r²+η²)) v_ij + g  [+ wall repulsion]
    δx_i    = −ε Σ_j (m_j/ρ̄_ij) v_ij W_ij                     (XSPH velocity correction)

Wall particles are ordinary neighbours (with the wall velocity and their own pressure).  With
dynamic walls they also get dρ/dt from their fluid neighbours; with repulsive walls (Coulomb,
Lennard-Jones) fluid–wall pairs closer than r0 add the repulsion; generalized (Adami) walls
add nothing — their extrapolated pressure alone holds the fluid.
The pair smoothing length is the mean or the maximum of h_i and h_j.
"""

from __future__ import annotations

import math

import numpy as np
from numba import get_num_threads, njit, prange

from ..boundaries.dynamic import MODE as DYNAMIC
from ..boundaries.repulsion import repulsion_factor
from ..kernels import kernel_w_dw, kernel_w_dw_inv, kernel_w_f_inv, pair_smoothing_length
from ..neighbors import row_slice
from .continuity import continuity_term, density_diffusion_term, hydrostatic_density_difference
from .momentum import artificial_viscosity, laminar_viscosity, pressure_over_rho2, pressure_term, xsph_term

FLUID = 0
DIFFUSION_NONE, DIFFUSION_MOLTENI, DIFFUSION_FOURTAKAS = 0, 1, 2


@njit(cache=True, error_model="numpy", fastmath=True, parallel=True)
def compute_rates_gather(x, v, v_visc, rho, p, c, m, h, kind,
                  cell_of, cell_start, order, ncx, ncy, reach,
                  kid, support, symmetrize_max,
                  alpha, beta, nu, eps_xsph,
                  diffusion, delta, c0, rho0, b, gamma, gx, gy,
                  wall_mode, wall_strength, wall_r0, lj_p1, lj_p2,
                  acc, drho, dx_xsph, mu_max):
    """The reference form of :func:`compute_rates`: every particle gathers from all its
    neighbours (each pair evaluated twice).  The tests check the pair loop against it.

    Fill ``acc`` (N, 2) [m/s²], ``drho`` [kg/m³/s], ``dx_xsph`` (N, 2) [m/s] and ``mu_max``.

    ``mu_max[i]`` is max_j |h·v_ij·x_ij/(r² + η²)| (for the CFL limit of Monaghan 1992).
    ``v_visc`` is the velocity the laminar term sees (the wall's no-slip image velocity for
    wall particles, ``v`` otherwise).
    ``acc`` includes gravity ``(gx, gy)`` and the wall repulsion for fluid particles; wall
    particles get zero acceleration (their motion is prescribed).
    """
    n = x.shape[0]
    support2 = support * support
    inv_gamma = 1.0 / gamma
    has_xsph = dx_xsph.shape[0] > 0  # empty: no XSPH
    keep_mu = mu_max.shape[0] > 0  # empty: not wanted
    for i in prange(n):
        fluid_i = kind[i] == FLUID
        ax = 0.0
        ay = 0.0
        dri = 0.0
        xsx = 0.0
        xsy = 0.0
        mui = 0.0
        if not fluid_i and wall_mode != DYNAMIC:
            acc[i, 0] = 0.0
            acc[i, 1] = 0.0
            drho[i] = 0.0
            if has_xsph:
                dx_xsph[i, 0] = 0.0
                dx_xsph[i, 1] = 0.0
            if keep_mu:
                mu_max[i] = 0.0
            continue
        xi = x[i, 0]
        yi = x[i, 1]
        vxi = v[i, 0]
        vyi = v[i, 1]
        rhoi = rho[i]
        pi_ = p[i]
        ci = c[i]
        hi = h[i]
        for row in range(2 * reach + 1):
            start, stop = row_slice(cell_of[i], row, ncx, ncy, cell_start, reach)
            for k in range(start, stop):
                j = order[k]
                if j == i:
                    continue
                dx = xi - x[j, 0]
                dy = yi - x[j, 1]
                r2 = dx * dx + dy * dy
                hij = pair_smoothing_length(hi, h[j], symmetrize_max)
                if r2 >= support2 * hij * hij or r2 == 0.0:
                    continue
                fluid_j = kind[j] == FLUID
                r = math.sqrt(r2)
                w, dwdr = kernel_w_dw_inv(kid, r, 1.0 / hij)
                dwdr_r = dwdr / r
                gradx = dwdr_r * dx
                grady = dwdr_r * dy
                dvx = vxi - v[j, 0]
                dvy = vyi - v[j, 1]
                mj = m[j]
                rhoj = rho[j]
                if not fluid_i:
                    # dynamic wall particle: continuity from fluid neighbours only
                    if fluid_j:
                        dri += continuity_term(mj, dvx, dvy, gradx, grady)
                    continue
                eta2 = 0.01 * hij * hij
                vdotx = dvx * dx + dvy * dy
                dri += continuity_term(mj, dvx, dvy, gradx, grady)
                pij = pressure_term(pi_, rhoi, p[j], rhoj)
                visc, mu = artificial_viscosity(vdotx, r2, hij, eta2, 0.5 * (ci + c[j]),
                                                0.5 * (rhoi + rhoj), alpha, beta)
                if abs(mu) > mui:
                    mui = abs(mu)
                scale = mj * (pij + visc)
                ax -= scale * gradx
                ay -= scale * grady
                if nu > 0.0:
                    lam = laminar_viscosity(mj, rhoi, rhoj, nu, dx * gradx + dy * grady, r2, eta2)
                    ax += lam * (vxi - v_visc[j, 0])
                    ay += lam * (vyi - v_visc[j, 1])
                if eps_xsph > 0.0:
                    wx = xsph_term(mj, rhoi, rhoj, w)
                    xsx -= eps_xsph * wx * dvx
                    xsy -= eps_xsph * wx * dvy
                if fluid_j:
                    if diffusion != DIFFUSION_NONE:
                        hydro = 0.0
                        if diffusion == DIFFUSION_FOURTAKAS:
                            # ρ^H_ji = ρ0{[1 + ρ0·g·(x_j − x_i)/B]^(1/γ) − 1}, g·x_ji = −g·x_ij
                            hydro = hydrostatic_density_difference(-rho0 * (gx * dx + gy * dy) / b,
                                                                   rho0, inv_gamma)
                        dri += density_diffusion_term(rhoi, rhoj, mj, r, r2, dwdr, eta2, hij, c0,
                                                      delta, hydro)
                else:
                    s = repulsion_factor(wall_mode, r, wall_r0, wall_strength, lj_p1, lj_p2)
                    ax += s * dx
                    ay += s * dy
        if fluid_i:
            acc[i, 0] = ax + gx
            acc[i, 1] = ay + gy
        else:
            acc[i, 0] = 0.0
            acc[i, 1] = 0.0
        drho[i] = dri
        if has_xsph:
            dx_xsph[i, 0] = xsx
            dx_xsph[i, 1] = xsy
        if keep_mu:
            mu_max[i] = mui


@njit(cache=True, error_model="numpy", fastmath=True, parallel=True)
def summation_density(x, rho, m, h, kind, cell_of, cell_start, order, ncx, ncy, reach,
                      kid, support, symmetrize_max, out):
    """Shepard-normalised summation density of fluid particles (Colagrossi & Landrini 2003).

    ``ρ_i = Σ_j m_j W_ij / Σ_j (m_j/ρ_j) W_ij`` over all neighbours including ``i`` and the
    walls; the normalisation removes the kernel deficiency at the free surface and walls.
    Wall entries are copied unchanged.
    """
    n = x.shape[0]
    support2 = support * support
    for i in prange(n):
        if kind[i] != FLUID:
            out[i] = rho[i]
            continue
        w0, _ = kernel_w_dw(kid, 0.0, h[i])
        num = m[i] * w0
        den = m[i] / rho[i] * w0
        for row in range(2 * reach + 1):
            start, stop = row_slice(cell_of[i], row, ncx, ncy, cell_start, reach)
            for k in range(start, stop):
                j = order[k]
                if j == i:
                    continue
                dx = x[i, 0] - x[j, 0]
                dy = x[i, 1] - x[j, 1]
                r2 = dx * dx + dy * dy
                hij = pair_smoothing_length(h[i], h[j], symmetrize_max)
                if r2 >= support2 * hij * hij:
                    continue
                w, _ = kernel_w_dw(kid, math.sqrt(r2), hij)
                num += m[j] * w
                den += m[j] / rho[j] * w
        out[i] = num / den


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def _one_side(partner, fb, rhob, Pb, vbx, vby, sx, sy, dvx, dvy, F, w, r, r2, inv_r2eta, hij, visc_pi,
              prm):
    """What particle ``b`` of a pair receives from its partner ``a``: (acc x, acc y, dρ/dt,
    XSPH x, XSPH y) — the terms the gather form adds to ``b`` for neighbour ``a``, from
    precomputed per-particle P = p/ρ² and V = m/ρ.  ``(sx, sy)`` = x_b − x_a,
    ``(dvx, dvy)`` = v_b − v_a, ∇_b W = F·(sx, sy), ``inv_r2eta`` = 1/(r² + η²),
    ``va_visc`` the partner's no-slip image velocity.  ``partner`` = (fa, dyn_a, m_a, ρ_a,
    P_a, V_a, va_visc_x, va_visc_y) and ``prm`` the loop's constants are tuples (Numba inlines
    functions of at most ~30 arguments)."""
    fa, dyn_a, ma, rhoa, Pa, Va, va_visc_x, va_visc_y = partner
    (nu, eps_xsph, diffusion, delta_c0, rho0_over_b, rho0, inv_gamma, gx, gy,
     wall_mode, wall_strength, wall_r0, lj_p1, lj_p2) = prm
    ax = 0.0
    ay = 0.0
    dr = 0.0
    xsx = 0.0
    xsy = 0.0
    gradx = F * sx
    grady = F * sy
    if not fb:
        # dynamic wall particle: continuity from fluid neighbours only
        if dyn_a and fa:
            dr = continuity_term(ma, dvx, dvy, gradx, grady)
        return ax, ay, dr, xsx, xsy
    dr = continuity_term(ma, dvx, dvy, gradx, grady)
    scale = ma * (Pb + Pa + visc_pi)
    ax = -scale * gradx
    ay = -scale * grady
    if nu > 0.0:
        # Morris et al. (1997) / Lo & Shao (2002): m_a·4ν(x_ba·∇_b W)/((ρ_b + ρ_a)(r² + η²))·v_ba
        lam = ma * 4.0 * nu * F * r2 * inv_r2eta / (rhob + rhoa)
        ax += lam * (vbx - va_visc_x)
        ay += lam * (vby - va_visc_y)
    if eps_xsph > 0.0:
        wx = xsph_term(ma, rhob, rhoa, w)
        xsx = -eps_xsph * wx * dvx
        xsy = -eps_xsph * wx * dvy
    if fa:
        if diffusion != DIFFUSION_NONE:
            hydro = 0.0
            if diffusion == DIFFUSION_FOURTAKAS:
                # ρ^H_ab = ρ0{[1 + ρ0·g·(x_a − x_b)/B]^(1/γ) − 1}, g·x_ab = −g·(sx, sy)
                hydro = hydrostatic_density_difference(-rho0_over_b * (gx * sx + gy * sy), rho0, inv_gamma)
            # Molteni & Colagrossi (2009): 2δhc0·V_a·[(ρ_a − ρ_b) − ρ^H_ab]·(−r·dW/dr)/(r² + η²)
            dr += 2.0 * delta_c0 * hij * Va * ((rhoa - rhob) - hydro) * (-F * r2) * inv_r2eta
    else:
        f = repulsion_factor(wall_mode, r, wall_r0, wall_strength, lj_p1, lj_p2)
        ax += f * sx
        ay += f * sy
    return ax, ay, dr, xsx, xsy


@njit(cache=True, fastmath=True, error_model="numpy")
def _strip_pairs(lo_col, hi_col, x, v, v_visc, rho, c, m, h, kind, P, V,
                 cell_start, order, ncx, ncy, reach,
                 kid, support2, symmetrize_max, uniform_h, alpha, beta, nu, eps_xsph,
                 diffusion, delta_c0, rho0_over_b, rho0, inv_gamma, gx, gy,
                 wall_mode, wall_strength, wall_r0, lj_p1, lj_p2,
                 acc, drho, dx_xsph, mu_max):
    """Every pair whose first particle lies in cell columns ``lo_col … hi_col − 1`` (one
    contiguous block of particles: cells are numbered column by column), each pair once; both
    particles receive their share.  Returns max over the fluid particles of the strip's pairs
    of c + μ (the CFL limit's denominator, :func:`compute_rates`); ``mu_max`` empty: only that.

    Like every physics kernel it is compiled with NumPy's error model: a float division by
    zero gives inf or NaN (which the run's health check reports) instead of a test before each
    division that would raise — the tests cost 6–8 % of this loop."""
    dynamic = wall_mode == DYNAMIC
    keep_mu = mu_max.shape[0] > 0
    c_mu = 0.0
    prm = (nu, eps_xsph, diffusion, delta_c0, rho0_over_b, rho0, inv_gamma, gx, gy,
           wall_mode, wall_strength, wall_r0, lj_p1, lj_p2)
    h0 = h[0]
    inv_h0 = 1.0 / h0
    # hydrostatic_density_difference = ρ0·a·x·(1 + (a − 1)x/2 + (a − 1)(a − 2)x²/6), a = 1/γ
    series_1 = 0.5 * (inv_gamma - 1.0)
    series_2 = (inv_gamma - 1.0) * (inv_gamma - 2.0) / 6.0
    for cx in range(lo_col, hi_col):
        for cy in range(ncy):
            cell = cx * ncy + cy
            for ki in range(cell_start[cell], cell_start[cell + 1]):
                i = order[ki]
                fluid_i = kind[i] == FLUID
                xi = x[i, 0]
                yi = x[i, 1]
                hi = h[i]
                # i's shares stay in registers; j's go to memory
                ax_i = 0.0
                ay_i = 0.0
                dr_i = 0.0
                xs_i = 0.0
                ys_i = 0.0
                mu_i = 0.0
                # the forward half of the (2·reach + 1)² block, in 1 + reach slices (cells are
                # numbered column by column): the rest of the own cell with the cells above it
                # in the own column, then the block's part of each column to the right
                for part in range(reach + 1):
                    if part == 0:
                        start = ki + 1
                        stop = cell_start[cx * ncy + min(cy + reach, ncy - 1) + 1]
                    else:
                        col = cx + part
                        if col >= ncx:
                            break
                        start = cell_start[col * ncy + max(cy - reach, 0)]
                        stop = cell_start[col * ncy + min(cy + reach, ncy - 1) + 1]
                    for k in range(start, stop):
                        j = order[k]
                        fluid_j = kind[j] == FLUID
                        if not fluid_i and not fluid_j:
                            continue
                        dx = xi - x[j, 0]
                        dy = yi - x[j, 1]
                        r2 = dx * dx + dy * dy
                        if uniform_h:
                            hij = h0
                            inv_h = inv_h0
                        else:
                            hij = pair_smoothing_length(hi, h[j], symmetrize_max)
                            inv_h = 1.0 / hij
                        if r2 >= support2 * hij * hij or r2 == 0.0:
                            continue
                        r = math.sqrt(r2)
                        w, F = kernel_w_f_inv(kid, r, inv_h)
                        dvx = v[i, 0] - v[j, 0]
                        dvy = v[i, 1] - v[j, 1]
                        eta2 = 0.01 * hij * hij
                        inv_r2eta = 1.0 / (r2 + eta2)
                        # Monaghan (1992): μ = h v·x/(r² + η²); Π = (−α c̄ μ + β μ²)/ρ̄ if approaching
                        # (μ < 0), written without a branch: in disordered flow its sign is random
                        mu = hij * (dvx * dx + dvy * dy) * inv_r2eta
                        mu_in = min(mu, 0.0)
                        visc = (-alpha * (c[i] + c[j]) * mu_in + 2.0 * beta * mu_in * mu_in) / (rho[i] + rho[j])
                        mu = abs(mu)
                        if fluid_i and fluid_j:
                            # the common fluid–fluid pair, both shares at once: the same terms as
                            # _one_side twice, with the shared factors computed once
                            mi = m[i]
                            mj = m[j]
                            gx_ = F * dx
                            gy_ = F * dy
                            vdw = dvx * gx_ + dvy * gy_  # v_ij·∇_i W = v_ji·∇_j W
                            d_i = mj * vdw
                            d_j = mi * vdw
                            if diffusion != DIFFUSION_NONE:
                                hydro = 0.0
                                if diffusion == DIFFUSION_FOURTAKAS:
                                    # ρ^H_ji for i and ρ^H_ij (argument of opposite sign) for j:
                                    # the series of hydrostatic_density_difference at ±x shares
                                    # its odd and even parts
                                    arg = -rho0_over_b * (gx * dx + gy * dy)
                                    u = rho0 * inv_gamma * arg
                                    odd = series_1 * arg
                                    even = 1.0 + series_2 * arg * arg
                                    hydro = u * (even + odd)
                                    hydro_j = -u * (even - odd)
                                else:
                                    hydro_j = 0.0
                                dd = 2.0 * delta_c0 * hij * (-F * r2) * inv_r2eta
                                drh = rho[j] - rho[i]
                                d_i += dd * V[j] * (drh - hydro)
                                d_j += dd * V[i] * (-drh - hydro_j)
                            scale = P[i] + P[j] + visc
                            a_ix = -mj * scale * gx_
                            a_iy = -mj * scale * gy_
                            a_jx = mi * scale * gx_
                            a_jy = mi * scale * gy_
                            if nu > 0.0:
                                lam = 4.0 * nu * F * r2 * inv_r2eta / (rho[i] + rho[j])
                                a_ix += mj * lam * dvx
                                a_iy += mj * lam * dvy
                                a_jx -= mi * lam * dvx
                                a_jy -= mi * lam * dvy
                            if eps_xsph > 0.0:
                                wx = eps_xsph * w / (0.5 * (rho[i] + rho[j]))
                                xs_i -= mj * wx * dvx
                                ys_i -= mj * wx * dvy
                                dx_xsph[j, 0] += mi * wx * dvx
                                dx_xsph[j, 1] += mi * wx * dvy
                            ax_i += a_ix
                            ay_i += a_iy
                            dr_i += d_i
                            mu_i = max(mu_i, mu)
                            acc[j, 0] += a_jx
                            acc[j, 1] += a_jy
                            drho[j] += d_j
                            if keep_mu:
                                mu_max[j] = max(mu_max[j], mu)
                            c_mu = max(c_mu, c[j] + mu)
                            continue
                        if fluid_i or dynamic:
                            a_x, a_y, d_r, s_x, s_y = _one_side(
                                (fluid_j, dynamic, m[j], rho[j], P[j], V[j], v_visc[j, 0], v_visc[j, 1]),
                                fluid_i, rho[i], P[i], v[i, 0], v[i, 1],
                                dx, dy, dvx, dvy, F, w, r, r2, inv_r2eta, hij, visc, prm)
                            ax_i += a_x
                            ay_i += a_y
                            dr_i += d_r
                            xs_i += s_x
                            ys_i += s_y
                            mu_i = max(mu_i, mu)
                        if fluid_j or dynamic:
                            a_x, a_y, d_r, s_x, s_y = _one_side(
                                (fluid_i, dynamic, m[i], rho[i], P[i], V[i], v_visc[i, 0], v_visc[i, 1]),
                                fluid_j, rho[j], P[j], v[j, 0], v[j, 1],
                                -dx, -dy, -dvx, -dvy, F, w, r, r2, inv_r2eta, hij, visc, prm)
                            acc[j, 0] += a_x
                            acc[j, 1] += a_y
                            drho[j] += d_r
                            if eps_xsph > 0.0:
                                dx_xsph[j, 0] += s_x
                                dx_xsph[j, 1] += s_y
                            if keep_mu:
                                mu_max[j] = max(mu_max[j], mu)  # read for fluid particles only
                            if fluid_j:
                                c_mu = max(c_mu, c[j] + mu)
                acc[i, 0] += ax_i
                acc[i, 1] += ay_i
                drho[i] += dr_i
                if eps_xsph > 0.0:
                    dx_xsph[i, 0] += xs_i
                    dx_xsph[i, 1] += ys_i
                if fluid_i:
                    if keep_mu and mu_i > mu_max[i]:
                        mu_max[i] = mu_i
                    c_mu = max(c_mu, c[i] + mu_i)
    return c_mu


@njit(cache=True, error_model="numpy")
def _balance(cell_start, ncy, width, ncx, nstrips, colour, nthreads, bounds):
    """Split the strips of one colour (colour, colour + 2, …) into ``nthreads`` runs of
    consecutive strips holding about equal numbers of particles: ``bounds[t]:bounds[t+1]``
    are thread t's strip numbers k (strip colour + 2k).  Cells are numbered column by column,
    so a strip's particle count is the difference of two ``cell_start`` entries."""
    count = (nstrips - colour + 1) // 2
    total = 0
    for k in range(count):
        s = colour + 2 * k
        total += cell_start[min((s + 1) * width, ncx) * ncy] - cell_start[s * width * ncy]
    bounds[0] = 0
    t = 1
    acc = 0
    for k in range(count):
        s = colour + 2 * k
        acc += cell_start[min((s + 1) * width, ncx) * ncy] - cell_start[s * width * ncy]
        while t < nthreads and acc * nthreads >= t * total:
            bounds[t] = k + 1
            t += 1
    while t <= nthreads:
        bounds[t] = count
        t += 1


def compute_rates(x, v, v_visc, rho, p, c, m, h, kind,
                  cell_of, cell_start, order, ncx, ncy, reach,
                  kid, support, symmetrize_max,
                  alpha, beta, nu, eps_xsph,
                  diffusion, delta, c0, rho0, b, gamma, gx, gy,
                  wall_mode, wall_strength, wall_r0, lj_p1, lj_p2,
                  acc, drho, dx_xsph, mu_max, work=None, uniform_h=None):
    """Fill ``acc`` (N, 2) [m/s²], ``drho`` [kg/m³/s], ``dx_xsph`` (N, 2) [m/s] and ``mu_max``
    (max_j |h·v_ij·x_ij/(r² + η²)|, for the CFL limit of Monaghan 1992), visiting each pair
    once.

    Same terms as :func:`compute_rates_gather` (the module docstring lists them); each pair is
    evaluated once and both particles receive their share, which halves the kernel and
    distance work, and the divisions per pair are cut to two by per-particle P = p/ρ² and
    V = m/ρ (in ``work``, (N, 2), allocated when not given) and, when every particle has the
    same h (``uniform_h``; tested when not given), a constant 1/h.  Race-free in parallel by
    colouring: the grid's cell columns are cut into strips ``reach`` columns wide; a pair found
    from strip s touches only strips s and s + 1, so all even strips run at once, then all odd
    strips.  Each thread takes a run of consecutive strips of a colour holding ~1/T of its
    particles (T threads; see :func:`_balance`), which balances fluid that fills only part of
    the tank.  ``acc`` includes gravity for fluid particles; wall
    particles get zero acceleration.

    Returns ``(a_max, cmu_max)``: the largest |a| and the largest c_i + μ_max,i over the fluid
    particles, from which :meth:`~sloshsph.engine.Engine.time_step` takes the step when h is
    uniform: min_i h/(c_i + μ_max,i) = h/max_i(c_i + μ_max,i) and min_i sqrt(h/|a_i|) =
    sqrt(h/max|a|) (rounding is monotone, so both are exact); ``mu_max`` may then be empty.
    """
    if eps_xsph > 0.0 and dx_xsph.shape[0] != x.shape[0]:
        raise ValueError("compute_rates: XSPH needs dx_xsph of shape (N, 2)")
    if work is None:
        work = np.empty((x.shape[0], 2))
    if uniform_h is None:
        uniform_h = bool(h.size and np.all(h == h[0]))
    return _pair_rates(x, v, v_visc, rho, p, c, m, h, kind, cell_start, order, ncx, ncy, reach,
                       kid, support, symmetrize_max, uniform_h, alpha, beta, nu, eps_xsph,
                       diffusion, delta * c0, rho0 / b, rho0, 1.0 / gamma, gx, gy,
                       wall_mode, wall_strength, wall_r0, lj_p1, lj_p2,
                       acc, drho, dx_xsph, mu_max, work, get_num_threads())


@njit(cache=True, fastmath=True, parallel=True, error_model="numpy")
def _pair_rates(x, v, v_visc, rho, p, c, m, h, kind, cell_start, order, ncx, ncy, reach,
                kid, support, symmetrize_max, uniform_h, alpha, beta, nu, eps_xsph,
                diffusion, delta_c0, rho0_over_b, rho0, inv_gamma, gx, gy,
                wall_mode, wall_strength, wall_r0, lj_p1, lj_p2,
                acc, drho, dx_xsph, mu_max, work, nthreads):
    """:func:`compute_rates` on ``nthreads`` threads (the Numba thread count)."""
    n = x.shape[0]
    P = work[:, 0]
    V = work[:, 1]
    has_xsph = eps_xsph > 0.0  # else dx_xsph may be empty
    keep_mu = mu_max.shape[0] > 0
    for i in prange(n):
        acc[i, 0] = 0.0
        acc[i, 1] = 0.0
        drho[i] = 0.0
        if has_xsph:
            dx_xsph[i, 0] = 0.0
            dx_xsph[i, 1] = 0.0
        if keep_mu:
            mu_max[i] = 0.0
        P[i] = pressure_over_rho2(p[i], rho[i])
        V[i] = m[i] / rho[i]
    support2 = support * support
    width = max(reach, 1)
    nstrips = (ncx + width - 1) // width
    bounds = np.empty(nthreads + 1, np.int64)
    c_mu = np.zeros(nthreads)  # per thread: no shared write
    for colour in range(2):
        _balance(cell_start, ncy, width, ncx, nstrips, colour, nthreads, bounds)
        for t in prange(nthreads):
            for k in range(bounds[t], bounds[t + 1]):
                s = colour + 2 * k
                c_mu[t] = max(c_mu[t], _strip_pairs(s * width, min((s + 1) * width, ncx), x, v, v_visc, rho, c, m, h, kind, P, V,
                             cell_start, order, ncx, ncy, reach,
                             kid, support2, symmetrize_max, uniform_h, alpha, beta, nu, eps_xsph,
                             diffusion, delta_c0, rho0_over_b, rho0, inv_gamma, gx, gy,
                             wall_mode, wall_strength, wall_r0, lj_p1, lj_p2,
                             acc, drho, dx_xsph, mu_max))
    a_max = 0.0
    c_max = 0.0  # a fluid particle without neighbours: c + 0
    for i in prange(n):
        if kind[i] == FLUID:
            ax = acc[i, 0] + gx
            ay = acc[i, 1] + gy
            acc[i, 0] = ax
            acc[i, 1] = ay
            a_max = max(a_max, math.sqrt(ax * ax + ay * ay))
            c_max = max(c_max, c[i])
        else:
            acc[i, 0] = 0.0
            acc[i, 1] = 0.0
            if has_xsph:
                dx_xsph[i, 0] = 0.0
                dx_xsph[i, 1] = 0.0
            if keep_mu:
                mu_max[i] = 0.0
    return a_max, max(c_max, c_mu.max())
