"""The repulsive wall force of a fluid–wall pair, whichever treatment the case uses."""

from numba import njit

from .coulomb import MODE as COULOMB
from .coulomb import coulomb_factor
from .lennard_jones import MODE as LENNARD_JONES
from .lennard_jones import lennard_jones_factor


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def repulsion_factor(wall_mode, r, r0, strength, p1, p2):
    """Scalar s with a_fluid += s·(x_fluid − x_wall): the Coulomb force (the thesis), the
    Lennard-Jones force (Monaghan 1994), or 0 for walls without a repulsive force."""
    if wall_mode == COULOMB:
        return coulomb_factor(r, r0, strength)
    if wall_mode == LENNARD_JONES:
        return lennard_jones_factor(r, r0, strength, p1, p2)
    return 0.0
