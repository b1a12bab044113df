"""The case schema: every option, its default, unit and meaning, in one place — options only.

A case is resolved in layers: the defaults below < a case file (TOML) < command-line
overrides (``--set section.key=value``, ``--dx``, ``--end-time``).  Unknown keys and wrong
types are errors (:class:`~sloshsph.errors.CaseError`, one line naming the key).  What follows
from the options — sound speed, smoothing lengths, wall spacing and layers, the stable Δt —
is derived once, in :mod:`sloshsph.setup`, which also checks the geometry
(:func:`sloshsph.setup.resolve_case` is the whole pipeline).

The key names here are a public interface (other tools write case files): keep them, add
aliases rather than rename.
"""

from __future__ import annotations

import copy
import difflib
import re
import tomllib
from importlib import resources
from pathlib import Path
from typing import Annotated, Any, Literal, Union

import tomli_w
from pydantic import Field, ValidationError, create_model, field_validator, model_validator

from .boundaries import BOUNDARIES
from .errors import CaseError
from .geometry import BAFFLE_SHAPES, TANK_SHAPES
from .integrators import INTEGRATORS
from .kernels import KERNELS
from .motion import MOTIONS
from .options import Auto, Section
from .structure import StructureOptions


# [x, y], [x0, x1], [horizontal, vertical]: two finite numbers
Pair = Annotated[list[Annotated[float, Field(allow_inf_nan=False)]], Field(min_length=2, max_length=2)]
Point = Annotated[list[Annotated[float, Field(allow_inf_nan=False)]], Field(min_length=2, max_length=3)]  # 2D or 3D


_Section = Section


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
        9.81, description="gravity [m/s²]: a magnitude (pointing down: -y in 2D, -z in 3D) or a vector "
        "[gx, gy] (2D) / [gx, gy, gz] (3D)")
    gamma: float = Field(7.0, gt=1, description="Tait exponent γ [-] (Batchelor 1967)")

    @field_validator("gravity")
    @classmethod
    def _gravity_shape(cls, value):
        if isinstance(value, list) and len(value) not in (2, 3):
            raise ValueError("gravity vector must have 2 components [gx, gy] (2D) or 3 [gx, gy, gz] (3D)")
        return value


class TankSection(_Section):
    shape: str = Field("rectangle", description='tank outline: "rectangle", "chamfered" or "polygon" (2D); '
                       '"box", "prismatic" (the chamfered section in y–z extruded along x), "cylinder" (horizontal, '
                       'axis along x, diameter = height, flat heads), "mesh" (a closed surface file) — 3D: x along the length, y across, z up')
    width: float = Field(1.0, gt=0, description="inner width [m] (3D: the length, along x); tank frame origin at the "
                         "bottom-left inner corner")
    breadth: Union[float, None] = Field(None, gt=0, description="box (3D): inner breadth, along y [m]")
    file: str = Field("", description='mesh (3D): the closed surface (STL, OBJ, PLY; beside the case file), '
                      "placed with its bounding box from the origin, z up")
    scale: float = Field(1.0, gt=0, description="mesh: the factor to metres of the file's coordinates (0.001: mm)")
    height: float = Field(1.0, gt=0, description="inner height [m]")
    head_depth: float = Field(0.0, ge=0, description="cylinder (3D): depth of each dished (semi-ellipsoidal) head "
                                               "beyond the shell [m]; 0: flat heads (height/4: the 2:1 head)")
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
        return _one_of(value, TANK_SHAPES)


