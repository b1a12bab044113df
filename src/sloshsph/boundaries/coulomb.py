"""SPH-Coulomb wall (the thesis' contribution).

Layers of virtual wall particles take part in the SPH sums (Liu & Liu 2003) and push each fluid
particle within a cut-off ``r0`` back with an inverse-square repulsion,
a_i += K·q_f·q_w · x_ij / r³ (r < r0).  The thesis' K, q and r0 have loose units, so we write
K·q_f·q_w = k_c·U²·(1 + 1/Re_dx)·r0 with U = c0/10 (Monaghan 1994) and Re_dx = U·dx/ν
(:meth:`sloshsph.boundaries.treatment.WallScales.load_scale`): ``k_c``
(``sph.coulomb.strength``) is dimensionless and one set of constants holds at every scale and
resolution.  ``r0``: :func:`~sloshsph.boundaries.treatment.default_cutoff`.  The wall pressure
is extrapolated from the fluid unless ``sph.wall_pressure = "zero"`` (the thesis' virtual
particles).  The scaling argued in full: the docs' "Walls and schemes" page.
"""

from typing import NamedTuple, Union

from numba import njit
from pydantic import Field

from ..physics.repulsion import register_law
from ..options import Auto, Positive, Section
from .treatment import WallTreatment, cutoff


class CoulombLaw(NamedTuple):
    kqq: float  # K·q_f·q_w [m³/s²]
    r0: float  # cut-off [m]


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def coulomb_factor(law, r):
    """Scalar s with a_i += s·x_ij: ``K·q_f·q_w / r³`` for r < r0, else 0."""
    if r >= law.r0 or r <= 0.0:
        return 0.0
    return law.kqq / (r * r * r)


register_law(CoulombLaw, coulomb_factor)


class Options(Section):
    """[sph.coulomb]: the Coulomb repulsion of the thesis, a = K·q_f·q_w / r² along x_ij/r, for r < r0."""

    strength: float = Field(
        0.2, gt=0, description="non-dimensional strength k_c: K·q_f·q_w = k_c·U²·(1 + ν/(U·dx))·r0, "
        'U = c0/10, when constant = "auto" — one value for every case and resolution')
    constant: Union[Auto, Positive] = Field(
        "auto", description="Coulomb constant K [m³/s² per charge²], or auto (from strength)")
    charge_fluid: float = Field(5.0, gt=0, description="charge q_f of fluid particles [-] (thesis: 5)")
    charge_wall: float = Field(5.0, gt=0, description="charge q_w of wall particles [-] (thesis: 5)")
    cutoff: Union[Auto, Positive] = Field(
        "auto", description='cut-off distance r0 [m]; "auto": dx/2 for zero-pressure walls (the thesis), '
        "0.75·Δx_vp (2D) or 0.884·Δx_vp (3D) for walls with a pressure")


class Coulomb(WallTreatment):
    name = "coulomb"
    reference = "the thesis (SPH-Coulomb)"
    Options = Options  # its constants: [sph.coulomb]

    def law(self, scales, placement, sph) -> CoulombLaw:
        cfg = getattr(sph, self.name)
        r0 = cutoff(self, cfg, scales.dx, placement, sph, scales.dim)  # 3D: r0 covers the lattice's square holes
        if cfg.constant == "auto":
            kqq = cfg.strength * scales.load_scale() * r0
        else:
            kqq = float(cfg.constant) * cfg.charge_fluid * cfg.charge_wall
        return CoulombLaw(float(kqq), float(r0))


TREATMENT = Coulomb()
