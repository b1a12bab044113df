"""Lennard-Jones repulsive wall (Monaghan 1994).

    a_i += D·[(r0/r)^p1 − (r0/r)^p2]·x_ij / r²     for r < r0,  p1 = 12, p2 = 4.

``D`` [m²/s²] is "of the order of g·H" (Monaghan 1994); ``D = "auto"`` gives
``strength·U²·(1 + 1/Re_dx)`` (:meth:`sloshsph.boundaries.treatment.WallScales.load_scale`,
U = c0/10): with the default c0 and strength 2.5, Monaghan's 5·g·H.  The wall pressure is
extrapolated from the fluid unless ``sph.wall_pressure = "zero"``.  The automatic cut-off is
the 2D one in 3D too (0.75·Δx_vp): the steep (r0/r)^12 term already bars the 3D lattice's
holes (the check: the docs' "Walls and schemes" page).
"""

from typing import NamedTuple, Union

from numba import njit
from pydantic import Field

from ..physics.repulsion import register_law
from ..options import Auto, Positive, Section
from .treatment import WallTreatment, cutoff


class LennardJonesLaw(NamedTuple):
    D: float  # well depth [m²/s²]
    r0: float  # cut-off [m]
    p1: int  # repulsive exponent
    p2: int  # attractive exponent


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def lennard_jones_factor(law, r):
    """Scalar s with a_i += s·x_ij: ``D[(r0/r)^p1 − (r0/r)^p2]/r²`` for r < r0, else 0."""
    if r >= law.r0 or r <= 0.0:
        return 0.0
    ratio = law.r0 / r
    return law.D * (ratio ** law.p1 - ratio ** law.p2) / (r * r)


register_law(LennardJonesLaw, lennard_jones_factor)


class Options(Section):
    """[sph.lennard_jones]: the repulsion of Monaghan (1994), a = D[(r0/r)^p1 − (r0/r)^p2]·x_ij/r², r < r0."""

    strength: float = Field(
        2.5, gt=0, description="non-dimensional well depth: D = strength·U²·(1 + ν/(U·dx)), U = c0/10, "
        'when D = "auto" (≈ 5·g·H with the default sound speed, as Monaghan 1994)')
    D: Union[Auto, Positive] = Field("auto", description="well depth D [m²/s²]")
    p1: int = Field(12, gt=0, description="repulsive exponent [-]")
    p2: int = Field(4, gt=0, description="attractive exponent [-]")
    cutoff: Union[Auto, Positive] = Field(
        "auto", description='cut-off distance r0 [m]; "auto": dx/2 for zero-pressure walls (the thesis), '
        "0.75·Δx_vp for walls with a pressure")


class LennardJones(WallTreatment):
    name = "lennard_jones"
    reference = "Monaghan (1994)"
    Options = Options  # its constants: [sph.lennard_jones]

    def law(self, scales, placement, sph) -> LennardJonesLaw:
        cfg = getattr(sph, self.name)
        r0 = cutoff(self, cfg, scales.dx, placement, sph)
        depth = cfg.strength * scales.load_scale() if cfg.D == "auto" else float(cfg.D)
        return LennardJonesLaw(float(depth), float(r0), int(cfg.p1), int(cfg.p2))


TREATMENT = LennardJones()
