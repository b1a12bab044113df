"""Density rate terms."""

from numba import njit


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def continuity_term(m_j, dvx, dvy, gradx, grady):
    """``m_j·v_ij·∇_i W_ij``: one pair's share of dρ_i/dt (Monaghan 1992)."""
    return m_j * (dvx * gradx + dvy * grady)


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def density_diffusion_term(rho_i, rho_j, m_j, r, r2, dwdr, eta2, hij, c0, delta,
                           hydrostatic_diff):
    """δ-SPH diffusion of one fluid pair (Molteni & Colagrossi 2009).

    ``2δ·h·c0·V_j·[(ρ_j − ρ_i) − ρ^H_ji]·F_ij·r²/(r² + η²)`` with ``F_ij = −(1/r)dW/dr``.
    ``hydrostatic_diff`` is ρ^H_ji for the Fourtakas et al. (2019) variant, 0 for Molteni's.
    Since ``F_ij·r² = −r·dW/dr`` the term is evaluated as ``−r·dW/dr``.
    """
    return (2.0 * delta * hij * c0 * (m_j / rho_j) * ((rho_j - rho_i) - hydrostatic_diff)
            * (-r * dwdr) / (r2 + eta2))


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def hydrostatic_density_difference(x, rho0, inv_gamma):
    """ρ^H_ji = ρ0{[1 + x]^(1/γ) − 1}, x = ρ0·g·(x_j − x_i)/B (Fourtakas et al. 2019), by its
    binomial series to third order: |x| = ρ0·g·Δy/B is ~1e-3 across a kernel (c0 ≥ 10 u_max),
    so the error (~x⁴) is far below round-off of ρ while a ``pow`` per pair cost a third of
    the pair loop."""
    a = inv_gamma
    return rho0 * a * x * (1.0 + (a - 1.0) * x * (0.5 + (a - 2.0) * x / 6.0))