class FillBlock(_Section):
    x: Union[Pair, None] = Field(None, description="[x0, x1] of a fluid block [m] (tank frame)")
    y: Union[Pair, None] = Field(None, description="[y0, y1] of a fluid block [m] (tank frame)")
    z: Union[Pair, None] = Field(None, description="3D: [z0, z1] of a fluid block [m] (tank frame; z up)")
    depth: Union[float, None] = Field(None, gt=0, description="full-width layer of this depth [m]")
    volume: Union[float, None] = Field(None, gt=0, description="a layer holding this volume [m³; 2D: m² per metre "
                                       "of depth], its depth found from the tank's shape (replaced by that depth "
                                       "when the case is resolved)")
    fraction: Union[Annotated[float, Field(gt=0, le=1)], None] = Field(
        None, description='a layer filled to this fraction of the tank\'s height [-], 0.3 or "30%": depth = '
        "fraction × the height from the tank's lowest to its highest point (the inner height; a cylinder's "
        "diameter) (replaced by that depth when the case is resolved)")
    wave_amplitude: float = Field(0.0, description="depth layer: surface starts as depth + a·cos(nπx/L) [m]")
    wave_mode: int = Field(1, ge=0, description="depth layer: sloshing mode n of the initial surface [-] (3D: "
                           "the mode number m along x)")
    wave_mode_y: int = Field(0, ge=0, description="3D depth layer: the mode number n along y of the initial "
                             "wave (mode (m, n); 2D: unused)")
    wave_start: Literal["elevation", "velocity"] = Field(
        "elevation", description='"elevation": the surface starts displaced, at rest (column-hydrostatic '
        'pressure); "velocity": the surface starts flat with the linear mode\'s velocity field, '
        "which reaches the amplitude a a quarter period later (a clean single-mode start)")

    @field_validator("fraction", mode="before")
    @classmethod
    def _percent(cls, value):
        """ "30%" (or "30 %") as 0.3; a number as it is."""
        if isinstance(value, str):
            text = value.strip()
            try:
                value = float(text[:-1]) / 100.0 if text.endswith("%") else float(text)
            except ValueError:
                raise ValueError('must be a fraction of the height (0.3) or a percentage ("30%")') from None
        if isinstance(value, (int, float)) and not isinstance(value, bool) and value > 1:
            raise ValueError(f'{value:g} is more than the whole height: at most 1 (or "100%")')
        return value

    @model_validator(mode="after")
    def _one_form(self):
        given = [name for name in ("depth", "volume", "fraction") if getattr(self, name) is not None]
        corners = [name for name in ("x", "y", "z") if getattr(self, name) is not None]
        if len(given) > 1 or (given and given[0] != "depth" and corners):
            raise ValueError(f"give one of depth, volume, fraction or x/y, not two of them (got "
                             f"{' and '.join(given + (['/'.join(corners)] if corners else []))}; "
                             "to change the form, give the whole block: --set 'fill=[{fraction = 0.3}]')")
        if self.volume is not None:
            if self.wave_amplitude:
                raise ValueError("wave_amplitude needs a depth layer (give depth, not volume)")
            return self
        if self.fraction is not None:  # a depth once resolved (setup.resolve_case), checked as one then
            return self
        if self.depth is None and (self.x is None or self.y is None):
            raise ValueError("give either depth, volume, fraction or both x = [x0, x1] and y = [y0, y1]")
        if self.depth is not None and (self.x is not None or self.y is not None or self.z is not None):
            raise ValueError("give either depth or x/y, not both")
        if self.wave_amplitude and self.depth is None:
            raise ValueError("wave_amplitude needs a depth layer")
        if self.depth is not None and abs(self.wave_amplitude) >= self.depth:
            raise ValueError("wave_amplitude must be smaller than the depth")
        for name in ("x", "y", "z"):
            value = getattr(self, name)
            if value is not None and (len(value) != 2 or value[1] <= value[0]):
                raise ValueError(f"{name} must be [low, high] with low < high")
        return self


class ArtificialViscosity(_Section):
    alpha: float = Field(0.02, ge=0, description="linear coefficient α [-] (Monaghan 1992)")
    beta: float = Field(0.0, ge=0, description="quadratic coefficient β [-] (Monaghan 1992)")
    walls: bool = Field(
        True, description="apply it to fluid–wall pairs too; false: between fluid particles only (along "
        "the pair's line, oblique to a wall, fluid sliding past wall particles reads as compression and is "
        "braked: Lobovsky's surge reaches the far wall ~0.025 s late with it, validation/RESULTS.md)")


class DensityDiffusion(_Section):
    type: Literal["none", "molteni", "fourtakas", "antuono"] = Field(
        "fourtakas", description='δ-SPH term: "none", "molteni" (Molteni & Colagrossi 2009), '
        '"fourtakas" (Fourtakas et al. 2019, hydrostatic part removed) or "antuono" (Antuono et al. 2010, '
        'with the renormalised density gradient: the linear part removed)')
    delta: float = Field(0.1, ge=0, le=1, description="δ coefficient [-]")


class Shifting(_Section):
    type: Literal["none", "lind", "delta_plus"] = Field(
        "none", description='particle shifting (sloshsph.physics.shifting): "none", "lind" (Lind et al. 2012, '
        'D = A·h·|u|·Δt of Skillen et al. 2013) or "delta_plus" (Sun et al. 2017); surface particles (Marrone '
        'et al. 2010 λ < 0.55) are not shifted, near-surface ones (λ < 0.9) only along the surface')
    coefficient: Union[Auto, Annotated[float, Field(gt=0)]] = Field(
        "auto", description='"lind": A [-], "auto" 2; "delta_plus": the factor on δu = −4·h·U_max·∇C, "auto" 1')


class Riemann(_Section):
    type: Literal["none", "low_dissipation", "full"] = Field(
        "none", description='Riemann-solver SPH (Zhang, Hu & Adams 2017) in place of the artificial viscosity '
        '(ignored when on) and the plain continuity term: "none", "low_dissipation" (their limiter, '
        'β = min(η·max(U_L − U_R, 0), c0)) or "full" (β = c0, the linearised solver\'s full dissipation)')
    eta: float = Field(3.0, gt=0, description="the low-dissipation limiter's η [-] (Zhang et al. 2017: 3)")
    hydrostatic: bool = Field(
        True, description="leave the hydrostatic pressure difference ρ0·g·x_ij out of the solver's density "
        "flux (as Fourtakas et al. 2019 do for δ-SPH): without it the flux drains a still tank (measured on "
        "the hydrostatic case at 20 mm: its bottom probe fell from 0.82 to 0.67 ρgH in 1.5 s); false: Zhang et "
        "al.'s form")


