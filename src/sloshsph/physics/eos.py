"""Tait equation of state (Batchelor 1967; Monaghan 1994).

``p = B[(ρ/ρ0)^γ − 1]``, ``B = ρ0·c0²/γ``, sound speed ``c = c0·(ρ/ρ0)^((γ−1)/2)``.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange


def tait_b(rho0: float, c0: float, gamma: float) -> float:
    """Stiffness B = ρ0·c0²/γ [Pa]."""
    return rho0 * c0 * c0 / gamma


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def tait_pressure(rho, rho0, b, gamma):
    """Pressure [Pa] of density ``rho`` [kg/m³]."""
    return b * ((rho / rho0) ** gamma - 1.0)


@njit(cache=True, error_model="numpy", fastmath=True)
def tait_density(p, rho0, b, gamma):
    """Inverse of :func:`tait_pressure`: density [kg/m³] of pressure ``p`` [Pa]."""
    return rho0 * (1.0 + p / b) ** (1.0 / gamma)


@njit(cache=True, error_model="numpy", fastmath=True, parallel=True)
def update_pressure(rho, p, c, rho0, b, gamma, c0):
    """Fill ``p`` and ``c`` (sound speed) from ``rho`` for every particle."""
    exponent = 0.5 * (gamma - 1.0)
    if gamma == 7.0:  # water's γ by multiplications: two `pow` per particle were ~5 % of a step
        inv_rho0 = 1.0 / rho0
        for i in prange(rho.size):
            ratio = rho[i] * inv_rho0
            r3 = ratio * ratio * ratio
            p[i] = b * (r3 * r3 * ratio - 1.0)
            c[i] = c0 * r3
        return
    for i in prange(rho.size):
        ratio = rho[i] / rho0
        p[i] = b * (ratio ** gamma - 1.0)
        c[i] = c0 * ratio ** exponent


def hydrostatic_density(depth: np.ndarray, rho0: float, g: float, b: float, gamma: float) -> np.ndarray:
    """ρ(depth) = ρ0·[1 + ρ0·g·depth/B]^(1/γ): the density whose Tait pressure is ρ0·g·depth."""
    return rho0 * (1.0 + rho0 * g * np.maximum(depth, 0.0) / b) ** (1.0 / gamma)
