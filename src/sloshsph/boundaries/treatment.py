"""What a wall treatment is: the stages it owns, as hooks of :class:`WallTreatment`.

A treatment is one module with one subclass of :class:`WallTreatment`, registered by one line in
:mod:`sloshsph.boundaries` (or from outside by :func:`sloshsph.boundaries.register_treatment`):

* **placement** (:meth:`WallTreatment.placement`): spacing Δx_vp, layers, first layer's offset
  and wall smoothing length (the default is shared by every built-in treatment);
* **density and pressure** (:attr:`WallTreatment.evolves_density`,
  :meth:`WallTreatment.pressure_rule`, :meth:`WallTreatment.prepare`): density integrated by
  continuity above :attr:`WallTreatment.density_floor`, ρ0 with zero pressure, or a pressure
  :meth:`prepare` extrapolates from the fluid before every rate evaluation;
* **pair force** (:meth:`WallTreatment.law`): a ``NamedTuple`` whose type selects the repulsion
  s(r) in the pair loops (:func:`sloshsph.physics.repulsion.register_law`; :class:`NoRepulsion`);
* **options** (:attr:`WallTreatment.Options`): a :class:`sloshsph.options.Section`, the table
  ``[sph.<name>]`` of the case schema (for treatments registered when :mod:`sloshsph.config` is
  imported).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

from numba import njit

from ..physics.repulsion import register_law
from ..state import FLUID
from .extrapolation import extrapolate_wall_pressure


@dataclass(frozen=True)
class WallPlacement:
    """Where a treatment puts its wall particles and how wide they reach.

    spacing : Δx_vp [m];  layers : rows of wall particles;  first_offset : distance of the
    first row outside the wall surface [m];  h : the wall particles' smoothing length [m]."""

    spacing: float
    layers: int
    first_offset: float
    h: float


@dataclass(frozen=True)
class WallScales:
    """The case's scales a treatment's law is sized by (from :mod:`sloshsph.setup`).

    dx : fluid particle spacing [m];  sound_speed : c0 [m/s];  viscosity : ν [m²/s] (the
    fluid's, whether or not the laminar term is on);  dim : the case's dimension (2 or 3)."""

    dx: float
    sound_speed: float
    viscosity: float
    dim: int = 2

    def load_scale(self) -> float:
        """Squared velocity scale [m²/s²] the repulsive walls are sized by.

        ``U²·(1 + 1/Re_dx)`` with ``U = c0/10`` (the largest flow speed the sound speed was
        chosen for, Monaghan 1994) and the cell Reynolds number ``Re_dx = U·dx/ν``: a wall must
        resist both the dynamic pressure ρU² of an impact and the viscous stress μU/dx of a
        creeping flow (the lid-driven cavity), whichever is larger."""
        u = self.sound_speed / 10.0
        return u * u * (1.0 + self.viscosity / (u * self.dx))


class NoRepulsion(NamedTuple):
    """The law of walls without a repulsive force (their pressure alone holds the fluid)."""

    unused: float = 0.0


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def no_repulsion(law, r):
    return 0.0


register_law(NoRepulsion, no_repulsion)