class _SphOptions(_Section):
    kernel: str = Field("wendland_c2", description='"cubic_spline", "gaussian" or "wendland_c2"')
    h_factor: float = Field(1.5, gt=0.5, le=3, description="fluid smoothing length h = κ·dx, κ [-]")
    boundary_h_factor: Union[Auto, Annotated[float, Field(gt=0.5, le=3)]] = Field(
        "auto", description='wall smoothing length h_vp = κ_vp·Δx_vp [-]; "auto": 1.2 (the thesis)'
        " for zero-pressure virtual particles; for walls with a pressure h_vp = h")
    boundary: str = Field("coulomb", description='"coulomb" (the thesis), "lennard_jones" '
                          '(Monaghan 1994), "dynamic" (Crespo et al. 2007), "adami" (Adami et al. 2012) or "mdbc" '
                          '(modified dynamic, English et al. 2022)')
    wall_pressure: Literal["auto", "zero", "extrapolated"] = Field(
        "auto", description='pressure of repulsive-wall particles in the SPH sums: "zero" (virtual '
        'particles at ρ0, Liu & Liu 2003, as in the thesis) or "extrapolated" from the fluid '
        '(Adami et al. 2012); "auto": extrapolated. Dynamic walls always use their own density')
    wall_tension: bool = Field(
        True, description="walls with extrapolated pressure: let a fluid–wall pair pull the fluid towards the "
        "wall where p_f/ρ_f² + p_w/ρ_w² < 0 and the wall pressure go below 0 (Adami et al. 2012 as written); "
        "false: such walls push and never pull, their pressure ≥ 0 (as DualSPHysics keeps its wall density ≥ ρ0): "
        "no splash droplet clings to a wall or is sucked through it, but a full closed tank or a dam-break "
        "impact loses the tension the wall must hold (see the README, Walls)")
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
    kernel_gradient_correction: Literal["none", "conservative", "consistent"] = Field(
        "none", description='correct the kernel gradient of the pressure term by L_i = [Σ V_j ∇W_ij ⊗ x_ji]⁻¹ '
        '(Bonet & Lok 1999): "conservative": (p_i/ρ_i² L_i + p_j/ρ_j² L_j)·∇W_ij (momentum conserved, exact '
        'where L is uniform); "consistent": (p_i/ρ_i² + p_j/ρ_j²)·L_i∇W_ij (the pressure gradient exact for a '
        'linear field where p_i = 0, momentum not conserved exactly); "none"')
    neighbors: Literal["cell_list", "all_pairs"] = Field(
        "cell_list", description="neighbour search: cell-linked list, or the all-pair reference")
    sort_interval: int = Field(100, ge=0, description="re-sort particles by cell every N steps (0: never); "
                               "100 measured fastest on benchmark-dam-break (benchmarks/RESULTS.md)")
    pair_list_skin: Union[Auto, Annotated[float, Field(ge=0, le=1)]] = Field(
        "auto", description="keep the pairs found within (1 + skin)·the support radius for as long as they "
        "hold every pair (a Verlet list, rebuilt when two particles may have closed the skin), the skin a "
        "fraction of the support radius; 0: find the pairs in the cells at every evaluation; "
        '"auto": 0.1 in 3D, 0 in 2D (benchmarks/RESULTS.md). The same pairs interact either way; the '
        "order of their sums differs (round-off)")
    artificial_viscosity: ArtificialViscosity = Field(default_factory=ArtificialViscosity)
    density_diffusion: DensityDiffusion = Field(default_factory=DensityDiffusion)
    shifting: Shifting = Field(default_factory=Shifting)
    riemann: Riemann = Field(default_factory=Riemann)

    @field_validator("kernel")
    @classmethod
    def _known_kernel(cls, value: str) -> str:
        return _one_of(value, KERNELS)

    @field_validator("boundary")
    @classmethod
    def _known_boundary(cls, value: str) -> str:
        return _one_of(value, BOUNDARIES)


# each wall treatment's own options, declared in its module (``Options``), are a table of [sph]
# named after the treatment: [sph.coulomb], [sph.lennard_jones]
SphSection = create_model(
    "SphSection", __base__=_SphOptions, __doc__="The [sph] section: method options (see each field).",
    **{t.name: (t.Options, Field(default_factory=t.Options, description=f"{t.name} wall constants"))
       for t in BOUNDARIES.values() if t.Options is not None})


class OutputSection(_Section):
    probe_interval: float = Field(1.0e-3, gt=0, description="probe sampling interval [s] (1 kHz): "
                                  "probes.csv, forces.csv and motion.csv have a row at every multiple of it, "
                                  "interpolated linearly in time between the steps either side")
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
    wall_panels: bool = Field(False, description="a panel on each wall of the tank: 2D each edge of the outline "
                              "(wall0, wall1, … counter-clockwise from its first vertex), 3D box the six faces "
                              "(floor, roof, wall_x0, wall_x1, wall_y0, wall_y1): their mean pressure and "
                              "normal force in probes.csv")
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
    final_checkpoint: bool = Field(True, description="write a checkpoint when the run completes, so that "
                                   "sloshsph run --resume OUT --end-time T can extend it")
    loads_from: Union[Auto, Annotated[float, Field(ge=0)]] = Field(
        "auto", description="time from which loads count [s]: the maxima of summary.json, impacts.csv, the "
        'report and compare; "auto": after the first acoustic period max(2·W, 4·H)/c0 (W, H the fluid\'s '
        "width and height), when the weakly-compressible start rings")


