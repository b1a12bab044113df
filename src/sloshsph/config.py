"""Case configuration: every option, its default, unit and meaning, in one place.

A case is resolved in layers: the defaults below < a case file (TOML) < command-line
overrides (``--set section.key=value``, ``--dx``, ``--end-time``).  Unknown keys and wrong
types are errors.  :func:`resolve_case` returns a validated :class:`Case`; every problem a
user can make is reported as a :class:`CaseError` with a one-line message that names the key.

The key names here are a public interface (other tools write case files): keep them, add
aliases rather than rename.
"""

from __future__ import annotations

import copy
import re
import math
import tomllib
from importlib import resources
from pathlib import Path
from typing import Annotated, Any, Literal, Union

import numpy as np
import tomli_w
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

Auto = Literal["auto"]


# [x, y], [x0, x1], [horizontal, vertical]: two finite numbers
Pair = Annotated[list[Annotated[float, Field(allow_inf_nan=False)]], Field(min_length=2, max_length=2)]


class CaseError(ValueError):
    """A user mistake in a case: unknown key, wrong type, impossible geometry, unstable dt.

    The message is one line and starts with the offending key.
    """


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, validate_default=True)


# --------------------------------------------------------------------------------------------
# sections
# --------------------------------------------------------------------------------------------
class CaseInfo(_Section):
    name: str = Field("unnamed", description="case name (used in plots and summaries)")
    description: str = Field("", description="one-line description, with the source of the setup")
    reference: str = Field("", description="publication the case reproduces (author, year)")
    source_dir: str = Field("", description="folder of the case file (set when read; relative "
                            "motion.file paths are looked up there)")


class TimeSection(_Section):
    end: float = Field(1.0, gt=0, description="simulated end time [s]")
    dt: Union[Auto, Annotated[float, Field(gt=0)]] = Field(
        "auto", description='time step [s], or "auto" for the adaptive CFL step (Monaghan 1992)')
    cfl: float = Field(0.2, gt=0, le=0.5, description="Courant number of the adaptive step [-]")
    integrator: str = Field("leapfrog", description='"leapfrog" (Liu & Liu 2003) or "symplectic"')
    output_interval: float = Field(0.05, gt=0, description="interval between particle snapshots [s]")

    @field_validator("integrator")
    @classmethod
    def _known_integrator(cls, value: str) -> str:
        from .integrators import INTEGRATORS

        return _one_of(value, INTEGRATORS)


class ParticlesSection(_Section):
    dx: float = Field(0.01, gt=0, description="initial fluid particle spacing [m]")
    boundary_layers: Union[Auto, Annotated[int, Field(ge=1, le=4)]] = Field(
        "auto", description='layers of wall (virtual) particles [-]; "auto": 2 for zero-pressure '
        "virtual particles (the thesis), 3 for walls with a pressure (the kernel's full depth)")
    boundary_spacing: Union[Auto, Annotated[float, Field(gt=0)]] = Field(
        "auto", description='wall particle spacing Δx_vp [m]; "auto": dx/2 for zero-pressure '
        "virtual particles (the thesis' denser walls), dx for walls with a pressure")


class FluidSection(_Section):
    density: float = Field(1000.0, gt=0, description="reference density ρ0 [kg/m³]")
    viscosity: float = Field(1.0e-6, ge=0, description="kinematic viscosity ν [m²/s] (laminar term)")
    sound_speed: Union[Auto, Annotated[float, Field(gt=0)]] = Field(
        "auto", description='numerical sound speed c0 [m/s]; "auto": 10·sqrt(2·g·H), H the '
        "highest fluid column (Monaghan 1994), or 10× the lid speed without gravity")
    gravity: Union[float, list[float]] = Field(
        9.81, description="gravity [m/s²]: a magnitude (pointing -y) or a vector [gx, gy]")
    gamma: float = Field(7.0, gt=1, description="Tait exponent γ [-] (Batchelor 1967)")

    @field_validator("gravity")
    @classmethod
    def _gravity_shape(cls, value):
        if isinstance(value, list) and len(value) != 2:
            raise ValueError("gravity vector must have 2 components [gx, gy]")
        return value

    def gravity_vector(self) -> tuple[float, float]:
        if isinstance(self.gravity, list):
            return float(self.gravity[0]), float(self.gravity[1])
        return 0.0, -float(self.gravity)


