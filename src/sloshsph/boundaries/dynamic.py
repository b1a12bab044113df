"""Dynamic boundary particles (Crespo, Gómez-Gesteira & Dalrymple 2007; DualSPHysics).

Wall particles carry the continuity equation (summed over fluid neighbours) and the
equation of state like fluid particles, but their positions and velocities are prescribed.
The fluid feels them only through the pressure and viscous terms of the momentum sum; there
is no extra repulsive force.  As in DualSPHysics the wall density is kept ≥ ρ0 so that a
wall never attracts fluid (the integrators' floor, :attr:`density_floor`), and the walls start
at the hydrostatic density of the fluid above them.
"""

from .treatment import WallTreatment


class Dynamic(WallTreatment):
    name = "dynamic"
    reference = "Crespo et al. (2007)"
    evolves_density = True

    def has_pressure(self, sph) -> bool:
        return True


TREATMENT = Dynamic()