PROBE_UNITS = {"pressure": "Pa", "point_pressure": "Pa", "front": "m", "elevation": "m"}  # each probe type's reading
PRESSURE_PROBES = ("pressure", "point_pressure")  # the probe types that read a pressure


class Probe(_Section):
    name: str = Field(..., description="column name in probes.csv")
    type: Literal["pressure", "point_pressure", "front", "elevation"] = Field(
        ..., description='probe kind: "pressure" a wall transducer (its position on a wall of the tank, a baffle '
        'or an obstacle, within dx/10), "point_pressure" the pressure at a point in the liquid, "elevation" a '
        'wave gauge, "front" the leading edge')
    diameter: float = Field(0.0, ge=0, description="pressure: sensor face diameter [m]; the reading "
                            "is the mean over 5 points across the face (0: a point sensor)")
    position: Union[Point, None] = Field(None, description="pressure: point [x, y] (3D: [x, y, z]) in the "
                                               "tank frame [m]")
    offset: Union[Auto, Annotated[float, Field(ge=0)]] = Field(
        "auto", description="pressure: distance the sampling point is moved from the wall into "
        'the fluid along the wall normal [m]; "auto": one fluid smoothing length h')
    x: Union[float, None] = Field(None, description="elevation: gauge abscissa in the tank frame [m]")
    y: Union[float, None] = Field(None, description="elevation (3D): the gauge's y in the tank frame [m]")
    low_pass: float = Field(0.0, ge=0, description="pressure: the transducer's bandwidth [Hz]: the reading is the "
                            "first-order (RC) low-pass of the pressure, updated at every time step, with this "
                            "cut-off (0: the instantaneous pressure); probes.csv samples it every "
                            "output.probe_interval, the experiment's sampling period")

    @model_validator(mode="after")
    def _fields_for_type(self):
        if self.type in PRESSURE_PROBES and (self.position is None or len(self.position) not in (2, 3)):
            raise ValueError(f"a {self.type} probe needs position = [x, y] (3D: [x, y, z])")
        if self.type == "point_pressure" and (self.diameter or self.offset != "auto"):
            raise ValueError("diameter and offset belong to a wall transducer (type = \"pressure\"); a "
                             "point_pressure probe reads at its position")
        if self.type == "elevation" and self.x is None:
            raise ValueError("an elevation probe needs x")
        if self.low_pass and self.type not in PRESSURE_PROBES:
            raise ValueError("low_pass is a pressure transducer's bandwidth")
        return self


class Panel(_Section):
    name: str = Field(..., description="column name in probes.csv: the panel's mean pressure [Pa]; <name>_force "
                      "its normal force [N; 2D: N/m]")
    points: list[Point] = Field(..., min_length=2, description="2D: the segment's two ends [[x0, y0], [x1, y1]] "
                                "on a wall; 3D: the corners of a rectangle or polygon on a wall face, in order "
                                "[[x, y, z], …], in the tank frame [m]")


class MotionSegment(_Section):
    type: Literal["sinusoid", "roll", "pitch", "yaw", "critically_damped"] = Field(
        ..., description='segment law ("pitch", "yaw": 3D rotations about y and z)')
    until: float = Field(..., gt=0, description="end time of the segment [s] (the last one goes on)")
    direction: Literal["x", "y", "z"] = Field("x", description="sinusoid/critically_damped: axis")
    amplitude: float = Field(0.0, description="sinusoid [m] / roll [deg] amplitude")
    period: float = Field(1.0, gt=0, description="period [s]")
    phase: float = Field(0.0, description="phase [deg]")
    ramp: float = Field(0.0, ge=0, description="smooth ramp-in time from t = 0 [s]")
    target: float = Field(0.0, description="critically_damped: final displacement [m]")
    rate: float = Field(1.0, gt=0, description="critically_damped: rate λ [1/s] of x'' + 2λx' + λ²(x − X) = 0")


class MotionComponent(_Section):
    dof: Literal["surge", "sway", "heave", "roll", "pitch", "yaw"] = Field(..., description="six_dof: the degree of freedom")
    amplitude: float = Field(0.0, description="amplitude [m] (surge, sway, heave) or [deg] (roll, pitch, yaw)")
    period: float = Field(1.0, gt=0, description="period [s]")
    phase: float = Field(0.0, description="phase φ [deg] of A·sin(2πt/T + φ)")
    ramp: float = Field(0.0, ge=0, description="smooth ramp-in time from t = 0 [s]")


