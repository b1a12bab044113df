"""Lennard-Jones repulsive wall (Monaghan 1994).

    a_i += D·[(r0/r)^p1 − (r0/r)^p2]·x_ij / r²     for r < r0,  p1 = 12, p2 = 4.

``D`` is an acceleration × length [m²/s²] "of the order of g·H" (Monaghan 1994).  With
``D = "auto"`` it is ``strength·U²·(1 + 1/Re_dx)`` (:func:`sloshsph.boundaries.load_scale`,
U = c0/10) — with the default sound speed c0 = 10·sqrt(2gH) and strength 2.5 that is
Monaghan's 5·g·H.
"""

from numba import njit

from .coulomb import default_cutoff

MODE = 1


def resolve(case):
    """Return ``(D [m²/s²], r0 [m], p1, p2)`` of a case."""
    cfg = case.sph.lennard_jones
    r0 = default_cutoff(case) if cfg.cutoff == "auto" else float(cfg.cutoff)
    if cfg.D == "auto":
        from . import load_scale

        depth = cfg.strength * load_scale(case)
    else:
        depth = float(cfg.D)
    return depth, r0, cfg.p1, cfg.p2


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def lennard_jones_factor(r, r0, depth, p1, p2):
    """Scalar s with a_i += s·x_ij: ``D[(r0/r)^p1 − (r0/r)^p2]/r²`` for r < r0, else 0."""
    if r >= r0 or r <= 0.0:
        return 0.0
    ratio = r0 / r
    return depth * (ratio ** p1 - ratio ** p2) / (r * r)