class TankSection(_Section):
    shape: str = Field("rectangle", description='tank outline: "rectangle", "chamfered" or "polygon"')
    width: float = Field(1.0, gt=0, description="inner width [m]; tank frame origin at the bottom-left inner corner")
    height: float = Field(1.0, gt=0, description="inner height [m]")
    chamfer_bottom: Pair = Field(
        [0.0, 0.0], description="chamfered: [horizontal, vertical] size of the cut bottom corners [m]")
    chamfer_top: Pair = Field(
        [0.0, 0.0], description="chamfered: [horizontal, vertical] size of the cut top corners [m]")
    vertices: list[Pair] = Field(
        default_factory=list, description="polygon: closed outline [[x, y], ...] in the tank frame [m]")
    roof: bool = Field(True, description="closed tank (wall particles on the top) or open top")
    lid_velocity: float = Field(0.0, description="tangential velocity of the roof along +x [m/s] (lid-driven cavity)")

    @field_validator("shape")
    @classmethod
    def _known_shape(cls, value: str) -> str:
        from .geometry import TANK_SHAPES

        return _one_of(value, TANK_SHAPES)


class FillBlock(_Section):
    x: Union[Pair, None] = Field(None, description="[x0, x1] of a fluid block [m] (tank frame)")
    y: Union[Pair, None] = Field(None, description="[y0, y1] of a fluid block [m] (tank frame)")
    depth: Union[float, None] = Field(None, gt=0, description="full-width layer of this depth [m]")
    wave_amplitude: float = Field(0.0, description="depth layer: surface starts as depth + a·cos(nπx/L) [m]")
    wave_mode: int = Field(1, ge=1, description="depth layer: sloshing mode n of the initial surface [-]")
    wave_start: Literal["elevation", "velocity"] = Field(
        "elevation", description='"elevation": the surface starts displaced, at rest (column-hydrostatic '
        'pressure); "velocity": the surface starts flat with the linear mode\'s velocity field, '
        "which reaches the amplitude a a quarter period later (a clean single-mode start)")

    @model_validator(mode="after")
    def _one_form(self):
        if self.depth is None and (self.x is None or self.y is None):
            raise ValueError("give either depth or both x = [x0, x1] and y = [y0, y1]")
        if self.depth is not None and (self.x is not None or self.y is not None):
            raise ValueError("give either depth or x/y, not both")
        if self.wave_amplitude and self.depth is None:
            raise ValueError("wave_amplitude needs a depth layer")
        if self.depth is not None and abs(self.wave_amplitude) >= self.depth:
            raise ValueError("wave_amplitude must be smaller than the depth")
        for name in ("x", "y"):
            value = getattr(self, name)
            if value is not None and (len(value) != 2 or value[1] <= value[0]):
                raise ValueError(f"{name} must be [low, high] with low < high")
        return self


class ArtificialViscosity(_Section):
    alpha: float = Field(0.02, ge=0, description="linear coefficient α [-] (Monaghan 1992)")
    beta: float = Field(0.0, ge=0, description="quadratic coefficient β [-] (Monaghan 1992)")


class DensityDiffusion(_Section):
    type: Literal["none", "molteni", "fourtakas"] = Field(
        "fourtakas", description='δ-SPH term: "none", "molteni" (Molteni & Colagrossi 2009) or '
        '"fourtakas" (Fourtakas et al. 2019, hydrostatic part removed)')
    delta: float = Field(0.1, ge=0, le=1, description="δ coefficient [-]")


class CoulombWall(_Section):
    """Coulomb repulsion of the thesis: a = K·q_f·q_w / r² along x_ij/r, for r < r0."""

    strength: float = Field(
        0.2, gt=0, description="non-dimensional strength k_c: K·q_f·q_w = k_c·U²·(1 + ν/(U·dx))·r0, "
        'U = c0/10, when constant = "auto" — one value for every case and resolution')
    constant: Union[Auto, Annotated[float, Field(gt=0)]] = Field(
        "auto", description="Coulomb constant K [m³/s² per charge²], or auto (from strength)")
    charge_fluid: float = Field(5.0, gt=0, description="charge q_f of fluid particles [-] (thesis: 5)")
    charge_wall: float = Field(5.0, gt=0, description="charge q_w of wall particles [-] (thesis: 5)")
    cutoff: Union[Auto, Annotated[float, Field(gt=0)]] = Field(
        "auto", description='cut-off distance r0 [m]; "auto": dx/2 for zero-pressure walls (the thesis), '
        "0.75·Δx_vp for walls with a pressure")