class MotionSection(_Section):
    """Rigid tank motion (see :mod:`sloshsph.motion` for the laws and sign conventions)."""

    type: str = Field("none", description='"none", "sinusoid", "roll", "table", "piecewise" (= "composite"), '
                      '"structure" (the tank on a structure that the liquid moves: [motion.structure]); 3D also '
                      '"pitch" and "yaw" (rotations about y and z; "roll" is then about x) and "six_dof" '
                      '([[motion.components]])')
    direction: Literal["x", "y", "z"] = Field("x", description='sinusoid: 2D "x" sway or "y" heave; 3D "x" surge, '
                                              '"y" sway, "z" heave')
    amplitude: float = Field(0.0, description="sinusoid: amplitude [m]; roll: amplitude [deg]")
    period: float = Field(1.0, gt=0, description="sinusoid/roll: period [s]")
    phase: float = Field(0.0, description="sinusoid/roll: phase φ [deg] of A·sin(2πt/T + φ)")
    ramp: float = Field(0.0, ge=0, description="smooth ramp-in time [s] (amplitude × (1 − cos(πt/ramp))/2)")
    pivot: Union[Auto, Point] = Field(
        "auto", description='roll/table/structure: pivot [x, y] (3D: [x, y, z]) in the tank frame [m]; "auto": '
        'centre of the bottom')
    file: str = Field("", description="table: CSV/whitespace file of the motion (relative to the case file)")
    columns: list[str] = Field(["t", "x", "y", "theta"], description='table: column names in file order, '
                               'from "t", "x" [m], "y" [m], "theta" [deg], "skip"')
    delimiter: Union[str, None] = Field(",", description='table: column separator, one character ("": whitespace)')
    skip_rows: int = Field(0, ge=0, description="table: header rows to skip (# lines are skipped anyway)")
    segments: list[MotionSegment] = Field(default_factory=list, description="piecewise: the segments in time order")
    components: list[MotionComponent] = Field(default_factory=list, description="six_dof (3D): the sinusoids, "
                                              "each on one degree of freedom, summed")
    hold_last: bool = Field(False, description="table: after the table's last time hold its last position "
                            "(false: a run that goes on longer than the table is refused)")
    structure: StructureOptions = Field(default_factory=StructureOptions,
                                        description="structure: its degrees of freedom, springs, dampers, friction, "
                                        "moving masses, loads and base motion (sloshsph.structure)")

    @field_validator("type")
    @classmethod
    def _known_motion(cls, value: str) -> str:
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
        bad = [c for c in value if c not in ("t", "x", "y", "z", "theta", "roll", "pitch", "yaw", "skip")]
        if bad or "t" not in value:
            raise ValueError('columns must include "t" and use only t, x, y, theta, skip (3D: also z and one of '
                             'roll, pitch, yaw)')
        return value


class Baffle(_Section):
    """An internal solid fixed to the tank, made of wall particles."""

    shape: str = Field(..., description='"vertical" plate, "arrow" (stem + arrow head), "polyline", '
                                        '"perforated" (a vertical plate with slots)')
    x: float = Field(0.0, description="abscissa of the baffle's centre line in the tank frame [m]")
    height: float = Field(0.0, ge=0, description="vertical/arrow: height from the bottom (or roof) [m]")
    thickness: float = Field(..., gt=0, description="plate / stem / polyline thickness [m]")
    mount: Literal["bottom", "roof"] = Field("bottom", description="vertical/arrow: standing on the bottom or hung from the roof")
    head_width: float = Field(0.0, ge=0, description="arrow: width of the arrow head's base [m]")
    head_angle: float = Field(90.0, gt=0, lt=180, description="arrow: opening angle at the tip [deg]")
    points: list[Pair] = Field(default_factory=list, description="polyline: [[x, y], ...] centre line [m] (3D: [[x, z], ...] "
                                "transverse, [[y, z], ...] longitudinal)")
    openings: int = Field(3, ge=0, description="perforated: number of horizontal slots through the plate")
    porosity: float = Field(0.2, gt=0, lt=1, description="perforated: open fraction of the plate's height, shared "
                                                         "among the openings")
    opening_height: float = Field(0.0, ge=0, description="perforated: height of each opening [m] (0: from porosity)")
    orientation: Literal["transverse", "longitudinal"] = Field(
        "transverse", description="3D: a baffle across the breadth at x (drawn in x–z), or along the length at y "
                                  "(drawn in y–z)")
    y: float = Field(0.0, description="3D, longitudinal: ordinate of the plate's mid-plane in the tank frame [m]")

    @field_validator("shape")
    @classmethod
    def _known_shape(cls, value: str) -> str:
        return _one_of(value, BAFFLE_SHAPES)


class Obstacle(_Section):
    """3D: a solid box fixed to the tank (an obstacle, or a plate baffle as a thin box), made
    of wall particles; its load is reported as body ``obstacle<k>``."""

    x: Pair = Field(..., description="[x0, x1] of the box in the tank frame [m]")
    y: Pair = Field(..., description="[y0, y1] of the box [m]")
    z: Pair = Field(..., description="[z0, z1] of the box [m] (z up)")

    @model_validator(mode="after")
    def _ordered(self):
        for name in ("x", "y", "z"):
            low, high = getattr(self, name)
            if high <= low:
                raise ValueError(f"{name} must be [low, high] with low < high")
        return self


