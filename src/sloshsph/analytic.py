"""Analytical references for sloshing in a 2D rectangular tank (linear potential flow).

Tank length L, depth h, gravity g; tank-frame x from the left wall, y up from the bottom.

* Natural frequencies (Faltinsen & Timokha 2009, eq. 4.6): ω_n² = g·k_n·tanh(k_n·h),
  k_n = nπ/L.
* Steady forced sway x_T(t) = A·sin(ωt) (Faltinsen 1978; Faltinsen & Timokha 2009 §5.4):
  with the inertial-frame potential φ = ẋ_T·(x − L/2) + Σ_n β_n(t)·cos(k_n x)·cosh(k_n y)/cosh(k_n h)
  the linear free-surface condition gives β̈_n + ω_n² β_n = c_n·A·ω³·cos(ωt), with
  c_n = −4L/(n²π²) for odd n (the cosine series of x − L/2) and 0 for even n.  Hence the
  steady response

      ζ(x, t) = (A ω²/g) sin(ωt) Σ_n c_n cos(k_n x) ω_n²/(ω_n² − ω²)
      p_d(x, y, t) = ρ A ω² sin(ωt) [(x − L/2) + Σ_n c_n cos(k_n x) ω²/(ω_n² − ω²)
                                      · cosh(k_n y)/cosh(k_n h)]

  ζ the free-surface elevation, p_d the pressure minus the hydrostatic ρg(h − y).
"""

from __future__ import annotations

import math

import numpy as np


def natural_frequency(length: float, depth: float, mode: int = 1, g: float = 9.81) -> float:
    """ω_n [rad/s] of mode n (Faltinsen & Timokha 2009)."""
    k = mode * math.pi / length
    return math.sqrt(g * k * math.tanh(k * depth))


def box_natural_frequency(length: float, breadth: float, depth: float, m: int, n: int, g: float = 9.81) -> float:
    """ω_mn [rad/s] of mode (m, n) of a rectangular box L × B filled to ``depth``:
    ω² = g·k·tanh(k·h), k² = (mπ/L)² + (nπ/B)² (Faltinsen & Timokha 2009, §4.3)."""
    k = math.hypot(m * math.pi / length, n * math.pi / breadth)
    return math.sqrt(g * k * math.tanh(k * depth))


def _modes(length, depth, omega, g, n_max):
    for n in range(1, n_max + 1, 2):
        k = n * math.pi / length
        wn2 = g * k * math.tanh(k * depth)
        yield n, k, wn2, -4.0 * length / (n * n * math.pi * math.pi)


def sway_elevation_amplitude(x: float, length: float, depth: float, amplitude: float, omega: float,
                             g: float = 9.81, n_max: int = 199) -> float:
    """Signed amplitude of ζ(x, t) = Z·sin(ωt) for sway A·sin(ωt) [m]."""
    total = sum(c * math.cos(k * x) * wn2 / (wn2 - omega ** 2)
                for _, k, wn2, c in _modes(length, depth, omega, g, n_max))
    return amplitude * omega ** 2 / g * total


def sway_pressure_amplitude(x: float, y: float, length: float, depth: float, amplitude: float,
                            omega: float, rho: float = 1000.0, g: float = 9.81, n_max: int = 199) -> float:
    """Signed amplitude of the dynamic pressure p_d(x, y, t) = P·sin(ωt) for sway A·sin(ωt) [Pa]."""
    total = (x - 0.5 * length) + sum(
        c * math.cos(k * x) * omega ** 2 / (wn2 - omega ** 2) * math.cosh(k * y) / math.cosh(k * depth)
        for _, k, wn2, c in _modes(length, depth, omega, g, n_max))
    return rho * amplitude * omega ** 2 * total


def fit_harmonics(t: np.ndarray, signal: np.ndarray, omegas: list[float], mean: bool = False):
    """Least-squares ``signal ≈ c + Σ (a_k sin ω_k t + b_k cos ω_k t)``: returns [(a_k, b_k)],
    or (c, [(a_k, b_k)]) with ``mean``."""
    columns = [np.ones_like(t)]
    for w in omegas:
        columns += [np.sin(w * t), np.cos(w * t)]
    coef = np.linalg.lstsq(np.column_stack(columns), signal, rcond=None)[0]
    pairs = [(coef[1 + 2 * k], coef[2 + 2 * k]) for k in range(len(omegas))]
    return (coef[0], pairs) if mean else pairs


def damping_ratio(t: np.ndarray, q: np.ndarray) -> float | None:
    """Damping ratio ζ of a free decay q(t) about 0 from its logarithmic decrement over the
    decay (e.g. Chopra 2012, §2.2.4): with the n + 1 successive positive peaks p_0 … p_n,
    δ = ln(p_0/p_n)/n and ζ = δ/sqrt(4π² + δ²).  Peaks are the local maxima of q above 0; the
    decay is taken from the largest peak on, while the peaks still fall.  None with fewer than
    two peaks."""
    q = np.asarray(q, float)
    if q.size < 3:
        return None
    inner = q[1:-1]
    peaks = np.nonzero((inner > q[:-2]) & (inner >= q[2:]) & (inner > 0.0))[0] + 1
    if peaks.size < 2:
        return None
    values = q[peaks]
    start = int(np.argmax(values))
    values = values[start:]
    end = 1
    while end < values.size and values[end] < values[end - 1]:
        end += 1
    values = values[:end]
    if values.size < 2:
        return None
    delta = math.log(values[0] / values[-1]) / (values.size - 1)
    return delta / math.sqrt(4.0 * math.pi ** 2 + delta ** 2)
