"""Generalized wall boundary (Adami, Hu & Adams 2012).

Wall particles continue the fluid lattice (spacing dx, three layers) and carry the pressure
extrapolated from the fluid, including the hydrostatic and wall-acceleration part
(:mod:`sloshsph.boundaries.extrapolation`), with the density from the inverse equation of
state and the no-slip image velocity in the viscous terms.  No repulsive force: the
extrapolated pressure alone keeps the fluid out — the state of the art for wall pressure.
The pressure is extrapolated whatever ``sph.wall_pressure`` says.
"""

from .treatment import WallTreatment


class Adami(WallTreatment):
    name = "adami"
    reference = "Adami, Hu & Adams (2012)"

    def has_pressure(self, sph) -> bool:
        return True


TREATMENT = Adami()