class Case(_Section):
    case: CaseInfo = Field(default_factory=CaseInfo)
    time: TimeSection = Field(default_factory=TimeSection)
    particles: ParticlesSection = Field(default_factory=ParticlesSection)
    fluid: FluidSection = Field(default_factory=FluidSection)
    tank: TankSection = Field(default_factory=TankSection)
    fill: list[FillBlock] = Field(default_factory=list)
    motion: MotionSection = Field(default_factory=MotionSection)
    baffle: list[Baffle] = Field(default_factory=list)
    obstacle: list[Obstacle] = Field(default_factory=list)
    sph: SphSection = Field(default_factory=SphSection)
    output: OutputSection = Field(default_factory=OutputSection)
    probe: list[Probe] = Field(default_factory=list)
    panel: list[Panel] = Field(default_factory=list)


def _one_of(value: str, registry: dict) -> str:
    """``value`` when it names an entry of ``registry``; the error lists them (the value the
    user gave is added once, by :func:`_format_validation_error`)."""
    if value not in registry:
        raise ValueError(f"must be one of {', '.join(repr(k) for k in registry)}")
    return value


# --------------------------------------------------------------------------------------------
# resolving: defaults < case file < overrides
# --------------------------------------------------------------------------------------------
def builtin_case_names() -> list[str]:
    folder = resources.files("sloshsph") / "cases"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


def builtin_case_descriptions() -> dict[str, str]:
    """{name: one-line description} of the built-in cases, by name."""
    return {name: load_case_dict(name).get("case", {}).get("description", "") for name in builtin_case_names()}


def load_case_dict(source: str | Path) -> dict:
    """Read a case by built-in name or TOML path into a plain dict."""
    text, origin = None, str(source)
    path = Path(source)
    if path.is_dir():
        hint = (f"; it holds a run: sloshsph run {path / 'config.toml'} runs its case again, "
                f"sloshsph run --resume {path} continues it") if (path / "config.toml").is_file() else \
            "; give the case file (.toml) itself"
        raise CaseError(f"case: {origin!r} is a folder, not a case file{hint}")
    if path.suffix == ".toml" or path.exists():
        if not path.is_file():
            raise CaseError(f"case: file {origin!r} not found")
        try:
            text = path.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            raise CaseError(f"case: {origin} is not a text (TOML) file") from None
        except OSError as err:
            raise CaseError(f"case: cannot read {origin} ({err.strerror or err})") from None
    else:
        folder = resources.files("sloshsph") / "cases"
        candidate = folder / f"{source}.toml"
        if not candidate.is_file():
            raise CaseError(f"case: {origin!r} is neither a TOML file nor a built-in case"
                            f"{did_you_mean(str(source), builtin_case_names())} (sloshsph cases lists them)")
        text = candidate.read_text(encoding="utf-8")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise CaseError(f"case: {origin} is not valid TOML: {err}") from None
    if path.is_file() and isinstance(data.get("case", {}), dict):
        data.setdefault("case", {}).setdefault("source_dir", str(path.resolve().parent))
    return data


def did_you_mean(word: str, known) -> str:
    """"; did you mean 'x'?" for the names of ``known`` closest to a mistyped ``word``
    (difflib), or "" when none is close: a hint instead of a list of every name."""
    close = difflib.get_close_matches(word, list(known), n=3, cutoff=0.6)
    if not close:
        return ""
    return f"; did you mean {' or '.join(repr(c) for c in close)}?"


def _fields_at(loc) -> list[str]:
    """The keys of the table at a pydantic error location (``("sph", "bogus")``: those of
    [sph]), walking :class:`Case`'s fields; [] where the path leaves the schema."""
    model = Case
    for part in loc:
        if isinstance(part, int):
            continue
        field = model.model_fields.get(str(part)) if isinstance(model, type) else None
        if field is None:
            return []
        model = _section_in(field.annotation)
        if model is None:
            return []
    return [name for name in model.model_fields if name != "source_dir"]


def _section_in(annotation):
    """The Section class an annotation holds (itself, in a list or a Union), else None."""
    if isinstance(annotation, type) and issubclass(annotation, Section):
        return annotation
    for arg in getattr(annotation, "__args__", ()):
        found = _section_in(arg)
        if found is not None:
            return found
    return None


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