class LennardJonesWall(_Section):
    """Lennard-Jones repulsion (Monaghan 1994): a = D[(r0/r)^p1 − (r0/r)^p2]·x_ij/r², r < r0."""

    strength: float = Field(
        2.5, gt=0, description="non-dimensional well depth: D = strength·U²·(1 + ν/(U·dx)), U = c0/10, "
        'when D = "auto" (≈ 5·g·H with the default sound speed, as Monaghan 1994)')
    D: Union[Auto, Annotated[float, Field(gt=0)]] = Field("auto", description="well depth D [m²/s²]")
    p1: int = Field(12, gt=0, description="repulsive exponent [-]")
    p2: int = Field(4, gt=0, description="attractive exponent [-]")
    cutoff: Union[Auto, Annotated[float, Field(gt=0)]] = Field(
        "auto", description='cut-off distance r0 [m]; "auto": dx/2 for zero-pressure walls (the thesis), '
        "0.75·Δx_vp for walls with a pressure")


class SphSection(_Section):
    kernel: str = Field("wendland_c2", description='"cubic_spline", "gaussian" or "wendland_c2"')
    h_factor: float = Field(1.5, gt=0.5, le=3, description="fluid smoothing length h = κ·dx, κ [-]")
    boundary_h_factor: Union[Auto, Annotated[float, Field(gt=0.5, le=3)]] = Field(
        "auto", description='wall smoothing length h_vp = κ_vp·Δx_vp [-]; "auto": 1.2 (the thesis)'
        " for zero-pressure virtual particles; for walls with a pressure h_vp = h")
    boundary: str = Field("coulomb", description='"coulomb" (the thesis), "lennard_jones" '
                          '(Monaghan 1994), "dynamic" (Crespo et al. 2007) or "adami" (Adami et al. 2012)')
    wall_pressure: Literal["auto", "zero", "extrapolated"] = Field(
        "auto", description='pressure of repulsive-wall particles in the SPH sums: "zero" (virtual '
        'particles at ρ0, Liu & Liu 2003, as in the thesis) or "extrapolated" from the fluid '
        '(Adami et al. 2012); "auto": extrapolated. Dynamic walls always use their own density')
    no_slip: bool = Field(
        True, description="walls with extrapolated pressure: the laminar term sees the no-slip "
        "image velocity 2·v_wall − ṽ_fluid (Adami et al. 2012); false: the wall velocity")
    symmetrization: Literal["mean", "max"] = Field(
        "mean", description="pair smoothing length: mean (h_i+h_j)/2 or max(h_i, h_j) (thesis' SMCS)")
    density: Literal["continuity", "summation"] = Field(
        "continuity", description="density by the continuity equation or by (Shepard-normalised) summation")
    xsph: float = Field(0.0, ge=0, le=1.5, description="XSPH coefficient ε [-] (Monaghan 1989)")
    variable_h: bool = Field(False, description="evolve h by dh/dt = −h/(2ρ)·dρ/dt (Liu & Liu 2003)")
    laminar_viscosity: bool = Field(True, description="include the physical viscous term (Morris 1997)")
    neighbors: Literal["cell_list", "all_pairs"] = Field(
        "cell_list", description="neighbour search: cell-linked list, or the all-pair reference")
    sort_interval: int = Field(100, ge=0, description="re-sort particles by cell every N steps (0: never); "
                               "100 measured fastest on benchmark-dam-break (benchmarks/RESULTS.md)")
    artificial_viscosity: ArtificialViscosity = Field(default_factory=ArtificialViscosity)
    density_diffusion: DensityDiffusion = Field(default_factory=DensityDiffusion)
    coulomb: CoulombWall = Field(default_factory=CoulombWall)
    lennard_jones: LennardJonesWall = Field(default_factory=LennardJonesWall)

    @field_validator("kernel")
    @classmethod
    def _known_kernel(cls, value: str) -> str:
        from .kernels import KERNELS

        return _one_of(value, KERNELS)

    @field_validator("boundary")
    @classmethod
    def _known_boundary(cls, value: str) -> str:
        from .boundaries import BOUNDARIES

        return _one_of(value, BOUNDARIES)


