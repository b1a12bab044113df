"""The rates of every particle: the production pair loop, its gather reference, and the wall
loads, all built from the same pair functions.

Per pair, dρ_i/dt = Σ_j m_j v_ij·∇_i W_ij (+ δ-SPH diffusion), dv_i/dt = −Σ_j m_j (p_i/ρ_i² +
p_j/ρ_j² + Π_ij) ∇_i W_ij + Σ_j m_j λ_ij v_ij + g (+ the wall law), and the XSPH correction;
with ``riemann`` the pressure and continuity terms of Zhang, Hu & Adams (2017).  The terms are
in :mod:`sloshsph.physics.momentum`, :mod:`sloshsph.physics.continuity` and
:mod:`sloshsph.physics.repulsion`; they are combined only in the pair functions
(:func:`fluid_pair`, :func:`fluid_from_wall`, :func:`wall_from_fluid`), which the production
loop (:func:`compute_rates`), its gather reference (:func:`compute_rates_gather`) and the wall
forces (:func:`wall_loads`) call, so the three cannot drift apart.  The equations written out
and the loops' traversal: the docs' "Design" page, "The rates".
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import get_num_threads, njit, prange
from numba.extending import overload

from ..kernels import kernel_w_dw, kernel_w_f_inv, pair_smoothing_length
from ..neighbors import INDEX_DTYPE, block_slice, block_slices, forward_slice, forward_slices, slab_cells
from ..state import FLUID
from ..vectors import add_row, matvec_row, row, set_row, sub_row, vadd, vdot, vscale, vsub, vzero
from .continuity import continuity_rate, diffusion_factor, hydrostatic_differences, riemann_continuity
from .momentum import (artificial_viscosity, laminar_factor, pressure_factor, pressure_over_rho2,
                       riemann_pressure_factor, viscosity_mu, xsph_weight)
from .renormalisation import WIDTH as CORRECTIONS_WIDTH
from .renormalisation import corrections, width
from .repulsion import repulsion

DIFFUSION_NONE, DIFFUSION_MOLTENI, DIFFUSION_FOURTAKAS, DIFFUSION_ANTUONO = 0, 1, 2, 3
DIFFUSION = {"none": DIFFUSION_NONE, "molteni": DIFFUSION_MOLTENI, "fourtakas": DIFFUSION_FOURTAKAS,
             "antuono": DIFFUSION_ANTUONO}
RIEMANN_NONE, RIEMANN_LOW_DISSIPATION, RIEMANN_FULL = 0, 1, 2
RIEMANN = {"none": RIEMANN_NONE, "low_dissipation": RIEMANN_LOW_DISSIPATION, "full": RIEMANN_FULL}
KGC_NONE, KGC_CONSERVATIVE, KGC_CONSISTENT = 0, 1, 2
KGC = {"none": KGC_NONE, "conservative": KGC_CONSERVATIVE, "consistent": KGC_CONSISTENT}


class PairConstants(NamedTuple):
    """The constants every pair function reads (one record instead of ~30 arguments).

    kid, support2 : the kernel (:mod:`sloshsph.kernels`) and its squared support in units of h
    symmetrize_max : h_ij = max(h_i, h_j) (the thesis' SMCS), else the mean
    uniform_h : every particle has the same h (the loop then uses one 1/h)
    alpha, beta : artificial viscosity (Monaghan 1992)
    nu : kinematic viscosity of the laminar term [m²/s] (0: off)
    eps_xsph : XSPH ε (0: off)
    diffusion, delta_c0 : δ-SPH variant (DIFFUSION_*) and δ·c0 [m/s]
    rho0_over_b, rho0, inv_gamma : ρ0/B [s²/m²], ρ0 [kg/m³], 1/γ (Fourtakas' hydrostatic part)
    wall_continuity : wall particles integrate their density (dynamic walls)
    riemann, riemann_eta, c0 : Riemann-solver SPH (RIEMANN_*; Zhang, Hu & Adams 2017) in place
        of the artificial viscosity and the plain continuity term, its limiter's η [-] and the
        reference sound speed c0 [m/s] of its dissipation
    riemann_hydrostatic : the solver's density flux leaves out the hydrostatic pressure
        difference ρ0·g·x_ij (as Fourtakas et al. 2019 do for δ-SPH)
    wall_viscosity : factor on Π for fluid–wall pairs: 1 (Π as between fluid particles) or 0
    kgc : kernel-gradient correction of the pressure term (KGC_*; Bonet & Lok 1999)

    The gravity vector travels beside it, as a tuple of its own: Numba's parallel loops cannot
    take a tuple that sits inside a named tuple.
    """

    kid: int
    support2: float
    symmetrize_max: bool
    uniform_h: bool
    alpha: float
    beta: float
    nu: float
    eps_xsph: float
    diffusion: int
    delta_c0: float
    rho0_over_b: float
    rho0: float
    inv_gamma: float
    wall_continuity: bool
    riemann: int = RIEMANN_NONE
    riemann_eta: float = 3.0
    c0: float = 0.0
    riemann_hydrostatic: bool = True
    wall_viscosity: float = 1.0
    kgc: int = KGC_NONE


class NoPullConstants(PairConstants):
    """:class:`PairConstants` of walls that push and never pull (``sph.wall_tension = false``):
    a fluid–wall pair's pressure term is floored at zero (:func:`wall_push`).  A type of its own,
    so that Numba compiles the floor into the loops of these walls only and every other loop
    stays as it was, to the last bit."""


def wall_push(k, pressure):
    """A fluid–wall pair's pressure term as the constants ``k`` want it: unchanged, or floored at
    0 for :class:`NoPullConstants` (a wall pushes, never pulls: no tension holds fluid to it or
    sucks it through).  In Python as in kernels."""
    return max(pressure, 0.0) if isinstance(k, NoPullConstants) else pressure


@overload(wall_push)
def _wall_push(k, pressure):
    if getattr(k, "instance_class", None) is NoPullConstants:
        return lambda k, pressure: max(pressure, 0.0)
    return lambda k, pressure: pressure


# --------------------------------------------------------------------------------------------
# one pair
# --------------------------------------------------------------------------------------------
@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def fluid_pair(m_i, m_j, V_i, V_j, rho_i, rho_j, P_i, P_j, xij, vij, F, w, r2, inv_r2eta, h_ij, visc,
               k, gravity, series_1, series_2, corr, i, j):
    """Both shares of a fluid–fluid pair ``i``, ``j``: ``(a_i, a_j, dρ_i, dρ_j, δx_i, δx_j)``
    (vectors and scalars), with P = p/ρ², V = m/ρ, Π = ``visc``, ``k`` the
    :class:`PairConstants`, the ``gravity`` vector and the renormalisation ``corr`` (N, 6; the
    density gradients of Antuono et al.'s (2010) diffusion and the correction matrices of
    Bonet & Lok (1999): :func:`sloshsph.physics.renormalisation.corrections`)."""
    grad = vscale(F, xij)
    vdw = vdot(vij, grad)  # v_ij·∇_i W = v_ji·∇_j W
    if k.riemann != RIEMANN_NONE:
        # Zhang, Hu & Adams (2017): the Riemann problem along the pair's line
        p_i = P_i * rho_i * rho_i
        p_j = P_j * rho_j * rho_j
        r = math.sqrt(r2)
        dwdr = F * r
        inv_rho_c = 2.0 / ((rho_i + rho_j) * k.c0)
        dp = p_i - p_j
        if k.riemann_hydrostatic:
            dp -= k.rho0 * vdot(gravity, xij)  # the hydrostatic p_i − p_j = ρ0·g·x_ij does not diffuse
        d_i = riemann_continuity(rho_i, V_j, vdw, dp, dwdr, inv_rho_c)
        d_j = riemann_continuity(rho_j, V_i, vdw, -dp, dwdr, inv_rho_c)
        scale = riemann_pressure_factor(p_i, p_j, rho_i, rho_j, -vdot(vij, xij) / r, k.c0, k.riemann_eta,
                                        k.riemann == RIEMANN_LOW_DISSIPATION)
    else:
        d_i = continuity_rate(m_j, vdw)
        d_j = continuity_rate(m_i, vdw)
        scale = pressure_factor(P_i, P_j, visc)
    if k.diffusion != DIFFUSION_NONE:
        hydro = 0.0
        hydro_j = 0.0
        if k.diffusion == DIFFUSION_FOURTAKAS:
            # ρ^H_ji for i and ρ^H_ij for j; g·x_ji = −g·x_ij
            hydro, hydro_j = hydrostatic_differences(-k.rho0_over_b * vdot(gravity, xij), k.rho0,
                                                     k.inv_gamma, series_1, series_2)
        elif k.diffusion == DIFFUSION_ANTUONO:
            # ψ_ij/2 = (ρ_j − ρ_i) − ½(⟨∇ρ⟩_i + ⟨∇ρ⟩_j)·x_ji for i, the opposite for j
            hydro_j = 0.5 * vdot(vadd(row(corr, i, xij), row(corr, j, xij)), xij)
            hydro = -hydro_j
        dd = diffusion_factor(k.delta_c0, h_ij, F, r2, inv_r2eta)
        drh = rho_j - rho_i
        d_i += dd * V_j * (drh - hydro)
        d_j += dd * V_i * (-drh - hydro_j)
    if k.kgc == KGC_CONSISTENT:
        # each particle's share with its own corrected gradient: first-order consistent
        a_i = vscale(-m_j * scale, _corrected(corr, i, grad))
        a_j = vscale(m_i * scale, _corrected(corr, j, grad))
    elif k.kgc == KGC_CONSERVATIVE:
        g_i = _corrected(corr, i, grad)
        g_j = _corrected(corr, j, grad)
        if k.riemann != RIEMANN_NONE:
            term = vscale(0.5 * scale, vadd(g_i, g_j))
        else:  # (p_i/ρ_i² L_i + p_j/ρ_j² L_j)∇W + Π∇W: antisymmetric in the pair
            term = vadd(vadd(vscale(P_i, g_i), vscale(P_j, g_j)), vscale(visc, grad))
        a_i = vscale(-m_j, term)
        a_j = vscale(m_i, term)
    else:
        a_i = vscale(-m_j * scale, grad)
        a_j = vscale(m_i * scale, grad)
    rho_sum = rho_i + rho_j
    if k.nu > 0.0:
        lam = laminar_factor(k.nu, F, r2, inv_r2eta, rho_sum)
        a_i = vadd(a_i, vscale(m_j * lam, vij))
        a_j = vsub(a_j, vscale(m_i * lam, vij))
    xs_i = vzero(xij)
    xs_j = vzero(xij)
    if k.eps_xsph > 0.0:
        wx = xsph_weight(k.eps_xsph, w, rho_sum)
        xs_i = vscale(-(m_j * wx), vij)
        xs_j = vscale(m_i * wx, vij)
    return a_i, a_j, d_i, d_j, xs_i, xs_j


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def _corrected(corr, i, g):
    """L_i·g, L_i the kernel-gradient correction of particle ``i`` (row by row after the
    density gradient in ``corr``: columns d … d + d² − 1)."""
    return matvec_row(corr, i, len(g), g)


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def fluid_from_wall(m_w, rho_f, rho_w, P_f, P_w, x_fw, v_fw, v_visc_fw, F, w, r, r2, inv_r2eta, visc,
                    law, k, corr, f):
    """What fluid particle f receives from wall particle w: ``(a_f, dρ_f, δx_f)``.

    ``x_fw`` = x_f − x_w, ``v_fw`` = v_f − v_w, ``v_visc_fw`` = v_f − the wall's velocity in the
    laminar term (its no-slip image where it has one).  The fluid pair's terms with the wall's
    pressure and no δ-SPH diffusion, plus the treatment's repulsion ``s(r)·x_fw``; the wall
    feels −m_f·a_f.  Riemann SPH: P* = (p_f + p_w)/2 without dissipation and the plain
    continuity term (the solver's flux would carry mass through the wall); with the
    kernel-gradient correction the pressure term uses L_f (``corr``, row ``f``).  With
    :class:`NoPullConstants` the pressure sum is floored at zero: a wall pushes, never pulls
    (droplets held by a tension leaked through the wall lattice's cell centres)."""
    grad = vscale(F, x_fw)
    vdw = vdot(v_fw, grad)
    d = continuity_rate(m_w, vdw)
    if k.riemann == RIEMANN_NONE:
        # p_f/ρ_f² + p_w/ρ_w² + Π (pressure_factor's sum, in its order), the pressure part as the walls want it
        factor = wall_push(k, P_f + P_w) + k.wall_viscosity * visc
    else:
        # 2P*/(ρ_f ρ_w) with P* = (p_f + p_w)/2: the solver's dissipation would read along the pair's
        # line, oblique to the wall, so fluid sliding past wall particles would count as compression
        # and be braked (Zhang et al. project on the wall normal, which wall particles do not carry)
        factor = wall_push(k, (P_f * rho_f * rho_f + P_w * rho_w * rho_w) / (rho_f * rho_w))
    if k.kgc != KGC_NONE:
        a = vscale(-m_w * factor, _corrected(corr, f, grad))
    else:
        a = vscale(-m_w * factor, grad)
    if k.nu > 0.0:
        a = vadd(a, vscale(m_w * laminar_factor(k.nu, F, r2, inv_r2eta, rho_f + rho_w), v_visc_fw))
    xs = vzero(x_fw)
    if k.eps_xsph > 0.0:
        xs = vscale(-(m_w * xsph_weight(k.eps_xsph, w, rho_f + rho_w)), v_fw)
    a = vadd(a, vscale(repulsion(law, r), x_fw))
    return a, d, xs


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def wall_from_fluid(m_f, x_wf, v_wf, F):
    """dρ_w/dt share of a wall particle that integrates its density (dynamic walls, Crespo et
    al. 2007) from fluid particle f: m_f·v_wf·∇_w W."""
    return continuity_rate(m_f, vdot(v_wf, vscale(F, x_wf)))


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def _pair_kernel(x_i, x_j, h_i, h_j, inv_h0, h0, k, dim):
    """``(xij, r2, h_ij, inv_h, inside)`` of a pair: its separation and smoothing length, and
    whether it lies inside the support (and is not one particle twice)."""
    xij = vsub(x_i, x_j)
    r2 = vdot(xij, xij)
    if k.uniform_h:
        h_ij = h0
        inv_h = inv_h0
    else:
        h_ij = pair_smoothing_length(h_i, h_j, k.symmetrize_max)
        inv_h = 1.0 / h_ij
    inside = not (r2 >= k.support2 * h_ij * h_ij or r2 == 0.0)
    return xij, r2, h_ij, inv_h, inside


# --------------------------------------------------------------------------------------------
# the gather form: every particle sums over all its neighbours (each pair evaluated twice)
# --------------------------------------------------------------------------------------------
@njit(cache=True, error_model="numpy", fastmath=True)
def _wall_load(wall, x, v, v_visc, rho, c, m, h, kind, P, cell_start, order, like, reach, k, law, h0, inv_h0,
               cell, corr):
    """The force of the fluid on wall particle ``wall`` [N per metre of depth in 2D], gathered
    over its fluid neighbours: Σ_f −m_f·a_f(from the wall), with the pair seen from the fluid."""
    dim = len(like)
    load = vzero(like)
    x_w = row(x, wall, like)
    v_w = row(v, wall, like)
    vv_w = row(v_visc, wall, like)
    for part in range(block_slices(like, reach)):
        start, stop = block_slice(cell, part, like, cell_start, reach)
        for kk in range(start, stop):
            j = order[kk]
            if kind[j] != FLUID:
                continue
            x_fw, r2, h_ij, inv_h, inside = _pair_kernel(row(x, j, like), x_w, h[j], h[wall], inv_h0, h0, k, dim)
            if not inside:
                continue
            r = math.sqrt(r2)
            w, F = kernel_w_f_inv(k.kid, r, inv_h, dim)
            v_f = row(v, j, like)
            v_fw = vsub(v_f, v_w)
            inv_r2eta = 1.0 / (r2 + 0.01 * h_ij * h_ij)
            visc = artificial_viscosity(viscosity_mu(h_ij, vdot(v_fw, x_fw), inv_r2eta), c[j] + c[wall],
                                        rho[j] + rho[wall], k.alpha, k.beta)
            a, _, _ = fluid_from_wall(m[wall], rho[j], rho[wall], P[j], P[wall], x_fw, v_fw, vsub(v_f, vv_w), F, w,
                                      r, r2, inv_r2eta, visc, law, k, corr, j)
            load = vsub(load, vscale(m[j], a))
    return load


@njit(cache=True, error_model="numpy", fastmath=True)
def _gather_particle(i, x, v, v_visc, rho, c, m, h, kind, P, cell, cell_start, order, like, reach, k, gravity,
                     law, h0, inv_h0, series_1, series_2, corr):
    """What particle ``i`` gathers from all its neighbours: ``(a_i, dρ_i, δx_i, μ_max,i)``;
    zero acceleration for a wall particle, dρ/dt for one that integrates its density."""
    dim = len(like)
    a_i = vzero(like)
    xs_i = vzero(like)
    d_i = 0.0
    mu_i = 0.0
    x_i = row(x, i, like)
    v_i = row(v, i, like)
    fluid_i = kind[i] == FLUID
    if not fluid_i and not k.wall_continuity:
        return a_i, d_i, xs_i, mu_i
    for part in range(block_slices(like, reach)):
        start, stop = block_slice(cell, part, like, cell_start, reach)
        for kk in range(start, stop):
            j = order[kk]
            if j == i:
                continue
            fluid_j = kind[j] == FLUID
            if not fluid_i and not fluid_j:
                continue
            xij, r2, h_ij, inv_h, inside = _pair_kernel(x_i, row(x, j, like), h[i], h[j], inv_h0, h0, k, dim)
            if not inside:
                continue
            r = math.sqrt(r2)
            w, F = kernel_w_f_inv(k.kid, r, inv_h, dim)
            vij = vsub(v_i, row(v, j, like))
            if not fluid_i:
                d_i += wall_from_fluid(m[j], xij, vij, F)
                continue
            inv_r2eta = 1.0 / (r2 + 0.01 * h_ij * h_ij)
            mu = viscosity_mu(h_ij, vdot(vij, xij), inv_r2eta)
            visc = artificial_viscosity(mu, c[i] + c[j], rho[i] + rho[j], k.alpha, k.beta)
            mu_i = max(mu_i, abs(mu))
            if fluid_j:
                a, _, d, _, xs, _ = fluid_pair(m[i], m[j], m[i] / rho[i], m[j] / rho[j], rho[i], rho[j], P[i], P[j],
                                               xij, vij, F, w, r2, inv_r2eta, h_ij, visc, k, gravity, series_1,
                                               series_2, corr, i, j)
            else:
                a, d, xs = fluid_from_wall(m[j], rho[i], rho[j], P[i], P[j], xij, vij,
                                           vsub(v_i, row(v_visc, j, like)), F, w, r, r2, inv_r2eta, visc, law, k,
                                           corr, i)
            a_i = vadd(a_i, a)
            d_i += d
            xs_i = vadd(xs_i, xs)
    if fluid_i:
        a_i = vadd(a_i, gravity)
    return a_i, d_i, xs_i, mu_i


@njit(cache=True, error_model="numpy", fastmath=True, parallel=True)
def _gather(x, v, v_visc, rho, p, c, m, h, kind, cell_of, cell_start, order, like, reach, k, gravity, law,
            acc, drho, dx_xsph, mu_max, load, corr):
    n = x.shape[0]
    has_xsph = dx_xsph.shape[0] > 0  # empty: no XSPH
    keep_mu = mu_max.shape[0] > 0
    keep_load = load.shape[0] > 0
    series_1 = 0.5 * (k.inv_gamma - 1.0)
    series_2 = (k.inv_gamma - 1.0) * (k.inv_gamma - 2.0) / 6.0
    P = np.empty(n)
    for i in prange(n):
        P[i] = pressure_over_rho2(p[i], rho[i])
    h0 = h[0]
    inv_h0 = 1.0 / h0
    for i in prange(n):
        a_i, d_i, xs_i, mu_i = _gather_particle(i, x, v, v_visc, rho, c, m, h, kind, P, cell_of[i], cell_start,
                                                order, like, reach, k, gravity, law, h0, inv_h0, series_1,
                                                series_2, corr)
        set_row(acc, i, a_i)
        drho[i] = d_i
        if has_xsph:
            set_row(dx_xsph, i, xs_i)
        if keep_mu:
            mu_max[i] = mu_i
        if keep_load:
            if kind[i] == FLUID:
                set_row(load, i, vzero(like))
            else:
                set_row(load, i, _wall_load(i, x, v, v_visc, rho, c, m, h, kind, P, cell_start, order, like, reach,
                                            k, law, h0, inv_h0, cell_of[i], corr))


def compute_rates_gather(x, v, v_visc, rho, p, c, m, h, kind, grid, constants: PairConstants, gravity, law,
                         acc, drho, dx_xsph, mu_max, load=None, corr=None):
    """The reference form of :func:`compute_rates`: every particle gathers from all its
    neighbours (each pair evaluated twice).  The tests check the pair loop against it.

    Fills ``acc`` (N, dim) [m/s², gravity included for fluid, zero for walls], ``drho``
    [kg/m³/s], ``dx_xsph`` (N, dim) [m/s] (or empty: no XSPH), ``mu_max`` (max_j |μ_ij|, for the
    CFL limit of Monaghan 1992; or empty) and, when given, ``load`` (N, dim): the force of the
    fluid on each wall particle (zero for fluid) [N/m in 2D]."""
    if load is None:
        load = np.zeros((0, x.shape[1]))
    corr = _corrections(x, rho, m, h, kind, grid, constants, corr)
    _gather(x, v, v_visc, rho, p, c, m, h, kind, *grid.arrays(), constants, tuple(gravity), law, acc, drho, dx_xsph,
            mu_max, load, corr)


@njit(cache=True, error_model="numpy", fastmath=True, parallel=True)
def _wall_loads(x, v, v_visc, rho, p, c, m, h, kind, cell_of, cell_start, order, like, reach, k, law, out, corr):
    n = x.shape[0]
    P = np.empty(n)
    for i in prange(n):
        P[i] = pressure_over_rho2(p[i], rho[i])
    h0 = h[0]
    inv_h0 = 1.0 / h0
    for i in prange(n):
        if kind[i] == FLUID:
            set_row(out, i, vzero(like))
        else:
            set_row(out, i, _wall_load(i, x, v, v_visc, rho, c, m, h, kind, P, cell_start, order, like, reach, k, law,
                                       h0, inv_h0, cell_of[i], corr))


def wall_loads(x, v, v_visc, rho, p, c, m, h, kind, grid, constants: PairConstants, law, out) -> None:
    """Force [N per metre of depth in 2D] the fluid exerts on each wall particle (zero for
    fluid), into ``out`` (N, dim): Newton's third law on the pair terms of
    :func:`fluid_from_wall`, −Σ_f m_f·a_f(from w), gathered per wall particle (race free)."""
    corr = _corrections(x, rho, m, h, kind, grid, constants, None)
    _wall_loads(x, v, v_visc, rho, p, c, m, h, kind, *grid.arrays(), constants, law, out, corr)


# --------------------------------------------------------------------------------------------
# the production loop: each pair once, race-free coloured strips
# --------------------------------------------------------------------------------------------
@njit(cache=True, fastmath=True, error_model="numpy")
def _strip_pairs(lo_col, hi_col, x, v, v_visc, rho, c, m, h, kind, P, V, cell_start, order, like, reach, k,
                 gravity, law, acc, drho, dx_xsph, mu_max, load, corr, pair_start, pair_j):
    """Every pair whose first particle lies in cell columns ``lo_col … hi_col − 1`` (one contiguous
    block of particles: cells are numbered column by column), each pair once; both particles
    receive their share.  Returns max over the fluid particles of the strip's pairs of c + μ (the
    CFL limit's denominator, :func:`compute_rates`); ``mu_max`` empty: only that.

    Compiled with NumPy's error model, like every physics kernel: a division by zero gives inf or
    NaN, which the run's health check reports, instead of a test before each division (its cost:
    the docs' performance page, "Pair loop").  With a pair list (``pair_start`` not empty:
    :class:`~sloshsph.physics.pair_list.PairList`, whose grid ``cell_start``, ``order`` and
    ``like`` then are) a particle's partners are its slice of ``pair_j``; the pair terms are the
    same.
    """
    dim = len(like)
    listed = pair_start.shape[0] > 0
    slab = slab_cells(like)
    keep_mu = mu_max.shape[0] > 0
    keep_load = load.shape[0] > 0
    has_xsph = k.eps_xsph > 0.0
    c_mu = 0.0
    h0 = h[0]
    inv_h0 = 1.0 / h0
    series_1 = 0.5 * (k.inv_gamma - 1.0)
    series_2 = (k.inv_gamma - 1.0) * (k.inv_gamma - 2.0) / 6.0
    for cx in range(lo_col, hi_col):
        for cy in range(slab):
            cell = cx * slab + cy
            for ki in range(cell_start[cell], cell_start[cell + 1]):
                i = order[ki]
                fluid_i = kind[i] == FLUID
                x_i = row(x, i, like)
                h_i = h[i]
                # i's shares stay in registers; j's go to memory
                a_i = vzero(like)
                xs_i = vzero(like)
                load_i = vzero(like)
                d_i = 0.0
                mu_i = 0.0
                # the forward half of the block around the cell (neighbors.forward_slice): in 2D
                # the rest of the own cell with the cells above it in the own column, then the
                # block's part of each column to the right
                for part in range(1 if listed else forward_slices(like, reach)):
                    if listed:
                        start, stop = pair_start[ki], pair_start[ki + 1]
                        source = pair_j
                    else:
                        start, stop = forward_slice(cx, cy, ki + 1, part, like, cell_start, reach)
                        source = order
                    for kk in range(start, stop):
                        j = source[kk]
                        fluid_j = kind[j] == FLUID
                        if not fluid_i and not fluid_j:
                            continue
                        xij, r2, h_ij, inv_h, inside = _pair_kernel(x_i, row(x, j, like), h_i, h[j], inv_h0, h0, k,
                                                                    dim)
                        if not inside:
                            continue
                        r = math.sqrt(r2)
                        w, F = kernel_w_f_inv(k.kid, r, inv_h, dim)
                        vij = vsub(row(v, i, like), row(v, j, like))
                        inv_r2eta = 1.0 / (r2 + 0.01 * h_ij * h_ij)
                        mu = viscosity_mu(h_ij, vdot(vij, xij), inv_r2eta)
                        visc = artificial_viscosity(mu, c[i] + c[j], rho[i] + rho[j], k.alpha, k.beta)
                        mu = abs(mu)
                        if fluid_i and fluid_j:
                            # the common fluid–fluid pair, both shares at once
                            a, a_j, d, d_j, xs, xs_j = fluid_pair(m[i], m[j], V[i], V[j], rho[i], rho[j], P[i],
                                                                  P[j], xij, vij, F, w, r2, inv_r2eta, h_ij, visc,
                                                                  k, gravity, series_1, series_2, corr, i, j)
                            a_i = vadd(a_i, a)
                            d_i += d
                            if has_xsph:
                                xs_i = vadd(xs_i, xs)
                                add_row(dx_xsph, j, xs_j)
                            mu_i = max(mu_i, mu)
                            add_row(acc, j, a_j)
                            drho[j] += d_j
                            if keep_mu:
                                mu_max[j] = max(mu_max[j], mu)
                            c_mu = max(c_mu, c[j] + mu)
                            continue
                        if fluid_i:
                            # i fluid, j a wall particle
                            a, d, xs = fluid_from_wall(m[j], rho[i], rho[j], P[i], P[j], xij, vij,
                                                       vsub(row(v, i, like), row(v_visc, j, like)), F, w, r, r2,
                                                       inv_r2eta, visc, law, k, corr, i)
                            a_i = vadd(a_i, a)
                            d_i += d
                            if has_xsph:
                                xs_i = vadd(xs_i, xs)
                            mu_i = max(mu_i, mu)
                            if k.wall_continuity:
                                drho[j] += wall_from_fluid(m[i], vscale(-1.0, xij), vscale(-1.0, vij), F)
                                if keep_mu:
                                    mu_max[j] = max(mu_max[j], mu)
                            if keep_load:
                                sub_row(load, j, vscale(m[i], a))
                        else:
                            # i a wall particle, j fluid
                            x_ji = vscale(-1.0, xij)
                            v_ji = vscale(-1.0, vij)
                            a, d, xs = fluid_from_wall(m[i], rho[j], rho[i], P[j], P[i], x_ji, v_ji,
                                                       vsub(row(v, j, like), row(v_visc, i, like)), F, w, r, r2,
                                                       inv_r2eta, visc, law, k, corr, j)
                            add_row(acc, j, a)
                            drho[j] += d
                            if has_xsph:
                                add_row(dx_xsph, j, xs)
                            if keep_mu:
                                mu_max[j] = max(mu_max[j], mu)  # read for fluid particles only
                            c_mu = max(c_mu, c[j] + mu)
                            if k.wall_continuity:
                                d_i += wall_from_fluid(m[j], xij, vij, F)
                                mu_i = max(mu_i, mu)
                            if keep_load:
                                load_i = vsub(load_i, vscale(m[j], a))
                add_row(acc, i, a_i)
                drho[i] += d_i
                if has_xsph:
                    add_row(dx_xsph, i, xs_i)
                if keep_load and not fluid_i:
                    add_row(load, i, load_i)
                if fluid_i:
                    if keep_mu and mu_i > mu_max[i]:
                        mu_max[i] = mu_i
                    c_mu = max(c_mu, c[i] + mu_i)
    return c_mu


@njit(cache=True, error_model="numpy", inline="always")
def _strip_range(cell_start, slab, width, ncx, s):
    """The positions ``lo:hi`` of ``order`` of strip ``s``'s particles: cells are numbered slab
    by slab (``slab`` cells with the same first-axis index: a 2D grid column)."""
    return cell_start[s * width * slab], cell_start[min((s + 1) * width, ncx) * slab]


@njit(cache=True, error_model="numpy")
def _balance(cell_start, slab, width, ncx, nstrips, colour, nthreads, bounds):
    """Split the strips of one colour (colour, colour + 2, …) into ``nthreads`` runs of
    consecutive strips holding about equal numbers of particles: ``bounds[t]:bounds[t+1]``
    are thread t's strip numbers k (strip colour + 2k) (:func:`_strip_range`)."""
    count = (nstrips - colour + 1) // 2
    total = 0
    for k in range(count):
        lo, hi = _strip_range(cell_start, slab, width, ncx, colour + 2 * k)
        total += hi - lo
    bounds[0] = 0
    t = 1
    acc = 0
    for k in range(count):
        lo, hi = _strip_range(cell_start, slab, width, ncx, colour + 2 * k)
        acc += hi - lo
        while t < nthreads and acc * nthreads >= t * total:
            bounds[t] = k + 1
            t += 1
    while t <= nthreads:
        bounds[t] = count
        t += 1


@njit(cache=True, error_model="numpy")
def _share(cell_start, slab, width, ncx, nstrips, colour, nthreads, owner, pair_start):
    """With a pair list: the strips of one colour dealt to ``nthreads`` threads by their work
    (particles plus pairs, which the list counts exactly), the largest first, each to the thread
    with the least so far (Graham's 1969 longest-processing-time rule): ``owner[k]`` is the thread
    of strip colour + 2k.  Strips of one colour never write to the same particle, so any deal is
    race free and gives the same sums.  Why not runs of consecutive strips (:func:`_balance`): the
    walls of a 3D tank hold half the particles and few pairs (measured: the docs' performance page,
    "Pair loop").
    """
    count = (nstrips - colour + 1) // 2
    work = np.empty(count, np.int64)
    for k in range(count):
        lo, hi = _strip_range(cell_start, slab, width, ncx, colour + 2 * k)
        work[k] = (hi - lo) + (pair_start[hi] - pair_start[lo])
    load = np.zeros(nthreads, np.int64)
    for k in np.argsort(-work, kind="mergesort"):
        t = np.argmin(load)
        owner[k] = t
        load[t] += work[k]


@njit(cache=True, fastmath=True, parallel=True, error_model="numpy")
def _pair_rates(x, v, v_visc, rho, p, c, m, h, kind, cell_start, order, like, reach, k, gravity, law,
                acc, drho, dx_xsph, mu_max, load, work, nthreads, corr, pair_start, pair_j):
    """:func:`compute_rates` on ``nthreads`` threads (the Numba thread count)."""
    n = x.shape[0]
    ncx = like[0]
    slab = slab_cells(like)  # cells per slab of the first axis (a 2D grid column)
    P = work[:, 0]
    V = work[:, 1]
    has_xsph = k.eps_xsph > 0.0  # else dx_xsph may be empty
    keep_mu = mu_max.shape[0] > 0
    keep_load = load.shape[0] > 0
    for i in prange(n):
        set_row(acc, i, vzero(like))
        drho[i] = 0.0
        if has_xsph:
            set_row(dx_xsph, i, vzero(like))
        if keep_mu:
            mu_max[i] = 0.0
        if keep_load:
            set_row(load, i, vzero(like))
        P[i] = pressure_over_rho2(p[i], rho[i])
        V[i] = m[i] / rho[i]
    width = max(reach, 1)
    nstrips = (ncx + width - 1) // width
    bounds = np.empty(nthreads + 1, np.int64)
    owner = np.empty((nstrips + 1) // 2, np.int64)  # the thread of each strip of a colour
    c_mu = np.zeros(nthreads)  # per thread: no shared write
    for colour in range(2):
        count = (nstrips - colour + 1) // 2
        if pair_start.shape[0] > 0:
            _share(cell_start, slab, width, ncx, nstrips, colour, nthreads, owner, pair_start)
        else:
            _balance(cell_start, slab, width, ncx, nstrips, colour, nthreads, bounds)
            for t in range(nthreads):
                owner[bounds[t]:bounds[t + 1]] = t
        for t in prange(nthreads):
            for s_k in range(count):
                if owner[s_k] != t:
                    continue
                s = colour + 2 * s_k
                c_mu[t] = max(c_mu[t], _strip_pairs(s * width, min((s + 1) * width, ncx), x, v, v_visc, rho, c, m,
                                                    h, kind, P, V, cell_start, order, like, reach, k, gravity,
                                                    law, acc, drho, dx_xsph, mu_max, load, corr, pair_start,
                                                    pair_j))
    a_max = 0.0
    c_max = 0.0  # a fluid particle without neighbours: c + 0
    for i in prange(n):
        if kind[i] == FLUID:
            a = vadd(row(acc, i, like), gravity)
            set_row(acc, i, a)
            a_max = max(a_max, math.sqrt(vdot(a, a)))
            c_max = max(c_max, c[i])
        else:
            set_row(acc, i, vzero(like))
            if has_xsph:
                set_row(dx_xsph, i, vzero(like))
            if keep_mu:
                mu_max[i] = 0.0
    return a_max, max(c_max, c_mu.max())


_NO_PAIRS = (np.zeros(0, np.int64), np.zeros(0, INDEX_DTYPE))  # no pair list: the cells' candidates
_NO_CORRECTIONS = np.zeros((0, CORRECTIONS_WIDTH))  # what the pair terms read when neither is on


def _corrections(x, rho, m, h, kind, grid, constants, corr):
    """The renormalisation the pair terms read (Antuono et al.'s diffusion, Bonet & Lok's
    correction), into ``corr`` (allocated when None or of another length); an empty array when
    neither is on."""
    if constants.diffusion != DIFFUSION_ANTUONO and constants.kgc == KGC_NONE:
        return _NO_CORRECTIONS
    shape = (x.shape[0], width(x.shape[1]))
    if corr is None or corr.shape != shape:
        corr = np.empty(shape)
    corrections(x, rho, m, h, kind, grid, constants.kid, math.sqrt(constants.support2), corr,
                constants.symmetrize_max)
    return corr


def compute_rates(x, v, v_visc, rho, p, c, m, h, kind, grid, constants: PairConstants, gravity, law,
                  acc, drho, dx_xsph, mu_max, load=None, work=None, corr=None, pairs=None):
    """Fill ``acc`` (N, dim) [m/s²], ``drho`` [kg/m³/s], ``dx_xsph`` (N, dim) [m/s] and ``mu_max``
    (max_j |h·v_ij·x_ij/(r² + η²)|, for the CFL limit of Monaghan 1992), and, when ``load`` is an
    (N, dim) array, the force of the fluid on each wall particle [N/m in 2D], visiting each pair
    once (both particles get their share: half the kernel and distance work).

    Same terms as :func:`compute_rates_gather`.  Race-free in parallel by colouring: cell columns
    are cut into strips ``reach`` wide, and a pair found from strip s touches only s and s + 1, so
    even strips run at once, then odd ones; threads take strips by their particles
    (:func:`_balance`) or, with a pair list, by particles and pairs (:func:`_share`).  ``work``
    (N, 2) holds per-particle p/ρ² and m/ρ.  ``acc`` includes gravity for fluid particles; wall
    particles get zero.  ``dx_xsph``, ``mu_max`` and ``load`` may be empty (not wanted).

    Returns ``(a_max, cmu_max)``: the largest |a| and c_i + μ_max,i over the fluid, from which the
    adaptive step is exact when h is uniform (``mu_max`` may then be empty).  ``pairs``, a
    :class:`~sloshsph.physics.pair_list.PairList` valid for ``x``: its pairs are visited instead of
    the cells' candidates.  Why each choice: the docs' "Design" page, "Pair loop".
    """
    if constants.eps_xsph > 0.0 and dx_xsph.shape[0] != x.shape[0]:
        raise ValueError("compute_rates: XSPH needs dx_xsph of shape (N, dim)")
    if work is None:
        work = np.empty((x.shape[0], 2))
    if load is None:
        load = np.zeros((0, x.shape[1]))
    corr = _corrections(x, rho, m, h, kind, grid, constants, corr)
    if pairs is None:
        cell_of, cell_start, order, like, reach = grid.arrays()
        pair_start, pair_j = _NO_PAIRS
    else:
        cell_of, cell_start, order, like, reach = pairs.grid.arrays()
        pair_start, pair_j = pairs.start, pairs.pairs
    return _pair_rates(x, v, v_visc, rho, p, c, m, h, kind, cell_start, order, like, reach, constants,
                       tuple(gravity), law, acc, drho, dx_xsph, mu_max, load, work, get_num_threads(), corr,
                       pair_start, pair_j)


# --------------------------------------------------------------------------------------------
@njit(cache=True, error_model="numpy", fastmath=True, parallel=True)
def _summation(x, rho, m, h, kind, cell_of, cell_start, order, like, reach, kid, support, symmetrize_max, out):
    n = x.shape[0]
    dim = len(like)
    support2 = support * support
    for i in prange(n):
        if kind[i] != FLUID:
            out[i] = rho[i]
            continue
        w0, _ = kernel_w_dw(kid, 0.0, h[i], dim)
        num = m[i] * w0
        den = m[i] / rho[i] * w0
        x_i = row(x, i, like)
        for part in range(block_slices(like, reach)):
            start, stop = block_slice(cell_of[i], part, like, cell_start, reach)
            for kk in range(start, stop):
                j = order[kk]
                if j == i:
                    continue
                xij = vsub(x_i, row(x, j, like))
                r2 = vdot(xij, xij)
                hij = pair_smoothing_length(h[i], h[j], symmetrize_max)
                if r2 >= support2 * hij * hij:
                    continue
                w, _ = kernel_w_dw(kid, math.sqrt(r2), hij, dim)
                num += m[j] * w
                den += m[j] / rho[j] * w
        out[i] = num / den


def summation_density(x, rho, m, h, kind, grid, kid, support, symmetrize_max, out) -> None:
    """Shepard-normalised summation density of fluid particles (Colagrossi & Landrini 2003)
    into ``out``: ``ρ_i = Σ_j m_j W_ij / Σ_j (m_j/ρ_j) W_ij`` over all neighbours including
    ``i`` and the walls; the normalisation removes the kernel deficiency at the free surface
    and walls.  Wall entries are copied unchanged."""
    _summation(x, rho, m, h, kind, *grid.arrays(), kid, support, symmetrize_max, out)
