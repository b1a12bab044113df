"""From a case's options to everything that follows from them, computed once, in one place.

:func:`resolve_case` is the whole pipeline a case goes through — defaults < case file <
``--set`` overrides < ``--dx``/``--end-time``, checked against the schema
(:mod:`sloshsph.config`), then against geometry and stability (:func:`check_geometry`) — and
returns a :class:`Case`: the schema's options with :attr:`Case.derived`, the
:class:`Parameters` derived from them (sound speed, Tait stiffness, smoothing lengths, the
wall treatment's placement and force constants, the fill blocks, the pivot, the stable Δt,
the impact threshold).  Nothing else in sloshsph derives a quantity from the options.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from . import config
from .boundaries import BOUNDARIES, WallPlacement, WallScales, WallTreatment
from .errors import CaseError, GeometryError
from .geometry import Tank, baffle_polygon, build_tank, fill_boxes
from .kernels import KERNELS, Kernel
from .motion import build_motion
from .physics.eos import tait_b
from .physics.rates import DIFFUSION

DIM = 2  # the dimension of every case so far (the tank outlines are polygons)


@dataclass(frozen=True)
class Parameters:
    """What a case's options imply, in SI units (see each field).

    dim : dimension of the space
    rho0, gamma : reference density [kg/m³] and Tait exponent
    sound_speed : c0 [m/s] — given, or 10·max(sqrt(2gH), |lid velocity|) (Monaghan 1994)
    tait_b : B = ρ0·c0²/γ [Pa]
    gravity : the gravity vector [m/s²] (a magnitude in the case points along −y);  g : |gravity|
    dx : fluid particle spacing [m];  h : fluid smoothing length κ·dx [m]
    kernel : the smoothing kernel's registry record
    treatment, walls, law : the wall treatment, where it puts its particles
        (:class:`~sloshsph.boundaries.WallPlacement`: spacing, layers, first offset, h_vp) and
        its repulsive force's constants
    pressure_rule : the walls' pressure: "zero", "extrapolated" or "state"
    nu : the laminar term's kinematic viscosity [m²/s] (0 when the term is off)
    diffusion, delta : the δ-SPH variant (physics.rates.DIFFUSION) and δ
    tank : the tank outline;  fill_boxes : the fluid blocks (x0, x1, y0, y1) in the tank frame [m]
    max_fluid_height : H, the highest fluid column top above the bottom [m]
    pivot : the motion's pivot in the tank frame [m]
    stable_dt : the largest fixed Δt accepted [s]: min(0.4·h/c0, 0.4·sqrt(h/g), 0.125·h²/ν)
    impact_threshold : the pressure above which a transducer records an impact [Pa]
    """

    dim: int
    rho0: float
    gamma: float
    sound_speed: float
    tait_b: float
    gravity: tuple
    g: float
    dx: float
    h: float
    kernel: Kernel
    treatment: WallTreatment
    walls: WallPlacement
    law: NamedTuple
    pressure_rule: str
    nu: float
    diffusion: int
    delta: float
    tank: Tank
    fill_boxes: tuple
    max_fluid_height: float
    pivot: tuple
    stable_dt: float
    impact_threshold: float


def gravity_vector(fluid) -> tuple[float, float]:
    """The ``fluid.gravity`` option as a vector [m/s²]: a magnitude points along −y."""
    if isinstance(fluid.gravity, list):
        return float(fluid.gravity[0]), float(fluid.gravity[1])
    return 0.0, -float(fluid.gravity)


def derive(case: config.Case) -> Parameters:
    """The :class:`Parameters` of a case (a :class:`~sloshsph.errors.CaseError` where they
    cannot be derived, e.g. no sound speed without gravity or lid motion)."""
    tank = build_tank(case.tank)
    boxes = tuple(fill_boxes(tank, case.fill))
    height = max((box[3] for box in boxes), default=0.0)
    gravity = gravity_vector(case.fluid)
    g = math.hypot(*gravity)
    rho0, gamma = case.fluid.density, case.fluid.gamma
    if case.fluid.sound_speed != "auto":
        c0 = float(case.fluid.sound_speed)
    else:
        u_max = max(math.sqrt(2.0 * g * height), abs(case.tank.lid_velocity))
        if u_max <= 0.0:
            raise CaseError("fluid.sound_speed: cannot be derived without gravity or lid motion; give a value")
        c0 = 10.0 * u_max
    dx = case.particles.dx
    h = case.sph.h_factor * dx
    treatment = BOUNDARIES[case.sph.boundary]
    walls = treatment.placement(dx, h, case.particles, case.sph)
    law = treatment.law(WallScales(dx, c0, case.fluid.viscosity), walls, case.sph)
    pivot = case.motion.pivot
    if pivot == "auto":
        mid = 0.5 * (tank.lower[0] + tank.upper[0])
        pivot = [mid, tank.floor_at(mid)]
    h_min = min(h, walls.h)
    stable = 0.4 * h_min / c0
    if g > 0:
        stable = min(stable, 0.4 * math.sqrt(h_min / g))
    if case.fluid.viscosity > 0 and case.sph.laminar_viscosity:
        stable = min(stable, 0.125 * h_min * h_min / case.fluid.viscosity)
    if case.output.impact_threshold != "auto":
        threshold = float(case.output.impact_threshold)
    elif g > 0:
        threshold = rho0 * g * height
    else:
        threshold = rho0 * (c0 / 10.0) ** 2
    return Parameters(dim=DIM, rho0=rho0, gamma=gamma, sound_speed=c0, tait_b=tait_b(rho0, c0, gamma),
                      gravity=gravity, g=g, dx=dx, h=h, kernel=KERNELS[case.sph.kernel], treatment=treatment,
                      walls=walls, law=law, pressure_rule=treatment.pressure_rule(case.sph),
                      nu=case.fluid.viscosity if case.sph.laminar_viscosity else 0.0,
                      diffusion=DIFFUSION[case.sph.density_diffusion.type], delta=case.sph.density_diffusion.delta,
                      tank=tank, fill_boxes=boxes, max_fluid_height=height,
                      pivot=(float(pivot[0]), float(pivot[1])), stable_dt=stable, impact_threshold=threshold)


class Case(config.Case):
    """A resolved case: the schema's options (:class:`sloshsph.config.Case`, immutable) with
    the parameters derived from them (:attr:`derived`) and :meth:`replace` for changed copies.
    Made by :func:`resolve_case`."""

    @cached_property
    def derived(self) -> Parameters:
        """The :class:`Parameters` of this case, derived once."""
        return derive(self)

    def __eq__(self, other) -> bool:
        """Two cases are equal when their options are (the derived parameters follow)."""
        if not isinstance(other, config.Case):
            return NotImplemented
        return self.model_dump() == other.model_dump()

    def replace(self, set: dict[str, Any] | None = None, dx: float | None = None,
                end_time: float | None = None) -> "Case":
        """A changed copy, validated exactly as the command line validates a case: ``set``
        maps case keys (``"sph.boundary"``, ``"baffle.0.height"``) to values, as ``--set``;
        ``dx`` and ``end_time`` as ``--dx`` and ``--end-time``.  The original is unchanged."""
        data = config.drop_none(self.model_dump())
        return resolve_case(data, overrides_from(set), dx=dx, end_time=end_time)


def overrides_from(values: dict[str, Any] | None) -> list[tuple[str, Any]]:
    """``{"key": value}`` as the (key, value) overrides :func:`resolve_case` takes."""
    return list((values or {}).items())


def resolve_case(source: str | Path | dict, overrides: list | None = None, dx: float | None = None,
                 end_time: float | None = None) -> Case:
    """A case by built-in name, TOML path or dict, with overrides — ``"key=value"`` strings as
    ``--set`` takes them, or (key, value) pairs — validated against the schema, the geometry
    and the time step; every problem is a :class:`~sloshsph.errors.CaseError` naming the key."""
    case = config.validate_case(source, overrides, dx=dx, end_time=end_time, model=Case)
    check_geometry(case)
    return case


def check_geometry(case: Case) -> None:
    """Reject impossible geometry and an unstable fixed Δt with a message naming the key."""
    try:
        tank = build_tank(case.tank)
    except GeometryError as err:
        raise CaseError(str(err)) from None
    (lx, ly), (ux, uy) = tank.lower, tank.upper
    dx = case.particles.dx
    if dx >= min(ux - lx, uy - ly):
        raise CaseError(f"particles.dx: {dx} m is not smaller than the tank ({ux - lx:g} × {uy - ly:g} m)")
    if not case.fill:
        raise CaseError("fill: the case has no fluid; add a [[fill]] block")
    try:
        params = case.derived
    except GeometryError as err:
        raise CaseError(str(err)) from None
    eps = 1e-9
    for index, (x0, x1, y0, y1) in enumerate(params.fill_boxes):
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
    for index, baffle in enumerate(case.baffle):
        try:
            polygon = baffle_polygon(baffle, tank)
        except GeometryError as err:
            raise CaseError(f"baffle.{index}.{err}") from None
        if not np.all(tank.contains(polygon, margin=-1e-6)):
            raise CaseError(f"baffle.{index}: the baffle reaches outside the tank")
    if case.time.dt != "auto" and case.time.dt > params.stable_dt:
        raise CaseError(f"time.dt: {case.time.dt:g} s is above the stability limit {params.stable_dt:.3g} s "
                        "(CFL 0.4·h/c0, force and viscous limits); use a smaller dt or \"auto\"")
    if case.motion.type != "none":
        build_motion(case)  # reads and checks a table file, segment order