class OutputSection(_Section):
    probe_interval: float = Field(1.0e-3, gt=0, description="probe sampling interval [s] (1 kHz)")
    snapshots: bool = Field(True, description="write particle snapshots to snapshots.h5")
    plots: bool = Field(True, description="write PNG plots at the end of the run")
    vtk: bool = Field(True, description="write the snapshots as ParaView files (particles.pvd, vtk/*.vtp)")
    report: bool = Field(True, description="write report.html (summary, figures, configuration) at the end")
    progress: bool = Field(True, description="show a progress bar")
    impact_threshold: Union[Auto, Annotated[float, Field(gt=0)]] = Field(
        "auto", description='pressure [Pa] above which a transducer records an impact in '
        'impacts.csv; "auto": ρ0·g·H (H the highest fill), or ρ0·U² without gravity')
    impact_separation: float = Field(
        0.05, ge=0, description="excursions above the threshold closer than this [s] are one impact")
    forces: bool = Field(True, description="write forces.csv: force and moment of the fluid on the tank and each baffle")
    max_density_ratio: float = Field(
        1.5, gt=1, description="stop as blown up when any density leaves [ρ0/r, ρ0·r] [-]")
    max_leaked_fraction: float = Field(
        0.01, ge=0, le=1, description="stop when more than this fraction of the fluid particles "
        "has crossed a wall [-] (fewer are counted in summary.json as leaked_particles)")
    drop_escaped: bool = Field(
        False, description="remove fluid particles that leave the simulation box and go on "
        "(counted in summary.json as dropped_particles) instead of stopping")
    checkpoint_interval: float = Field(
        0.0, ge=0, description="write a checkpoint every this many simulated seconds [s]; 0: off")
    checkpoint_wall_interval: float = Field(
        600.0, ge=0, description="write a checkpoint every this many wall-clock seconds [s]; 0: off "
        "(a run also writes one when interrupted)")
    checkpoint_keep: int = Field(2, ge=1, description="checkpoints kept, the newest [-]")


PROBE_UNITS = {"pressure": "Pa", "front": "m", "elevation": "m"}  # each probe type's reading


class Probe(_Section):
    name: str = Field(..., description="column name in probes.csv")
    type: Literal["pressure", "front", "elevation"] = Field(..., description="probe kind")
    diameter: float = Field(0.0, ge=0, description="pressure: sensor face diameter [m]; the reading "
                            "is the mean over 5 points across the face (0: a point sensor)")
    position: Union[Pair, None] = Field(None, description="pressure: point [x, y] in the tank frame [m]")
    offset: Union[Auto, Annotated[float, Field(ge=0)]] = Field(
        "auto", description="pressure: distance the sampling point is moved from the wall into "
        'the fluid along the wall normal [m]; "auto": one fluid smoothing length h')
    x: Union[float, None] = Field(None, description="elevation: gauge abscissa in the tank frame [m]")

    @model_validator(mode="after")
    def _fields_for_type(self):
        if self.type == "pressure" and (self.position is None or len(self.position) != 2):
            raise ValueError("a pressure probe needs position = [x, y]")
        if self.type == "elevation" and self.x is None:
            raise ValueError("an elevation probe needs x")
        return self


class MotionSegment(_Section):
    type: Literal["sinusoid", "roll", "critically_damped"] = Field(..., description="segment law")
    until: float = Field(..., gt=0, description="end time of the segment [s] (the last one goes on)")
    direction: Literal["x", "y"] = Field("x", description="sinusoid/critically_damped: axis")
    amplitude: float = Field(0.0, description="sinusoid [m] / roll [deg] amplitude")
    period: float = Field(1.0, gt=0, description="period [s]")
    phase: float = Field(0.0, description="phase [deg]")
    ramp: float = Field(0.0, ge=0, description="smooth ramp-in time from t = 0 [s]")
    target: float = Field(0.0, description="critically_damped: final displacement [m]")
    rate: float = Field(1.0, gt=0, description="critically_damped: rate λ [1/s] of x'' + 2λx' + λ²(x − X) = 0")