def validate_case(source: str | Path | dict, overrides: list | None = None,
                  dx: float | None = None, end_time: float | None = None, model: type | None = None):
    """Defaults < case (name, path or dict) < overrides < ``--dx`` / ``--end-time``, checked
    against the schema (types, ranges, known keys and registry names) as a ``model`` (default
    :class:`Case`).  An override is a ``"key=value"`` string as ``--set`` takes it, or a
    (key, value) pair.  The geometry and the time step are checked by
    :func:`sloshsph.setup.resolve_case`, which users call."""
    data = copy.deepcopy(source) if isinstance(source, dict) else load_case_dict(source)
    for item in overrides or []:
        key, value = item if isinstance(item, tuple) else parse_override(item)
        set_path(data, key, copy.deepcopy(value))
    if dx is not None:
        set_path(data, "particles.dx", float(dx))
    if end_time is not None:
        set_path(data, "time.end", float(end_time))
    try:
        return (model or Case).model_validate(data)
    except ValidationError as err:
        raise CaseError(_format_validation_error(err)) from None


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
            known = _fields_at(e["loc"][:-1])
            hint = did_you_mean(str(e["loc"][-1]), known)
            message = "unknown key" + (f" ({hint[2:]})" if hint else f" (known: {', '.join(known)})" if known else "")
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


def case_to_toml(case: Case) -> str:
    """The fully resolved case as TOML (None-valued optional keys left out)."""
    return tomli_w.dumps(drop_none(case.model_dump()))


def commented_toml(case: Case, all_keys: bool = True, source_dir: bool = False) -> str:
    """The resolved case as TOML with each key's unit and meaning as a comment above it (the
    field descriptions of this schema), without the internal ``case.source_dir`` (unless
    ``source_dir``); it reads back as the same case.  ``all_keys=False``: keys that do not
    apply to the case's dimension and shapes (:func:`_applies`) and hold their default are
    left out (``sloshsph show-config``; ``--all`` keeps them)."""
    lines = ["# The resolved case (defaults < case file < overrides); each key's unit and meaning above it.",
             "# Run it as it is: sloshsph run this.toml"]
    hidden: list[str] = []
    context = None if all_keys else {"dim": _dimension(case), "boundary": case.sph.boundary, "hidden": hidden}
    _commented_table(lines, case, "", None, context, source_dir)
    if hidden:
        shape = case.tank.shape
        lines += ["", f"# {len(hidden)} keys and tables that do not apply to this {_dimension(case)}D {shape!r} "
                  "case (its tank shape, motion, probe types, wall treatment) are left out, at their defaults; "
                  "sloshsph show-config --all lists every key"]
    return "\n".join(lines) + "\n"


_BRACKET = re.compile(r"(\w*)\s*\[([^\[\]]*)\]")
_ROTATIONS = ("roll", "pitch", "yaw")


def unit_of(key: str, case=None) -> str:
    """The unit of a dotted case key, as its field description in this schema gives it in
    brackets (the comment :func:`commented_toml` writes above the key): ``"motion.period"`` →
    ``"s"``, ``"fill.0.depth"`` → ``"m"``, ``"sph.artificial_viscosity.alpha"`` → ``"-"``;
    ``""`` for a table, a key without a unit or an unknown key.  A description with one unit
    per variant ("sinusoid: amplitude [m]; roll: amplitude [deg]", "spring [N/m] or torsional
    spring [N·m/rad]") gives the first, or with ``case`` (a resolved case) the one of the case's
    variant: its section's type, shape or dof, a rotation (roll, pitch, yaw) the angular one.
    For figure axes and tables (``study.png``): one source of units, the schema."""
    cls, obj, owner, field, rotation = Case, case, None, None, False
    for part in key.split("."):
        if part.isdigit():  # an entry of an array of tables: the class stays the entry's
            index = int(part)
            obj = obj[index] if isinstance(obj, list) and index < len(obj) else None
            field = None
            continue
        if cls is None or part not in cls.model_fields:
            return ""
        field = cls.model_fields[part]
        owner, obj = obj, (getattr(obj, part, None) if obj is not None else None)
        cls = _section_of(field.annotation)
        rotation = rotation or part in _ROTATIONS
    if field is None or cls is not None or not field.description:
        return ""  # a table, an entry of an array of tables, or a key without a description
    variant = next((getattr(owner, a) for a in ("type", "shape", "dof") if isinstance(getattr(owner, a, None), str)),
                   None)
    rotation = rotation or variant in _ROTATIONS
    units = []  # (unit, labels of the clause it stands in, the word before it)
    for clause in re.split(r";(?![^\[]*\])", field.description):  # at the ";" outside brackets
        label = re.match(r"\s*([\w/]+):\s", clause)
        labels = set(label.group(1).split("/")) if label else set()
        for word, inside in _BRACKET.findall(clause):
            unit = inside.split(";")[0].strip()  # "[m³; 2D: m² per metre of depth]": m³
            if unit and "," not in unit and "..." not in unit:
                units.append((unit, labels, word))
    if not units:
        return ""
    if variant is not None:
        for names in ({variant}, {"roll"} if variant in _ROTATIONS else set()):
            hit = next((u for u, labels, word in units if names & labels or word in names), None)
            if hit is not None:
                return hit
    if rotation and " or " in field.description:
        return units[-1][0]
    return units[0][0]


def _section_of(annotation):
    """The Section class a field holds (directly, optionally, or as a list of them), else None."""
    if isinstance(annotation, type) and issubclass(annotation, Section):
        return annotation
    for arg in getattr(annotation, "__args__", ()) or ():
        found = _section_of(arg)
        if found is not None:
            return found
    return None


