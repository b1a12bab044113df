"""Density rate terms of one pair, written once (see :mod:`sloshsph.physics.momentum`)."""

from numba import njit


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def continuity_rate(m_j, vdw):
    """``m_j·v_ij·∇_i W_ij`` (``vdw`` = v_ij·∇_i W_ij): one pair's share of dρ_i/dt
    (Monaghan 1992).  v_ji·∇_j W_ji is the same number, so j's share is m_i·vdw."""
    return m_j * vdw


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def diffusion_factor(delta_c0, h_ij, F, r2, inv_r2eta):
    """The δ-SPH factor of Molteni & Colagrossi (2009): ``2δ·h·c0·F_ij·r²/(r² + η²)`` with
    F_ij = −(1/r)·dW/dr = −F; particle i receives factor·V_j·[(ρ_j − ρ_i) − ρ^H_ji]."""
    return 2.0 * delta_c0 * h_ij * (-F * r2) * inv_r2eta


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def hydrostatic_differences(arg, rho0, inv_gamma, series_1, series_2):
    """(ρ^H_ji, ρ^H_ij) of Fourtakas et al. (2019): ρ^H_ji = ρ0{[1 + x]^(1/γ) − 1} with
    x = ``arg`` = ρ0·g·x_ji/B, and ρ^H_ij its value at −x.  By the binomial series to third
    order, ρ0·a·x·(1 + s1·x + s2·x²), a = 1/γ, s1 = (a − 1)/2, s2 = (a − 1)(a − 2)/6 (``series_1``,
    ``series_2``): |x| = ρ0·g·Δy/B is ~1e-3 across a kernel (c0 ≥ 10·u_max), so the error (~x⁴)
    is far below round-off of ρ while a ``pow`` per pair cost a third of the pair loop; the
    values at ±x share the odd and even parts of the series."""
    u = rho0 * inv_gamma * arg
    odd = series_1 * arg
    even = 1.0 + series_2 * arg * arg
    return u * (even + odd), -u * (even - odd)


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def riemann_continuity(rho_i, V_j, vdw, dp, dwdr, inv_rho_c):
    """One pair's share of dρ_i/dt in the Riemann-solver SPH of Zhang, Hu & Adams (2017, eq. 8):
    2ρ_i·V_j·(v_i − v*)·∇_i W_ij, v* = v̄ + (p_i − p_j)/(2ρ̄c0)·e_ij the Riemann velocity
    (e_ij = −x_ij/r), which is ``ρ_i·V_j·[v_ij·∇_i W + (p_i − p_j)·(dW/dr)/(ρ̄·c0)]`` with
    ``vdw`` = v_ij·∇_i W, ``dp`` = p_i − p_j, ``dwdr`` = dW/dr (< 0) and ``inv_rho_c`` = 1/(ρ̄·c0).
    The second part is the solver's own density diffusion (a flux: j's share has −dp)."""
    return rho_i * V_j * (vdw + dp * dwdr * inv_rho_c)