class MotionSection(_Section):
    """Rigid tank motion (see :mod:`sloshsph.motion` for the laws and sign conventions)."""

    type: str = Field("none", description='"none", "sinusoid", "roll", "table", "piecewise" (= "composite")')
    direction: Literal["x", "y"] = Field("x", description='sinusoid: "x" sway or "y" heave')
    amplitude: float = Field(0.0, description="sinusoid: amplitude [m]; roll: amplitude [deg]")
    period: float = Field(1.0, gt=0, description="sinusoid/roll: period [s]")
    phase: float = Field(0.0, description="sinusoid/roll: phase φ [deg] of A·sin(2πt/T + φ)")
    ramp: float = Field(0.0, ge=0, description="smooth ramp-in time [s] (amplitude × (1 − cos(πt/ramp))/2)")
    pivot: Union[Auto, Pair] = Field(
        "auto", description='roll/table: pivot [x, y] in the tank frame [m]; "auto": centre of the bottom')
    file: str = Field("", description="table: CSV/whitespace file of the motion (relative to the case file)")
    columns: list[str] = Field(["t", "x", "y", "theta"], description='table: column names in file order, '
                               'from "t", "x" [m], "y" [m], "theta" [deg], "skip"')
    delimiter: Union[str, None] = Field(",", description='table: column separator, one character ("": whitespace)')
    skip_rows: int = Field(0, ge=0, description="table: header rows to skip (# lines are skipped anyway)")
    segments: list[MotionSegment] = Field(default_factory=list, description="piecewise: the segments in time order")

    @field_validator("type")
    @classmethod
    def _known_motion(cls, value: str) -> str:
        from .motion import MOTIONS

        return _one_of(value, MOTIONS)

    @field_validator("delimiter")
    @classmethod
    def _one_character(cls, value):
        if value is not None and len(value) > 1:
            raise ValueError('must be one character, or "" for whitespace')
        return value or None

    @field_validator("columns")
    @classmethod
    def _known_columns(cls, value: list[str]) -> list[str]:
        bad = [c for c in value if c not in ("t", "x", "y", "theta", "skip")]
        if bad or "t" not in value:
            raise ValueError('columns must include "t" and use only t, x, y, theta, skip')
        return value


class Baffle(_Section):
    """An internal solid fixed to the tank, made of wall particles."""

    shape: str = Field(..., description='"vertical" plate, "arrow" (stem + arrow head), "polyline"')
    x: float = Field(0.0, description="abscissa of the baffle's centre line in the tank frame [m]")
    height: float = Field(0.0, ge=0, description="vertical/arrow: height from the bottom (or roof) [m]")
    thickness: float = Field(..., gt=0, description="plate / stem / polyline thickness [m]")
    mount: Literal["bottom", "roof"] = Field("bottom", description="vertical/arrow: standing on the bottom or hung from the roof")
    head_width: float = Field(0.0, ge=0, description="arrow: width of the arrow head's base [m]")
    head_angle: float = Field(90.0, gt=0, lt=180, description="arrow: opening angle at the tip [deg]")
    points: list[Pair] = Field(default_factory=list, description="polyline: [[x, y], ...] centre line [m]")

    @field_validator("shape")
    @classmethod
    def _known_shape(cls, value: str) -> str:
        from .geometry import BAFFLE_SHAPES

        return _one_of(value, BAFFLE_SHAPES)


