"""Smoothing kernels in 2D and their registry.

Every kernel is a function of ``r`` and ``h``; :func:`kernel_w_dw` returns ``W`` and
``dW/dr`` (≤ 0).  The registry maps the case-file name to a :class:`Kernel` record whose
integer ``kid`` selects the branch inside the Numba loops (one predictable branch per pair:
Numba cannot cache functions that take other compiled functions as arguments).

Normalisations (2D):

* cubic spline (Monaghan & Lattanzio 1985): σ = 10/(7πh²), support 2h
* Wendland C2 (Wendland 1995; 2D form as in DualSPHysics): σ = 7/(4πh²), support 2h
* Gaussian (Liu & Liu 2003): σ = 1/(πh²), truncated at 3h
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

CUBIC_SPLINE, WENDLAND_C2, GAUSSIAN = 0, 1, 2


@dataclass(frozen=True)
class Kernel:
    name: str
    kid: int
    support: float  # support radius in units of h
    reference: str


KERNELS: dict[str, Kernel] = {
    "cubic_spline": Kernel("cubic_spline", CUBIC_SPLINE, 2.0, "Monaghan & Lattanzio (1985)"),
    "wendland_c2": Kernel("wendland_c2", WENDLAND_C2, 2.0, "Wendland (1995)"),
    "gaussian": Kernel("gaussian", GAUSSIAN, 3.0, "Liu & Liu (2003)"),
}

_CUBIC_NORM = 10.0 / (7.0 * math.pi)
_WENDLAND_NORM = 7.0 / (4.0 * math.pi)
_GAUSS_NORM = 1.0 / math.pi


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def kernel_w_dw_inv(kid, r, inv_h):
    """``(W, dW/dr)`` of kernel ``kid`` at distance ``r`` given ``1/h`` (zero outside the
    support); the hot loops call this form to avoid divisions."""
    q = r * inv_h
    inv_h2 = inv_h * inv_h
    if kid == WENDLAND_C2:
        if q >= 2.0:
            return 0.0, 0.0
        sigma = _WENDLAND_NORM * inv_h2
        t = 1.0 - 0.5 * q
        t3 = t * t * t
        return sigma * t3 * t * (2.0 * q + 1.0), -sigma * inv_h * 5.0 * q * t3
    if kid == CUBIC_SPLINE:
        sigma = _CUBIC_NORM * inv_h2
        if q < 1.0:
            return sigma * (1.0 - 1.5 * q * q + 0.75 * q * q * q), sigma * inv_h * (-3.0 * q + 2.25 * q * q)
        if q < 2.0:
            t = 2.0 - q
            return sigma * 0.25 * t * t * t, -sigma * inv_h * 0.75 * t * t
        return 0.0, 0.0
    # Gaussian
    if q >= 3.0:
        return 0.0, 0.0
    w = _GAUSS_NORM * inv_h2 * math.exp(-q * q)
    return w, -2.0 * q * inv_h * w


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def kernel_w_f_inv(kid, r, inv_h):
    """``(W, F)`` with ``F = (1/r)·dW/dr`` (so ∇_i W_ij = F·x_ij), given ``1/h``.  For the
    Wendland C2 kernel F needs no division: dW/dr = −5σ q t³/h and q/r = 1/h give
    F = −5σ t³/h² (t = 1 − q/2)."""
    if kid == WENDLAND_C2:
        q = r * inv_h
        if q >= 2.0:
            return 0.0, 0.0
        sigma = _WENDLAND_NORM * inv_h * inv_h
        t = 1.0 - 0.5 * q
        t3 = t * t * t
        return sigma * t3 * t * (2.0 * q + 1.0), -5.0 * sigma * inv_h * inv_h * t3
    w, dw = kernel_w_dw_inv(kid, r, inv_h)
    return w, dw / r


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def kernel_w_dw(kid, r, h):
    """Return ``(W(r, h), dW/dr(r, h))`` of kernel ``kid`` (zero outside the support)."""
    return kernel_w_dw_inv(kid, r, 1.0 / h)


@njit(cache=True, error_model="numpy", inline="always")
def pair_smoothing_length(h_i, h_j, symmetrize_max):
    """h_ij of a pair: the mean (h_i + h_j)/2 (Liu & Liu 2003) or the larger of the two (the
    thesis' SMCS, ``sph.symmetrization = "max"``)."""
    return max(h_i, h_j) if symmetrize_max else 0.5 * (h_i + h_j)


@njit(cache=True, error_model="numpy")
def kernel_values(kid, r, h):
    """Vectorised helper for tests and probes: W and dW/dr over an array of distances."""
    w = np.empty_like(r)
    dw = np.empty_like(r)
    for k in range(r.size):
        w[k], dw[k] = kernel_w_dw(kid, r[k], h)
    return w, dw
