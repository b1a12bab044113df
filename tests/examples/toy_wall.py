"""A wall treatment from one file: linear springs (a toy, to show the hooks).

A fluid particle closer than r0 to a wall particle is pushed back by a spring,

    a_f += K·(r0 − r)/r · x_fw        (magnitude K·(r0 − r), r < r0),

with K = 2·U²/dx² (U = c0/10) so that a particle squeezed to half the cut-off feels about the
acceleration an impact at speed U needs to stop within a particle spacing.  The walls are the
thesis' zero-pressure virtual particles (the default placement without pressure).  Importing
this module registers the treatment as ``sph.boundary = "toy_spring"``: this file and its last
line are all it takes.
"""

from typing import NamedTuple

from numba import njit

from sloshsph.boundaries import WallTreatment, register_treatment
from sloshsph.physics.repulsion import register_law


class SpringLaw(NamedTuple):
    stiffness: float  # K [1/s²]
    r0: float  # cut-off [m]


@njit(cache=True, error_model="numpy", fastmath=True)
def spring_factor(law, r):
    """s with a_f += s·x_fw: K·(r0 − r)/r inside the cut-off, else 0."""
    if r >= law.r0 or r <= 0.0:
        return 0.0
    return law.stiffness * (law.r0 - r) / r


register_law(SpringLaw, spring_factor)


class SpringWall(WallTreatment):
    name = "toy_spring"
    reference = "a test of the wall-treatment hooks"

    def has_pressure(self, sph) -> bool:
        return False  # zero-pressure virtual particles: the springs alone hold the fluid

    def law(self, scales, placement, sph) -> SpringLaw:
        u = scales.sound_speed / 10.0
        return SpringLaw(2.0 * u * u / scales.dx ** 2, 0.5 * scales.dx)


TREATMENT = register_treatment(SpringWall())