class Case(_Section):
    case: CaseInfo = Field(default_factory=CaseInfo)
    time: TimeSection = Field(default_factory=TimeSection)
    particles: ParticlesSection = Field(default_factory=ParticlesSection)
    fluid: FluidSection = Field(default_factory=FluidSection)
    tank: TankSection = Field(default_factory=TankSection)
    fill: list[FillBlock] = Field(default_factory=list)
    motion: MotionSection = Field(default_factory=MotionSection)
    baffle: list[Baffle] = Field(default_factory=list)
    sph: SphSection = Field(default_factory=SphSection)
    output: OutputSection = Field(default_factory=OutputSection)
    probe: list[Probe] = Field(default_factory=list)

    # ---- derived quantities (documented once, used everywhere) -----------------------------
    def fill_boxes(self) -> list[tuple[float, float, float, float]]:
        """Fluid blocks as (x0, x1, y0, y1) in the tank frame [m]; a ``depth`` block spans the
        tank's width from its lowest point (clipped to the outline when particles are made)."""
        from .geometry import build_tank

        boxes = []
        tank = None
        for block in self.fill:
            if block.depth is not None:
                tank = tank or build_tank(self)
                (lx, ly), (ux, _) = tank.lower, tank.upper
                top = ly + block.depth + (abs(block.wave_amplitude) if block.wave_start == "elevation" else 0.0)
                boxes.append((float(lx), float(ux), float(ly), float(top)))
            else:
                boxes.append((float(block.x[0]), float(block.x[1]), float(block.y[0]), float(block.y[1])))
        return boxes

    def fill_surfaces(self) -> list:
        """Per fill block, the initial free surface y(x) of a wavy depth layer, else None."""
        out = []
        for block, (x0, x1, y0, _) in zip(self.fill, self.fill_boxes()):
            if block.depth is not None and block.wave_amplitude and block.wave_start == "elevation":
                a, n, depth, length = block.wave_amplitude, block.wave_mode, block.depth, x1 - x0
                out.append(lambda x, a=a, n=n, d=depth, x0=x0, L=length, y0=y0:
                           y0 + d + a * np.cos(n * math.pi * (x - x0) / L))
            else:
                out.append(None)
        return out

    def fill_velocities(self) -> list:
        """Per fill block, a function (x, y) → (u, v) of the initial velocity, else None.

        Linear mode n of a rectangular tank (Faltinsen & Timokha 2009) at the instant the
        surface is flat: φ = B·cos(k x')·cosh(k y')/cosh(k h)·cos(ωt), B = g·a/ω, with x', y'
        measured from the block's lower-left corner.
        """
        out = []
        g = math.hypot(*self.fluid.gravity_vector())
        for block, (x0, x1, y0, _) in zip(self.fill, self.fill_boxes()):
            if block.depth is not None and block.wave_amplitude and block.wave_start == "velocity":
                depth, length = block.depth, x1 - x0
                k = block.wave_mode * math.pi / length
                omega = math.sqrt(g * k * math.tanh(k * depth))
                big_b = g * block.wave_amplitude / omega

                def velocity(x, y, k=k, b=big_b, d=depth, x0=x0, y0=y0):
                    xs, ys = x - x0, y - y0
                    u = -b * k * np.sin(k * xs) * np.cosh(k * ys) / np.cosh(k * d)
                    v = b * k * np.cos(k * xs) * np.sinh(k * ys) / np.cosh(k * d)
                    return u, v

                out.append(velocity)
            else:
                out.append(None)
        return out

    def max_fluid_height(self) -> float:
        """Highest fluid column top above the tank bottom [m]."""
        return max((box[3] for box in self.fill_boxes()), default=0.0)

    def sound_speed(self) -> float:
        """c0 [m/s]: given, or 10·max(sqrt(2 g H), |lid velocity|) (Monaghan 1994)."""
        if self.fluid.sound_speed != "auto":
            return float(self.fluid.sound_speed)
        gx, gy = self.fluid.gravity_vector()
        g = math.hypot(gx, gy)
        u_max = max(math.sqrt(2.0 * g * self.max_fluid_height()), abs(self.tank.lid_velocity))
        if u_max <= 0.0:
            raise CaseError("fluid.sound_speed: cannot be derived without gravity or lid motion; give a value")
        return 10.0 * u_max

    def walls_have_pressure(self) -> bool:
        """Wall particles carry a fluid-like pressure (dynamic walls, or extrapolated)."""
        from .boundaries import BOUNDARIES

        boundary = BOUNDARIES[self.sph.boundary]
        return boundary.dynamic_density or boundary.always_extrapolated or self.sph.wall_pressure != "zero"

    def boundary_spacing(self) -> float:
        """Δx_vp [m]: given, or dx/2 (zero-pressure virtual particles) / dx (walls with pressure)."""
        if self.particles.boundary_spacing != "auto":
            return float(self.particles.boundary_spacing)
        return self.particles.dx * (1.0 if self.walls_have_pressure() else 0.5)

    def boundary_layers(self) -> int:
        """Number of wall layers: given, or 2 (zero-pressure virtual particles) / 3."""
        if self.particles.boundary_layers != "auto":
            return int(self.particles.boundary_layers)
        return 3 if self.walls_have_pressure() else 2

    def smoothing_length(self) -> float:
        """Fluid h = κ·dx [m]."""
        return self.sph.h_factor * self.particles.dx

    def boundary_smoothing_length(self) -> float:
        """Wall h_vp = κ_vp·Δx_vp [m]; "auto": 1.2·Δx_vp (thesis) or h (walls with pressure)."""
        if self.sph.boundary_h_factor != "auto":
            return float(self.sph.boundary_h_factor) * self.boundary_spacing()
        if self.walls_have_pressure():
            return self.smoothing_length()
        return 1.2 * self.boundary_spacing()

    def first_layer_offset(self) -> float:
        """Distance of the first wall layer outside the wall surface [m].

        Walls with a pressure continue the fluid lattice (first layer Δx_vp/2 outside, the
        wall surface midway between wall and fluid particles, as in DualSPHysics and Adami et
        al. 2012); zero-pressure virtual particles sit on the wall line (Liu & Liu 2003).
        """
        return 0.5 * self.boundary_spacing() if self.walls_have_pressure() else 0.0