THREE_D_SHAPES = ("box", "prismatic", "cylinder", "mesh")


def _dimension(case) -> int:
    """2 or 3: the case's derived dimension, else from its tank's shape."""
    try:
        return int(case.derived.dim)
    except Exception:  # a bare config.Case, or one whose tank cannot be built
        return 3 if case.tank.shape in THREE_D_SHAPES else 2


# the field that selects a table's variant, and its names, per section class (besides a
# Literal "type" field's own choices); and the aliases among those names
_SELECTORS = {"TankSection": ("shape", TANK_SHAPES), "Baffle": ("shape", BAFFLE_SHAPES),
              "MotionSection": ("type", MOTIONS)}
_ALIASES = {"composite": "piecewise"}
_QUALIFIER = re.compile(r"^([\w\s,/()\"-]{1,40}):\s")


def _applies(model, field, context: dict) -> bool:
    """Whether a key (``field`` of the table ``model``) applies to the case, read off its
    description's qualifiers: "3D: …", "box (3D): …", "sinusoid/roll: …", "depth layer: …"
    (each "; "-part may have one).  A qualifier naming variants of the table's selector
    (tank.shape, motion.type, probe.type, baffle.shape) applies where the selector is one of
    them; "2D"/"3D" where the case has that dimension; anything else always applies."""
    names, dims = set(), set()
    for k, part in enumerate((field.description or "").split("; ")):
        match = _QUALIFIER.match(part)
        if match is None:
            continue
        for word in re.split(r"[,/]", match.group(1).replace("(", " ").replace(")", " ")):
            word = word.strip().strip('"')
            for dim in ("2D", "3D"):
                if word == dim or word.startswith(dim + " ") or word.endswith(" " + dim):
                    if k == 0:  # a later "2D: unused" is a remark, not where the key applies
                        dims.add(int(dim[0]))
                    word = word.replace(dim, "").strip()
            if word:
                names.add(word)
    if dims and context["dim"] not in dims:
        return False
    kind = type(model).__name__
    if kind == "FillBlock" and "depth layer" in names:
        return model.depth is not None
    selector, choices = _SELECTORS.get(kind, ("type", None))
    if choices is None:
        annotation = type(model).model_fields.get(selector)
        choices = getattr(annotation.annotation, "__args__", ()) if annotation is not None else ()
    known = {n for n in names if n in choices}
    if known:
        value = getattr(model, selector)
        return _ALIASES.get(value, value) in known
    return True


def _at_default(field, value) -> bool:
    """Whether ``value`` is the field's default (a table: all of its keys)."""
    try:
        default = field.get_default(call_default_factory=True)
    except Exception:  # a required field
        return False
    dump = (lambda v: v.model_dump() if isinstance(v, Section) else v)
    return dump(value) == dump(default)


def _commented_table(lines: list[str], model, path: str, header: str | None, context: dict | None = None,
                     source_dir: bool = False) -> None:
    """``model``'s keys under ``header`` (None: the top level), then its tables and arrays of
    tables; with ``context`` (:func:`commented_toml`), those that do not apply left out."""
    if header is not None:
        lines += ["", header]
    nested = []
    for name, field in type(model).model_fields.items():
        if (path, name) == ("case", "source_dir") and not (source_dir and model.source_dir):
            continue
        value = getattr(model, name)
        if context is not None and _at_default(field, value) and (
                not _applies(model, field, context)
                or (path == "sph" and name in BOUNDARIES and name != context["boundary"])):
            context["hidden"].append(f"{path}.{name}" if path else name)
            continue
        if isinstance(value, Section):
            nested.append((name, [value], False))
        elif isinstance(value, list) and value and all(isinstance(v, Section) for v in value):
            nested.append((name, value, True))
        elif value is None or (isinstance(value, list) and not value and _holds_tables(field)):
            continue
        else:
            if field.description:
                lines.append(f"# {field.description}")
            lines.append(f"{tomli_w.dumps({name: 0}).split('=')[0].strip()} = {_inline(drop_none(value))}")
    for name, values, array in nested:
        sub = f"{path}.{name}" if path else name
        for value in values:
            _commented_table(lines, value, sub, f"[[{sub}]]" if array else f"[{sub}]", context, source_dir)


def _inline(value) -> str:
    """A TOML value on one line (arrays too: tomli_w spreads them over several)."""
    if isinstance(value, list):
        return "[" + ", ".join(_inline(v) for v in value) + "]"
    return tomli_w.dumps({"v": value}).split("=", 1)[1].strip()


def _holds_tables(field) -> bool:
    """Whether a list field holds tables (an empty one is left out: ``[[…]]`` has no empty form)."""
    args = getattr(field.annotation, "__args__", ())
    return any(isinstance(a, type) and issubclass(a, Section) for a in args)


def drop_none(value):
    """A dumped case (nested dicts and lists) without its None-valued optional keys."""
    if isinstance(value, dict):
        return {k: drop_none(v) for k, v in value.items() if v is not None}
    if isinstance(value, list):
        return [drop_none(v) for v in value]
    return value
