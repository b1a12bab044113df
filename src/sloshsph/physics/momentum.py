"""Momentum terms of one pair, written once: the pair loop, its gather reference and the
wall-force series all call these (Numba inlines them).  Each returns the scalar factor that
multiplies a vector; ``x_ij = x_i − x_j``, ``v_ij = v_i − v_j``, ``F = (1/r)·dW/dr`` so that
``∇_i W_ij = F·x_ij``.

    dv_i/dt = −Σ_j m_j (p_i/ρ_i² + p_j/ρ_j² + Π_ij) ∇_i W_ij + Σ_j m_j λ_ij v_ij + g  [+ walls]
"""

from numba import njit


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def pressure_over_rho2(p, rho):
    """``p/ρ²``: one particle's half of the symmetric pressure gradient (Monaghan 1992)."""
    return p / (rho * rho)


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def viscosity_mu(h_ij, vdotx, inv_r2eta):
    """μ_ij = h·v_ij·x_ij/(r² + η²) (Monaghan 1992), ``inv_r2eta`` = 1/(r² + η²), η² = 0.01h²;
    its largest magnitude also bounds the time step."""
    return h_ij * vdotx * inv_r2eta


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def artificial_viscosity(mu, c_sum, rho_sum, alpha, beta):
    """Π_ij of Monaghan (1992): (−α·c̄_ij·μ_ij + β·μ_ij²)/ρ̄_ij when the pair approaches
    (μ_ij < 0), else 0 — written from the sums ``c_i + c_j`` and ``ρ_i + ρ_j`` and without a
    branch on the sign (in disordered flow it is random): with μ⁻ = min(μ, 0),
    Π = (−α·(c_i + c_j)·μ⁻ + 2β·μ⁻²)/(ρ_i + ρ_j)."""
    mu_in = min(mu, 0.0)
    return (-alpha * c_sum * mu_in + 2.0 * beta * mu_in * mu_in) / rho_sum


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def pressure_factor(P_i, P_j, visc):
    """``p_i/ρ_i² + p_j/ρ_j² + Π_ij`` (from P = p/ρ², :func:`pressure_over_rho2`): particle i
    receives −m_j·factor·∇_i W_ij, particle j the opposite share m_i·factor·∇_i W_ij."""
    return P_i + P_j + visc


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def riemann_pressure_factor(p_i, p_j, rho_i, rho_j, du, c0, eta, limited):
    """``2·P*/(ρ_i·ρ_j)``: the pressure term of the Riemann-solver SPH of Zhang, Hu & Adams
    (2017), which replaces ``p_i/ρ_i² + p_j/ρ_j² + Π_ij`` (particle i receives
    −m_j·factor·∇_i W_ij, as :func:`pressure_factor`).  P* is the interface pressure of the
    linearised one-dimensional Riemann problem along the pair's line, left state i, right
    state j (their eqs. 7 and 10):

        P* = (p_i + p_j)/2 + ρ̄·β·(U_L − U_R)/2,  ρ̄ = (ρ_i + ρ_j)/2,

    with ``du`` = U_L − U_R = −v_ij·x_ij/r (positive when the pair approaches).  ``limited``:
    their low-dissipation limiter (eq. 11) β = min(η·max(U_L − U_R, 0), c0) — no dissipation
    in expansion, less than the full β = c0 (``limited`` false) in weak compression."""
    if limited:
        beta = min(eta * max(du, 0.0), c0)
    else:
        beta = c0
    p_star = 0.5 * (p_i + p_j) + 0.25 * (rho_i + rho_j) * beta * du
    return 2.0 * p_star / (rho_i * rho_j)


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def laminar_factor(nu, F, r2, inv_r2eta, rho_sum):
    """λ_ij of the laminar viscosity of Morris et al. (1997) in the form of Lo & Shao (2002):
    ``4ν·(x_ij·∇_i W_ij)/((ρ_i + ρ_j)(r² + η²))``, x_ij·∇_i W_ij = F·r²; particle i receives
    m_j·λ_ij·v_ij (with a wall's no-slip image velocity in v_ij where it has one)."""
    return 4.0 * nu * F * r2 * inv_r2eta / rho_sum


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def xsph_weight(eps, w, rho_sum):
    """ε·W_ij/ρ̄_ij of XSPH (Monaghan 1989): δx_i = −ε Σ_j (m_j/ρ̄_ij)·v_ij·W_ij, so particle i
    receives −m_j·weight·v_ij."""
    return eps * w / (0.5 * rho_sum)