def _one_of(value: str, registry: dict) -> str:
    if value not in registry:
        raise ValueError(f"must be one of {', '.join(repr(k) for k in registry)} (got {value!r})")
    return value


# --------------------------------------------------------------------------------------------
# resolving: defaults < case file < overrides
# --------------------------------------------------------------------------------------------
def builtin_case_names() -> list[str]:
    folder = resources.files("sloshsph") / "cases"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


def load_case_dict(source: str | Path) -> dict:
    """Read a case by built-in name or TOML path into a plain dict."""
    text, origin = None, str(source)
    path = Path(source)
    if path.suffix == ".toml" or path.exists():
        if not path.is_file():
            raise CaseError(f"case: file {origin!r} not found")
        text = path.read_text(encoding="utf-8")
    else:
        folder = resources.files("sloshsph") / "cases"
        candidate = folder / f"{source}.toml"
        if not candidate.is_file():
            names = ", ".join(builtin_case_names())
            raise CaseError(f"case: {origin!r} is neither a TOML file nor a built-in case ({names})")
        text = candidate.read_text(encoding="utf-8")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise CaseError(f"case: {origin} is not valid TOML: {err}") from None
    if path.is_file() and isinstance(data.get("case", {}), dict):
        data.setdefault("case", {}).setdefault("source_dir", str(path.resolve().parent))
    return data


def parse_override(text: str) -> tuple[str, Any]:
    """``section.key=value`` → (path, value); the value is read as TOML, else a bare string."""
    if "=" not in text:
        raise CaseError(f"--set: expected section.key=value, got {text!r}")
    key, raw = text.split("=", 1)
    key, raw = key.strip(), raw.strip()
    if not key:
        raise CaseError(f"--set: empty key in {text!r}")
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw
    return key, value


def set_path(data: dict, key: str, value: Any) -> None:
    """Set ``data[a][b][c] = value`` for key ``a.b.c``; integer parts index lists of tables."""
    parts = key.split(".")
    node: Any = data
    for depth, part in enumerate(parts[:-1]):
        nxt = parts[depth + 1]
        if isinstance(node, list):
            index = _list_index(node, part, key)
            node = node[index]
            continue
        if part not in node:
            node[part] = [] if nxt.isdigit() else {}
        node = node[part]
    last = parts[-1]
    if isinstance(node, list):
        node[_list_index(node, last, key)] = value
    elif isinstance(node, dict):
        node[last] = value
    else:
        raise CaseError(f"{key}: {'.'.join(parts[:-1])} is not a table")


def _list_index(node: list, part: str, key: str) -> int:
    if not part.isdigit():
        raise CaseError(f"{key}: {part!r} must be a list index")
    index = int(part)
    if index == len(node):
        node.append({})
    if index > len(node):
        raise CaseError(f"{key}: index {index} out of range (there are {len(node)} entries)")
    return index


def resolve_case(source: str | Path | dict, overrides: list[str] | None = None,
                 dx: float | None = None, end_time: float | None = None) -> Case:
    """Defaults < case (name, path or dict) < ``--set`` overrides < ``--dx`` / ``--end-time``."""
    data = copy.deepcopy(source) if isinstance(source, dict) else load_case_dict(source)
    for text in overrides or []:
        key, value = parse_override(text)
        set_path(data, key, value)
    if dx is not None:
        set_path(data, "particles.dx", float(dx))
    if end_time is not None:
        set_path(data, "time.end", float(end_time))
    try:
        case = Case.model_validate(data)
    except ValidationError as err:
        raise CaseError(_format_validation_error(err)) from None
    check_geometry(case)
    return case


_IDENT = re.compile(r"^[A-Za-z_][\w\-]*$")
_TYPE_TAGS = {"float", "int", "str", "bool", "list", "dict", "tuple", "none", "literal", "union"}