class WallTreatment:
    """Base of the wall treatments; a subclass sets ``name`` and ``reference`` and overrides
    the hooks it needs (module docstring)."""

    name = ""
    reference = ""
    Options = None  # a Section of the treatment's own constants: the case table [sph.<name>]
    evolves_density = False  # walls integrate dρ/dt from their fluid neighbours
    density_floor = "rho0"  # of such walls: the integrators keep ρ ≥ ρ0 (a wall never attracts)

    def has_pressure(self, sph) -> bool:
        """Whether the wall particles carry a fluid-like pressure (``sph``: the case's [sph]
        options); without, they are the thesis' virtual particles at ρ0 and zero pressure."""
        return sph.wall_pressure != "zero"

    def pressure_rule(self, sph) -> str:
        """``"zero"`` (ρ0, p = 0), ``"extrapolated"`` (:meth:`prepare` sets p, ρ and the
        no-slip velocity from the fluid), ``"mirrored"`` (:meth:`prepare` sets ρ and p from the
        fluid at each wall particle's ghost node, :mod:`sloshsph.boundaries.mdbc`) or
        ``"state"`` (the equation of state of the wall's own, integrated density)."""
        if self.evolves_density:
            return "state"
        return "extrapolated" if self.has_pressure(sph) else "zero"

    def placement(self, dx: float, h_fluid: float, particles, sph) -> WallPlacement:
        """Walls with a pressure continue the fluid lattice: spacing dx, three layers (the
        kernel's full depth), the first Δx_vp/2 outside the wall surface (the surface midway
        between wall and fluid particles, as in DualSPHysics and Adami et al. 2012), h_vp = h.
        Zero-pressure virtual particles (Liu & Liu 2003, the thesis): spacing dx/2, two
        layers on the wall line, h_vp = 1.2·Δx_vp.  ``particles.boundary_spacing``,
        ``particles.boundary_layers`` and ``sph.boundary_h_factor`` override each."""
        pressure = self.has_pressure(sph)
        spacing = (float(particles.boundary_spacing) if particles.boundary_spacing != "auto"
                   else dx * (1.0 if pressure else 0.5))
        layers = int(particles.boundary_layers) if particles.boundary_layers != "auto" else (3 if pressure else 2)
        if sph.boundary_h_factor != "auto":
            h = float(sph.boundary_h_factor) * spacing
        else:
            h = h_fluid if pressure else 1.2 * spacing
        return WallPlacement(spacing, layers, 0.5 * spacing if pressure else 0.0, h)

    def law(self, scales: WallScales, placement: WallPlacement, sph) -> NamedTuple:
        """The repulsive force's constants (their type selects s(r)), for the dimension
        ``scales.dim``; none by default."""
        return NoRepulsion()

    def prepare(self, particles, wall_acc, v_visc, grid, kernel_id: int, support: float, symmetrize_max: bool,
                gravity: tuple, eos: tuple, no_slip: bool, sph) -> None:
        """Before every rate evaluation: the pressure rule.  Extrapolated walls get p, ρ and
        the no-slip velocity from their fluid neighbours (Adami, Hu & Adams 2012); the others
        need nothing (their ρ is ρ0 or integrated, p follows from the equation of state).
        ``eos`` = (ρ0, B, γ)."""
        if self.pressure_rule(sph) != "extrapolated":
            return
        s = particles
        rho0, b, gamma = eos
        fluid_start, fluid_order = grid.of_kind(s.kind, FLUID)
        extrapolate_wall_pressure(s.x, s.v, s.rho, s.p, s.h, s.kind, wall_acc, v_visc, no_slip, grid.cell_of,
                                  fluid_start, fluid_order, grid.counts, grid.reach, kernel_id, support,
                                  symmetrize_max, gravity, rho0, b, gamma, -0.99 * b if sph.wall_tension else 0.0)


def cutoff(treatment: WallTreatment, cfg, dx: float, placement: WallPlacement, sph, dim: int = 2) -> float:
    """r0 [m] of a repulsive wall in ``dim`` dimensions: its options' ``cutoff``, or
    :func:`default_cutoff`."""
    return default_cutoff(treatment, dx, placement, sph, dim) if cfg.cutoff == "auto" else float(cfg.cutoff)


def default_cutoff(treatment: WallTreatment, dx: float, placement: WallPlacement, sph, dim: int = 2) -> float:
    """r0 [m] of a repulsive wall when ``cutoff = "auto"``, in ``dim`` dimensions.

    Zero-pressure virtual particles (the thesis): r0 = dx/2, the initial fluid–wall distance.
    Walls with a pressure: r0 = (1 + 2^(1−d))·a_d with a_d = Δx_vp·√(d−1)/2, the widest opening
    of the wall lattice — 0.75·Δx_vp in 2D, 0.884·Δx_vp in 3D — so that with K·q_f·q_w =
    k_c·U²·r0 (:mod:`sloshsph.boundaries.coulomb`) the barrier of that opening is k_c·U² in both,
    while the fluid at rest (Δx_vp from the first layer) feels no force.  Why (particles pushed
    through smaller cut-offs): the docs' "Walls and schemes" page.
    """
    if treatment.has_pressure(sph):
        opening = placement.spacing * math.sqrt(dim - 1) / 2.0  # a_d: the widest opening's half-width
        return (1.0 + 2.0 ** (1 - dim)) * opening  # 2D: exactly 0.75·Δx_vp
    return 0.5 * dx
