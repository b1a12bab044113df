"""Momentum terms of one pair; each returns the scalar that multiplies a vector."""

from numba import njit


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def pressure_term(p_i, rho_i, p_j, rho_j):
    """``p_i/ρ_i² + p_j/ρ_j²`` of the symmetric pressure gradient (Monaghan 1992).

    The acceleration is ``−Σ_j m_j (p_i/ρ_i² + p_j/ρ_j² + Π_ij) ∇_i W_ij``.
    """
    return pressure_over_rho2(p_i, rho_i) + pressure_over_rho2(p_j, rho_j)


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def pressure_over_rho2(p, rho):
    """``p/ρ²``: one particle's half of :func:`pressure_term`."""
    return p / (rho * rho)


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def artificial_viscosity(vdotx, r2, hij, eta2, c_mean, rho_mean, alpha, beta):
    """Monaghan (1992) artificial viscosity Π_ij, and μ_ij for the time-step limit.

    ``μ_ij = h·v_ij·x_ij/(r² + η²)``; ``Π_ij = (−α·c̄·μ + β·μ²)/ρ̄`` when the pair approaches
    (``v_ij·x_ij < 0``), else 0.
    """
    mu = hij * vdotx / (r2 + eta2)
    if vdotx < 0.0:
        return (-alpha * c_mean * mu + beta * mu * mu) / rho_mean, mu
    return 0.0, mu


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def laminar_viscosity(m_j, rho_i, rho_j, nu, xdotgrad, r2, eta2):
    """Laminar viscosity of Morris et al. (1997), in the form of Lo & Shao (2002).

    Returns the factor multiplying ``v_ij``: ``m_j·4ν·(x_ij·∇_i W_ij)/((ρ_i + ρ_j)(r² + η²))``.
    """
    return m_j * 4.0 * nu * xdotgrad / ((rho_i + rho_j) * (r2 + eta2))


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def xsph_term(m_j, rho_i, rho_j, w):
    """XSPH weight ``(m_j/ρ̄_ij)·W_ij`` (Monaghan 1989): dx_i/dt = v_i − ε Σ_j weight·v_ij."""
    return m_j / (0.5 * (rho_i + rho_j)) * w