def _key_of(loc) -> str:
    """A pydantic error location as a case key: the branch tags of unions
    (``literal['auto']``, ``function-after[...]``, ``float``) are left out."""
    parts = []
    for part in loc:
        if isinstance(part, int):
            parts.append(str(part))
        elif _IDENT.match(str(part)) and str(part) not in _TYPE_TAGS and "-" not in str(part):
            parts.append(str(part))
    return ".".join(parts) or "case"


def _format_validation_error(err: ValidationError) -> str:
    errors = err.errors()
    first = errors[0]
    key = _key_of(first["loc"])
    same = [e for e in errors if _key_of(e["loc"]) == key]
    messages = []
    for e in same:
        message = e["msg"]
        if e["type"] == "extra_forbidden":
            message = "unknown key"
        elif message.startswith("Value error, "):
            message = message[len("Value error, "):]
        if message not in messages:
            messages.append(message)
    message = "; or ".join(messages)  # a union: what each accepted form wanted
    got = first.get("input")
    if first["type"] not in ("extra_forbidden", "missing") and not isinstance(got, (dict, list)):
        message += f" (got {got!r})"
    more = len(errors) - len(same)
    suffix = f" [and {more} more problem{'s' if more > 1 else ''}]" if more else ""
    return f"{key}: {message}{suffix}"


def check_geometry(case: Case) -> None:
    """Reject impossible geometry with a message naming the key."""
    from .geometry import GeometryError, build_tank

    try:
        tank = build_tank(case)
    except GeometryError as err:
        raise CaseError(str(err)) from None
    (lx, ly), (ux, uy) = tank.lower, tank.upper
    dx = case.particles.dx
    if dx >= min(ux - lx, uy - ly):
        raise CaseError(f"particles.dx: {dx} m is not smaller than the tank ({ux - lx:g} × {uy - ly:g} m)")
    if not case.fill:
        raise CaseError("fill: the case has no fluid; add a [[fill]] block")
    eps = 1e-9
    for index, (x0, x1, y0, y1) in enumerate(case.fill_boxes()):
        corners = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
        if case.fill[index].depth is not None:
            corners = np.array([[0.5 * (x0 + x1), y1]])  # a layer: its surface must be in the tank
        if not np.all(tank.contains(corners, margin=-eps * max(ux - lx, 1.0))):
            raise CaseError(f"fill.{index}: block x=[{x0}, {x1}] y=[{y0}, {y1}] lies outside the "
                            f"tank ({lx:g}..{ux:g}, {ly:g}..{uy:g} m)")
        if (x1 - x0) < dx or (y1 - y0) < dx:
            raise CaseError(f"fill.{index}: block is thinner than one particle spacing dx = {dx} m")
    for index, probe in enumerate(case.probe):
        if probe.position is not None:
            if not tank.contains(np.array([probe.position], float), margin=-1e-6)[0]:
                raise CaseError(f"probe.{index}.position: {probe.position} lies outside the tank")
        if probe.x is not None and not (lx <= probe.x <= ux):
            raise CaseError(f"probe.{index}.x: {probe.x} lies outside the tank ({lx:g}..{ux:g}) m")
    names = [p.name for p in case.probe]
    if len(set(names)) != len(names):
        raise CaseError("probe: probe names must be unique")
    from .geometry import baffle_polygon

    for index, baffle in enumerate(case.baffle):
        try:
            polygon = baffle_polygon(baffle, tank)
        except GeometryError as err:
            raise CaseError(f"baffle.{index}.{err}") from None
        if not np.all(tank.contains(polygon, margin=-1e-6)):
            raise CaseError(f"baffle.{index}: the baffle reaches outside the tank")
    if case.time.dt != "auto":
        from .simulation import stable_time_step

        limit = stable_time_step(case)
        if case.time.dt > limit:
            raise CaseError(f"time.dt: {case.time.dt:g} s is above the stability limit {limit:.3g} s "
                            "(CFL 0.4·h/c0, force and viscous limits); use a smaller dt or \"auto\"")
    if case.motion.type != "none":
        from .motion import build_motion

        build_motion(case)  # reads and checks a table file, segment order


def case_to_toml(case: Case) -> str:
    """The fully resolved case as TOML (None-valued optional keys left out)."""
    return tomli_w.dumps(_drop_none(case.model_dump()))


def _drop_none(value):
    if isinstance(value, dict):
        return {k: _drop_none(v) for k, v in value.items() if v is not None}
    if isinstance(value, list):
        return [_drop_none(v) for v in value]
    return value
