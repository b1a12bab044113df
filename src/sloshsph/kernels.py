"""Smoothing kernels in 2D and 3D and their registry.

Every kernel is a function of ``r``, ``h`` and the dimension ``dim`` of the space;
:func:`kernel_w_dw` returns ``W`` and ``dW/dr`` (≤ 0).  The registry maps the case-file name
to a :class:`Kernel` record whose integer ``kid`` selects the branch inside the Numba loops
(one predictable branch per pair: Numba cannot cache functions that take other compiled
functions as arguments).  Inside a loop ``dim`` is a compile-time constant (the length of a
tuple, see :mod:`sloshsph.vectors`), so the normalisation's branch costs nothing.

Normalisations σ_d (W = σ_d·f(q)/h^d):

* cubic spline (Monaghan & Lattanzio 1985): 10/(7π) in 2D, 1/π in 3D; support 2h
* Wendland C2 (Wendland 1995; the forms DualSPHysics uses, Crespo et al. 2015): 7/(4π) in 2D,
  21/(16π) in 3D; support 2h
* Gaussian (Liu & Liu 2003): 1/π in 2D, 1/π^(3/2) in 3D; truncated at 3h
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

    def normalisation(self, dim: int) -> float:
        """σ_d of W = σ_d·f(q)/h^d in ``dim`` dimensions (2 or 3)."""
        return _NORM[(self.kid, dim)]


KERNELS: dict[str, Kernel] = {
    "cubic_spline": Kernel("cubic_spline", CUBIC_SPLINE, 2.0, "Monaghan & Lattanzio (1985)"),
    "wendland_c2": Kernel("wendland_c2", WENDLAND_C2, 2.0, "Wendland (1995)"),
    "gaussian": Kernel("gaussian", GAUSSIAN, 3.0, "Liu & Liu (2003)"),
}

_CUBIC_NORM = 10.0 / (7.0 * math.pi)
_WENDLAND_NORM = 7.0 / (4.0 * math.pi)
_GAUSS_NORM = 1.0 / math.pi
_CUBIC_NORM_3D = 1.0 / math.pi
_WENDLAND_NORM_3D = 21.0 / (16.0 * math.pi)
_GAUSS_NORM_3D = 1.0 / math.pi ** 1.5
_NORM = {(CUBIC_SPLINE, 2): _CUBIC_NORM, (WENDLAND_C2, 2): _WENDLAND_NORM, (GAUSSIAN, 2): _GAUSS_NORM,
         (CUBIC_SPLINE, 3): _CUBIC_NORM_3D, (WENDLAND_C2, 3): _WENDLAND_NORM_3D, (GAUSSIAN, 3): _GAUSS_NORM_3D}


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def _sigma(norm_2d, norm_3d, inv_h, dim):
    """σ_d/h^d: the 2D normalisation times 1/h², or the 3D one times 1/h³."""
    if dim == 3:
        return norm_3d * (inv_h * inv_h * inv_h)
    return norm_2d * (inv_h * inv_h)


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def _sigma_ordered(norm_2d, norm_3d, inv_h, dim):
    """:func:`_sigma` multiplied from the left, σ_d·(1/h)·(1/h)…, the order the pair loop's
    Wendland form has always used (its results are kept to the last bit)."""
    if dim == 3:
        return norm_3d * inv_h * inv_h * inv_h
    return norm_2d * inv_h * inv_h


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def kernel_w_dw_inv(kid, r, inv_h, dim):
    """``(W, dW/dr)`` of kernel ``kid`` in ``dim`` dimensions at distance ``r`` given ``1/h``
    (zero outside the support); the hot loops call this form to avoid divisions."""
    q = r * inv_h
    if kid == WENDLAND_C2:
        if q >= 2.0:
            return 0.0, 0.0
        sigma = _sigma(_WENDLAND_NORM, _WENDLAND_NORM_3D, inv_h, dim)
        t = 1.0 - 0.5 * q
        t3 = t * t * t
        return sigma * t3 * t * (2.0 * q + 1.0), -sigma * inv_h * 5.0 * q * t3
    if kid == CUBIC_SPLINE:
        sigma = _sigma(_CUBIC_NORM, _CUBIC_NORM_3D, inv_h, dim)
        if q < 1.0:
            return sigma * (1.0 - 1.5 * q * q + 0.75 * q * q * q), sigma * inv_h * (-3.0 * q + 2.25 * q * q)
        if q < 2.0:
            t = 2.0 - q
            return sigma * 0.25 * t * t * t, -sigma * inv_h * 0.75 * t * t
        return 0.0, 0.0
    # Gaussian
    if q >= 3.0:
        return 0.0, 0.0
    w = _sigma(_GAUSS_NORM, _GAUSS_NORM_3D, inv_h, dim) * math.exp(-q * q)
    return w, -2.0 * q * inv_h * w


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def kernel_w_f_inv(kid, r, inv_h, dim):
    """``(W, F)`` with ``F = (1/r)·dW/dr`` (so ∇_i W_ij = F·x_ij), given ``1/h``.  For the
    Wendland C2 kernel F needs no division: dW/dr = −5σ q t³/h and q/r = 1/h give
    F = −5σ t³/h² (t = 1 − q/2)."""
    if kid == WENDLAND_C2:
        q = r * inv_h
        if q >= 2.0:
            return 0.0, 0.0
        sigma = _sigma_ordered(_WENDLAND_NORM, _WENDLAND_NORM_3D, inv_h, dim)
        t = 1.0 - 0.5 * q
        t3 = t * t * t
        return sigma * t3 * t * (2.0 * q + 1.0), -5.0 * sigma * inv_h * inv_h * t3
    w, dw = kernel_w_dw_inv(kid, r, inv_h, dim)
    return w, dw / r


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def kernel_w_dw(kid, r, h, dim):
    """Return ``(W(r, h), dW/dr(r, h))`` of kernel ``kid`` in ``dim`` dimensions (zero outside
    the support)."""
    return kernel_w_dw_inv(kid, r, 1.0 / h, dim)


@njit(cache=True, error_model="numpy", inline="always")
def pair_smoothing_length(h_i, h_j, symmetrize_max):
    """h_ij of a pair: the mean (h_i + h_j)/2 (Liu & Liu 2003) or the larger of the two (the
    thesis' SMCS, ``sph.symmetrization = "max"``)."""
    return max(h_i, h_j) if symmetrize_max else 0.5 * (h_i + h_j)


@njit(cache=True, error_model="numpy")
def kernel_values(kid, r, h, dim=2):
    """Vectorised helper for tests and probes: W and dW/dr over an array of distances."""
    w = np.empty_like(r)
    dw = np.empty_like(r)
    for k in range(r.size):
        w[k], dw[k] = kernel_w_dw(kid, r[k], h, dim)
    return w, dw
