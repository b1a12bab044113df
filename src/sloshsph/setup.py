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

from . import config, kernel_cache
from .boundaries import BOUNDARIES, WallPlacement, WallScales, WallTreatment
from .errors import CaseError, GeometryError
from .geometry import BoxSolid, GaugeColumn, PrismSolid, Tank, baffle_polygons, gauge_column, baffle_solids_3d, build_tank, layer_depth, opening_height, fill_boxes, segment_distances, wall_particles
from .geometry3d import clip_polygon, fill_boxes_3d, polygon_area
from .kernels import KERNELS, Kernel
from .frames import transform
from .motion import Motion, Table, build_motion
from .physics.eos import tait_b
from .physics.pair_list import PAIR_LIST_SKIN
from .physics.rates import DIFFUSION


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
    tank : the tank outline (a :class:`~sloshsph.geometry3d.BoxTank` in 3D);  fill_boxes : the fluid
        blocks (x0, x1, y0, y1) in the tank frame [m] (3D: (x0, x1, y0, y1, z0, z1))
    max_fluid_height : H, the highest fluid column top above the bottom [m]
    pivot : the motion's pivot in the tank frame [m]
    stable_dt : the largest fixed Δt accepted [s]: min(0.4·h/c0, 0.4·sqrt(h/g), 0.125·h²/ν)
    impact_threshold : the pressure above which a transducer records an impact [Pa]
    loads_from : the time from which loads count [s] (``output.loads_from``; "auto": the first
        acoustic period max(2·W, 4·H)/c0 of the fluid, W its width and H its height — the
        slowest acoustic modes of a closed box and of a layer over a floor)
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
    loads_from: float


def gravity_vector(fluid, dim: int = 2) -> tuple[float, ...]:
    """The ``fluid.gravity`` option as a vector [m/s²]: a magnitude points down, along the
    last axis (−y in 2D, −z in 3D)."""
    if isinstance(fluid.gravity, list):
        if len(fluid.gravity) != dim:
            raise CaseError(f"fluid.gravity: a {dim}D case needs {dim} components, not {len(fluid.gravity)}")
        return tuple(float(v) for v in fluid.gravity)
    return (0.0,) * (dim - 1) + (-float(fluid.gravity),)


def body_names(case) -> list[str]:
    """The solids whose loads are reported, in body order: ``tank`` (0), ``baffle<k>`` (k + 1),
    then the 3D ``obstacle<k>``."""
    return ["tank", *(f"baffle{k}" for k in range(len(case.baffle))),
            *(f"obstacle{k}" for k in range(len(case.obstacle)))]


def obstacle_boxes(case) -> list[tuple[np.ndarray, np.ndarray]]:
    """The 3D obstacles as (lower, upper) corners [m] in the tank frame."""
    return [(np.array([b.x[0], b.y[0], b.z[0]], float), np.array([b.x[1], b.y[1], b.z[1]], float))
            for b in case.obstacle]


def solids(case) -> list[tuple[int, BoxSolid | PrismSolid]]:
    """3D: every solid fixed to the tank as (body, solid) in the tank frame, in body order:
    each baffle's solid pieces (body k + 1: a plate's boxes, another shape's extruded outline;
    :func:`sloshsph.geometry.baffle_solids_3d`), then the obstacles' boxes."""
    tank = case.derived.tank
    pieces = [(k + 1, solid) for k, b in enumerate(case.baffle) for solid in baffle_solids_3d(b, tank)]
    return pieces + [(1 + len(case.baffle) + k, BoxSolid(lo, hi)) for k, (lo, hi) in enumerate(obstacle_boxes(case))]


def solid_shapes(case) -> list:
    """The solids fixed to the tank, in the tank frame, as :func:`sloshsph.geometry.fluid_space`
    takes them: 2D the baffles' closed polygons, 3D the pieces of :func:`solids`."""
    if case.derived.dim == 2:
        return [polygon for b in case.baffle for polygon in baffle_polygons(b, case.derived.tank)]
    return [solid for _, solid in solids(case)]


def gauge_columns(case) -> list[GaugeColumn]:
    """Each elevation gauge's :class:`~sloshsph.geometry.GaugeColumn` (case order), read one
    smoothing length clear of the walls every quarter spacing; a CaseError naming the probe
    where a gauge has no room for the liquid."""
    d = case.derived
    shapes = solid_shapes(case)
    columns = []
    for index, probe in enumerate(case.probe):
        if probe.type != "elevation":
            continue
        plan = [probe.x] + ([probe.y or 0.0] if d.dim == 3 else [])
        try:
            columns.append(gauge_column(d.tank, shapes, plan, d.h, 0.25 * case.particles.dx))
        except GeometryError as err:
            where = ", ".join(f"{v:g}" for v in plan)
            raise CaseError(f"probe.{index}.x: the gauge {probe.name!r} at ({where}) m {err}") from None
    return columns


def wall_distance(case, point) -> float:
    """Distance [m] from ``point`` (tank frame) to the nearest solid surface: the tank's walls,
    a baffle's or an obstacle's faces."""
    d = case.derived
    point = np.asarray(point, float)
    best = float(d.tank.distance_to_walls(point[None, :])[0])
    if d.dim == 2:
        for polygon in solid_shapes(case):
            edges = np.ascontiguousarray(np.hstack([polygon, np.roll(polygon, -1, axis=0)]), float)
            best = min(best, float(segment_distances(point[None, :], edges)[0]))
    else:
        best = min([best, *(float(solid.nearest_face(point)[0]) for _, solid in solids(case))])
    return best


def check_wall_probes(case) -> None:
    """A wall pressure transducer must lie on a wall (within dx/10): one given mid-fluid or a
    few millimetres off a chamfer would report a pressure one smoothing length further in, as
    if on a wall.  A CaseError names the probe and its distance."""
    tolerance = 0.1 * case.particles.dx
    for index, probe in enumerate(case.probe):
        if probe.type != "pressure":
            continue
        distance = wall_distance(case, probe.position)
        if distance > tolerance:
            raise CaseError(f"probe.{index}.position: the wall transducer {probe.name!r} is {1e3 * distance:.3g} mm "
                            f"from the nearest wall (on a wall means within dx/10 = {1e3 * tolerance:.3g} mm); "
                            'give a point on the wall, or type = "point_pressure" for the pressure in the liquid')


def check_panels(case) -> None:
    """The panels (:mod:`sloshsph.panels`) lie on walls and can be read, and their columns
    (``<name>``, ``<name>_force``) are not the names of probes or of each other."""
    from .panels import build_panels

    columns = [p.name for p in case.probe]
    for name, _ in build_panels(case, solid_shapes(case), wall_distance):
        for column in (name, f"{name}_force"):
            if column in columns:
                raise CaseError(f"panel: the column {column!r} is taken by a probe or another panel; rename one")
            columns.append(column)


def derive(case: config.Case) -> Parameters:
    """The :class:`Parameters` of a case (a :class:`~sloshsph.errors.CaseError` where they
    cannot be derived, e.g. no sound speed without gravity or lid motion)."""
    tank = build_tank(case.tank, case.case.source_dir)
    dim = tank.dim
    boxes = tuple(fill_boxes(tank, case.fill) if dim == 2 else fill_boxes_3d(tank, case.fill))
    height = max((box[-1] for box in boxes), default=0.0)
    gravity = gravity_vector(case.fluid, dim)
    g = math.sqrt(sum(v * v for v in gravity))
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
    law = treatment.law(WallScales(dx, c0, case.fluid.viscosity, dim), walls, case.sph)
    pivot = case.motion.pivot
    if pivot == "auto":
        mid = 0.5 * (tank.lower + tank.upper)
        pivot = [*mid[:-1], tank.floor_at(*mid[:-1])]
    if len(pivot) != dim:
        raise CaseError(f"motion.pivot: a {dim}D case needs a pivot of {dim} coordinates")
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
    if case.output.loads_from != "auto":
        loads_from = float(case.output.loads_from)
    else:
        width = max((min(box[1], tank.upper[0]) - max(box[0], tank.lower[0]) for box in boxes), default=0.0)
        loads_from = max(2.0 * width, 4.0 * (height - float(tank.lower[-1]))) / c0
    return Parameters(dim=dim, rho0=rho0, gamma=gamma, sound_speed=c0, tait_b=tait_b(rho0, c0, gamma),
                      gravity=gravity, g=g, dx=dx, h=h, kernel=KERNELS[case.sph.kernel], treatment=treatment,
                      walls=walls, law=law, pressure_rule=treatment.pressure_rule(case.sph),
                      nu=case.fluid.viscosity if case.sph.laminar_viscosity else 0.0,
                      diffusion=DIFFUSION[case.sph.density_diffusion.type], delta=case.sph.density_diffusion.delta,
                      tank=tank, fill_boxes=boxes, max_fluid_height=height,
                      pivot=tuple(float(v) for v in pivot), stable_dt=stable, impact_threshold=threshold,
                      loads_from=float(loads_from))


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

    def save(self, path: str | Path) -> Path:
        """Write the case as a TOML case file, each key's unit and meaning as a comment above
        it (``sloshsph show-config --all``'s text, with the folder that relative file paths
        are read from); :func:`resolve_case` (``ss.load_case``) reads it back with the same
        options (a case that had no ``case.source_dir`` gets the file's folder)."""
        path = Path(path)
        path.write_text(config.commented_toml(self, source_dir=True), encoding="utf-8")
        return path


def overrides_from(values: dict[str, Any] | None) -> list[tuple[str, Any]]:
    """``{"key": value}`` as the (key, value) overrides :func:`resolve_case` takes."""
    return list((values or {}).items())


def resolve_case(source: str | Path | dict, overrides: list | None = None, dx: float | None = None,
                 end_time: float | None = None) -> Case:
    """A case by built-in name, TOML path or dict, with overrides — ``"key=value"`` strings as
    ``--set`` takes them, or (key, value) pairs — validated against the schema, the geometry
    and the time step; every problem is a :class:`~sloshsph.errors.CaseError` naming the key."""
    case = config.validate_case(source, overrides, dx=dx, end_time=end_time, model=Case)
    if any(block.volume is not None or block.fraction is not None for block in case.fill):
        case = _volumes_as_depths(case)
    check_geometry(case)
    return case


def _volumes_as_depths(case: Case) -> Case:
    """The case with each ``[[fill]] volume`` replaced by the depth of the layer that holds it
    (:func:`sloshsph.geometry.layer_depth`), and each ``fraction`` by that fraction of the
    tank's height (its lowest to its highest point), so that everything downstream sees a
    depth layer."""
    try:
        tank = build_tank(case.tank, case.case.source_dir)
    except GeometryError as err:
        raise CaseError(str(err)) from None
    data = config.drop_none(case.model_dump())
    for index, block in enumerate(case.fill):
        if block.volume is not None:
            try:
                data["fill"][index]["depth"] = layer_depth(tank, block.volume)
            except GeometryError as err:
                raise CaseError(f"fill.{index}.{err}") from None
            del data["fill"][index]["volume"]
        elif block.fraction is not None:
            data["fill"][index]["depth"] = block.fraction * float(tank.upper[-1] - tank.lower[-1])
            del data["fill"][index]["fraction"]
    return config.validate_case(data, model=Case)


def check_geometry(case: Case) -> None:
    """Reject impossible geometry and an unstable fixed Δt with a message naming the key."""
    if case.tank.head_depth and case.tank.shape != "cylinder":
        raise CaseError(f'tank.head_depth: only a cylinder has dished heads, not a {case.tank.shape!r} tank')
    try:
        tank = build_tank(case.tank, case.case.source_dir)
    except GeometryError as err:
        raise CaseError(str(err)) from None
    if tank.dim == 3:
        check_geometry_3d(case, tank)
        check_time_and_motion(case)
        return
    if case.obstacle:
        raise CaseError("obstacle: obstacles are boxes of a 3D tank; a 2D tank's solids are [[baffle]]")
    if case.tank.breadth is not None:
        raise CaseError(f'tank.breadth: only a 3D tank (shape = "box") has a breadth; a {case.tank.shape!r} '
                        "tank is 2D")
    for index, block in enumerate(case.fill):
        if block.wave_mode < 1:
            raise CaseError(f"fill.{index}.wave_mode: a 2D wave's mode is 1 or more")
        if block.z is not None:
            raise CaseError(f'fill.{index}.z: a 2D tank\'s blocks are x = [x0, x1], y = [y0, y1] (y up); z is 3D')
    for index, probe in enumerate(case.probe):
        if probe.position is not None and len(probe.position) != 2:
            raise CaseError(f"probe.{index}.position: a 2D case's probe is at [x, y]")
        if probe.y is not None:
            raise CaseError(f"probe.{index}.y: a 2D elevation gauge has x only")
    (lx, ly), (ux, uy) = tank.lower, tank.upper
    dx = case.particles.dx
    if dx >= min(ux - lx, uy - ly):
        raise CaseError(f"particles.dx: {dx} m is not smaller than the tank ({ux - lx:g} × {uy - ly:g} m)")
    if not case.fill and case.motion.type != "structure":  # an empty tank on a structure is a reference run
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
            _too_deep(case.fill[index], index, y1 - ly, uy - ly)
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
        if baffle.orientation != "transverse" or baffle.y != 0.0:
            key = "orientation" if baffle.orientation != "transverse" else "y"
            raise CaseError(f"baffle.{index}.{key}: a 2D baffle stands at x (a plate's orientation and y are 3D)")
        try:
            polygons = baffle_polygons(baffle, tank)
        except GeometryError as err:
            raise CaseError(f"baffle.{index}.{err}") from None
        if not all(np.all(tank.contains(polygon, margin=-1e-6)) for polygon in polygons):
            raise CaseError(f"baffle.{index}: the baffle reaches outside the tank")
        check_openings(case, index, baffle)
    gauge_columns(case)
    check_wall_probes(case)
    check_panels(case)
    check_time_and_motion(case)


def _too_deep(block, index: int, top: float, height: float) -> None:
    """A depth layer whose surface is above the tank (``top`` and ``height`` above its lowest
    point [m]) as the depth it is: a :class:`~sloshsph.errors.CaseError` naming
    ``fill.<index>.depth`` (or the initial wave's amplitude that lifts its crest there); nothing
    for a block given by its corners, or one that fits."""
    if block.depth is None:
        return
    if block.depth > height:
        raise CaseError(f"fill.{index}.depth: {block.depth:g} m is deeper than the tank ({height:g} m high)")
    if top > height:
        raise CaseError(f"fill.{index}.wave_amplitude: the initial wave's crest, {block.depth:g} + "
                        f"{abs(block.wave_amplitude):g} m, is higher than the tank ({height:g} m high)")


def check_openings(case: Case, index: int, baffle) -> None:
    """A perforated plate's openings must be resolved: at least two fluid particles across
    each (one would squeeze through the wall particles' repulsion, or not at all)."""
    if baffle.shape != "perforated" or baffle.openings == 0:
        return
    slot = opening_height(baffle, baffle.height)
    dx = case.particles.dx
    if slot < 2.0 * dx:
        raise CaseError(f"baffle.{index}.openings: each opening is {slot:g} m high, less than two particle "
                        f"spacings (dx = {dx:g} m); fewer openings, a larger porosity or a finer dx")


def check_geometry_3d(case: Case, tank) -> None:
    """:func:`check_geometry` of a 3D tank: the size, the plate baffles and obstacles, the fill
    blocks, the probes, and what 3D does not have yet (a sliding lid, the renormalised
    corrections) refused by name."""
    size = tank.upper - tank.lower
    dx = case.particles.dx
    if dx >= float(np.min(size)):
        raise CaseError(f"particles.dx: {dx} m is not smaller than the tank ({size[0]:g} × {size[1]:g} × "
                        f"{size[2]:g} m)")
    if not case.fill and case.motion.type != "structure":  # an empty tank on a structure: the structure alone
        raise CaseError("fill: the case has no fluid; add a [[fill]] block")
    for index, baffle in enumerate(case.baffle):
        try:
            pieces = baffle_solids_3d(baffle, tank)
        except GeometryError as err:
            raise CaseError(f"baffle.{index}.{err}") from None
        axis, name = (0, "x") if baffle.orientation == "transverse" else (1, "y")
        at = getattr(baffle, name)
        key = "points" if baffle.shape == "polyline" else name
        lo = min(float(piece.lower[axis]) for piece in pieces)
        hi = max(float(piece.upper[axis]) for piece in pieces)
        if not (tank.lower[axis] < lo and hi < tank.upper[axis]):
            where = "" if baffle.shape == "polyline" else f" at {name} = {at:g} m"
            raise CaseError(f"baffle.{index}.{key}: the {baffle.orientation} {baffle.shape} baffle{where} "
                            f"reaches outside the tank ({tank.lower[axis]:g}..{tank.upper[axis]:g} m)")
        z_lo = min(float(piece.lower[2]) for piece in pieces)
        z_hi = max(float(piece.upper[2]) for piece in pieces)
        if z_lo < tank.lower[2] - 1e-9 or z_hi > tank.upper[2] + 1e-9:
            raise CaseError(f"baffle.{index}.{'points' if baffle.shape == 'polyline' else 'height'}: the baffle "
                            f"reaches z = {z_lo:g}..{z_hi:g} m, outside the tank (0..{size[2]:g} m)")
        if baffle.height > size[2] + 1e-9:
            raise CaseError(f"baffle.{index}.height: {baffle.height:g} m is taller than the tank ({size[2]:g} m)")
        check_openings(case, index, baffle)
    for index, box in enumerate(case.obstacle):
        lo, hi = np.array([box.x[0], box.y[0], box.z[0]]), np.array([box.x[1], box.y[1], box.z[1]])
        if np.any(lo < -1e-9) or np.any(hi > size + 1e-9):
            raise CaseError(f"obstacle.{index}: the box reaches outside the tank (0..{size[0]:g}, 0..{size[1]:g}, "
                            f"0..{size[2]:g} m)")
    if case.tank.lid_velocity:
        raise CaseError("tank.lid_velocity: a sliding lid is 2D only")
    for index, block in enumerate(case.fill):
        if block.depth is None and block.z is None:
            raise CaseError(f"fill.{index}: a 3D block needs x = [x0, x1], y = [y0, y1] and z = [z0, z1] (z up)")
        if block.wave_amplitude and block.wave_start != "velocity":
            raise CaseError(f'fill.{index}.wave_start: a 3D initial wave starts flat with its velocity field '
                            '(wave_start = "velocity")')
        if block.wave_amplitude and block.wave_mode + block.wave_mode_y == 0:
            raise CaseError(f"fill.{index}.wave_mode: mode (0, 0) is no wave; give wave_mode or wave_mode_y > 0")
    try:
        params = case.derived
    except GeometryError as err:
        raise CaseError(str(err)) from None
    eps = 1e-9 * max(1.0, float(np.max(size)))
    for index, box in enumerate(params.fill_boxes):
        lo, hi = np.array(box[0::2]), np.array(box[1::2])
        name = "depth" if case.fill[index].depth is not None else "z"
        if tank.roof and hi[2] > size[2] + eps:
            _too_deep(case.fill[index], index, hi[2] - lo[2], size[2])
            raise CaseError(f"fill.{index}.{name}: the fluid reaches z = {hi[2]:g} m, above the roof ({size[2]:g} m)")
        if np.any(lo < -eps) or np.any(hi[:2] > size[:2] + eps):
            raise CaseError(f"fill.{index}: block x=[{lo[0]:g}, {hi[0]:g}] y=[{lo[1]:g}, {hi[1]:g}] z=[{lo[2]:g}, "
                            f"{hi[2]:g}] lies outside the tank (0..{size[0]:g}, 0..{size[1]:g}, 0..{size[2]:g} m)")
        if np.any(hi - lo < dx):
            raise CaseError(f"fill.{index}: block is thinner than one particle spacing dx = {dx} m")
    for index, probe in enumerate(case.probe):
        if probe.position is not None:
            if len(probe.position) != 3:
                raise CaseError(f"probe.{index}.position: a 3D case's probe is at [x, y, z]")
            if not tank.contains(np.array([probe.position], float), margin=-1e-6)[0]:
                raise CaseError(f"probe.{index}.position: {probe.position} lies outside the tank "
                                f"(0..{size[0]:g}, 0..{size[1]:g}, 0..{size[2]:g} m)")
        if probe.type == "elevation":
            if probe.y is None:
                raise CaseError(f"probe.{index}: a 3D elevation gauge needs x and y")
            if not (0.0 <= probe.x <= size[0] and 0.0 <= probe.y <= size[1]):
                raise CaseError(f"probe.{index}: the gauge at (x, y) = ({probe.x:g}, {probe.y:g}) m lies outside "
                                f"the tank (0..{size[0]:g}, 0..{size[1]:g} m)")
    names = [p.name for p in case.probe]
    if len(set(names)) != len(names):
        raise CaseError("probe: probe names must be unique")
    gauge_columns(case)
    check_wall_probes(case)
    check_panels(case)


def check_time_and_motion(case: Case) -> None:
    """Reject a fixed Δt above the stable one, and a motion whose table or segments are bad."""
    params = case.derived
    if case.time.dt != "auto" and case.time.dt > params.stable_dt:
        raise CaseError(f"time.dt: {case.time.dt:g} s is above the stability limit {params.stable_dt:.3g} s "
                        "(CFL 0.4·h/c0, force and viscous limits); use a smaller dt or \"auto\"")
    if case.motion.type != "none":
        motion = build_motion(case)  # reads and checks a table file, segment order
        if isinstance(motion, Table) and not case.motion.hold_last and motion.t1 < case.time.end - 1e-9:
            raise CaseError(f"motion.file: the table ends at t = {motion.t1:g} s, before the run does (time.end = "
                            f"{case.time.end:g} s); extend the table, shorten the run, or set motion.hold_last = "
                            "true to hold its last position")


# --------------------------------------------------------------------------------------------
# the box the tank sweeps, and what a run will cost
# --------------------------------------------------------------------------------------------
def sweep_box(case: Case, motion: Motion, margin: float) -> tuple[np.ndarray, np.ndarray]:
    """The box (lower, upper corners) [m] that the tank, grown by ``margin``, covers at every
    time of the run (its motion sampled every 5 ms), with room above an open tank for the
    spray (half the tank's height)."""
    tank = case.derived.tank
    lower = tank.lower - margin
    upper = tank.upper + margin
    if motion.moves:
        corners = box_corners(lower, upper)
        pivot = np.asarray(case.derived.pivot, float)
        lo, hi = lower.copy(), upper.copy()
        for t in np.arange(0.0, case.time.end + 0.005, 0.005):
            pts = transform(corners, motion.at(float(t)), pivot)
            lo = np.minimum(lo, pts.min(axis=0))
            hi = np.maximum(hi, pts.max(axis=0))
        lower, upper = lo, hi
    if not tank.roof:
        upper = upper + spray_room(tank)
    return lower, upper


def box_corners(lower, upper) -> np.ndarray:
    """The 2^dim corners of the box ``lower``–``upper``."""
    lower, upper = np.asarray(lower, float), np.asarray(upper, float)
    return np.array([[(upper if (k >> a) & 1 else lower)[a] for a in range(len(lower))]
                     for k in range(2 ** len(lower))])


def spray_room(tank) -> np.ndarray:
    """What the box of an open tank adds above it for spray: half the tank's height, along the
    vertical (the last axis)."""
    room = np.zeros(tank.dim)
    room[-1] = 0.5 * (tank.upper[-1] - tank.lower[-1])
    return room


def grid_margin(case: Case, radius: float) -> float:
    """How far beyond the tank's walls the neighbour grid reaches [m]: the wall layers, two more
    spacings and a support radius."""
    walls = case.derived.walls
    return (walls.layers + 2) * walls.spacing + radius


MAX_CELLS = 2 ** 31 - 1  # the grid's cell_start is int32


def grid_cells(lower, upper, size: float) -> float:
    """Cells of a grid over ``lower``–``upper`` with cells of edge ``size`` (inf when the box
    is not finite)."""
    extent = np.asarray(upper, float) - np.asarray(lower, float)
    if not np.all(np.isfinite(extent)):
        return math.inf
    return float(np.prod(np.maximum(1.0, np.ceil(extent / size))))


def check_grid(case: Case, lower, upper, size: float) -> float:
    """The cell count of the grid over the box, or a :class:`~sloshsph.errors.CaseError`
    naming the motion where the box is absurd (a table in other units, a typo of 1e300)."""
    cells = grid_cells(lower, upper, size)
    if cells > MAX_CELLS:
        key = "motion.file" if case.motion.type == "table" else "motion"
        extent = np.asarray(upper, float) - np.asarray(lower, float)
        raise CaseError(f"{key}: the tank's motion sweeps a box of {extent[0]:.3g} × {extent[1]:.3g} m; its "
                        f"neighbour grid would need {cells:.3g} cells (at most {MAX_CELLS}) — check the motion's "
                        "values and units (metres, degrees)")
    return cells


# the speed the estimates assume: benchmark-dam-break ran at 7.8·10⁶ particle-steps/s on the
# project's 2 cores (benchmarks/RESULTS.md), ~3.9·10⁶ per thread
RATE_PER_THREAD = 3.9e6
# 3D: benchmark-dam-break-3d on its pair list ran at 2.1·10⁶ particle-steps/s on 2 threads of a
# machine 1.48× faster than the one of the 2D figure (1.9·10⁶ at 10⁷ particles; benchmarks/RESULTS.md),
# ~7·10⁵ per thread on that one; 777 B per particle above the interpreter's floor at 1.03·10⁷
# particles with the list, 294 B without it (sph.pair_list_skin = 0)
RATE_PER_THREAD_3D = 7.0e5
BYTES_PER_PARTICLE_3D = 780
BYTES_PER_PARTICLE_3D_CELLS = 300
# memory: ~160 MiB of Python, NumPy and Numba, ~190 B per particle above it at 10⁶ particles
# (benchmarks/RESULTS.md: 347 B/p in all; python -m benchmarks.measure --floor), 4 B per cell
BASE_MEMORY = 160 * 2 ** 20
BYTES_PER_PARTICLE = 200
BYTES_PER_CELL = 4
# compiling the kernels into an empty cache [s]: 2D, sloshsph run benchmark-dam-break took 22.3 s
# in all on the project's 2-core machine (README, "First run"); 3D, 1.2× that: hydrostatic-3d's
# compile/load against hydrostatic's, 125 against 106 s, measured on 2026-12-25 on a 2-core
# machine busy with other work (an empty NUMBA_CACHE_DIR each)
COMPILE_SECONDS = {2: 22.0, 3: 27.0}


def pair_list_skin(case: Case) -> float:
    """The skin of the run's pair list as a fraction of the support radius
    (:mod:`sloshsph.physics.pair_list`), 0 where it finds its pairs in the cells at every
    evaluation: ``sph.pair_list_skin`` (``auto``: 0.1 in 3D, 0 in 2D), and no list where h
    changes during the run or with the all-pair search."""
    sph = case.sph
    if sph.variable_h or sph.neighbors != "cell_list":
        return 0.0
    if sph.pair_list_skin == "auto":
        return PAIR_LIST_SKIN if case.derived.dim == 3 else 0.0
    return float(sph.pair_list_skin)


@dataclass(frozen=True)
class Estimate:
    """What a run will take, estimated before its particles are built.

    fluid, walls : particle counts;  cells : of the neighbour grid;  memory : peak bytes;
    steps : time steps to the end time;  seconds : wall time at ``RATE_PER_THREAD``·threads;
    compile_seconds : compiling the kernels first where Numba's cache does not hold them
    (``COMPILE_SECONDS``), else 0."""

    fluid: int
    walls: int
    cells: int
    memory: float
    steps: int
    seconds: float
    compile_seconds: float = 0.0

    @property
    def particles(self) -> int:
        return self.fluid + self.walls

    def line(self, threads: int) -> str:
        """One line for the terminal."""
        return (f"~{_count(self.particles)} particles ({_count(self.fluid)} fluid + {_count(self.walls)} wall), "
                f"~{_bytes(self.memory)} of memory, ~{_count(self.steps)} steps, ~{_duration(self.seconds)} on "
                f"{threads} thread{'s' if threads != 1 else ''}"
                + (f" + ~{_duration(self.compile_seconds)} compiling the kernels first (not in Numba's cache yet)"
                   if self.compile_seconds else ""))


def _count(n: int) -> str:
    """An integer with its thousands apart: 1 234 567."""
    return f"{n:,}".replace(",", " ")


def _bytes(n: float) -> str:
    for unit, size in (("GiB", 2 ** 30), ("MiB", 2 ** 20)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{n / 1024:.3g} KiB"


def _duration(seconds: float) -> str:
    if seconds < 60:
        return f"{max(seconds, 1):.0f} s"
    if seconds < 3600:
        return f"{seconds / 60:.0f} min"
    if seconds < 86400 * 2:
        return f"{seconds / 3600:.1f} h"
    return f"{seconds / 86400:.1f} days"


def estimate(case: Case, threads: int) -> Estimate:
    """Particles, grid, memory, steps and wall time of a run of ``case``, from its geometry
    alone (no fluid particle is built): the fluid is the fill blocks' area inside the tank less
    the baffles', over dx²; the tank's wall layers are laid out (lines only) and counted, a
    baffle's particles are its outline and area over the spacing; the steps end/(CFL·h/c0) (the
    acoustic limit, which sets the adaptive step of these flows: benchmark-dam-break takes
    6 342 steps where this says 6 270), or end/(0.125·h²/ν) where the viscous limit is
    shorter (spheric-9-glycerin).  A :class:`~sloshsph.errors.CaseError` where the
    motion's box cannot hold a grid."""
    d = case.derived
    tank = d.tank
    dx = case.particles.dx
    spacing = d.walls.spacing
    if d.dim == 3:
        # the fill blocks' volume over dx³ — a layer by depth, the tank's volume below its level
        # (the curved tanks' own); a box, its part inside the tank's box — less the solids'; the
        # wall shell laid out and counted
        size = tank.upper
        volume = 0.0
        for block, box in zip(case.fill, d.fill_boxes):
            if block.depth is not None:
                volume += tank.volume_below(float(box[5]))
                continue
            extent = [max(0.0, min(box[2 * a + 1], size[a]) - max(box[2 * a], 0.0)) for a in range(3)]
            volume += extent[0] * extent[1] * extent[2]
        pieces = solids(case)  # less the baffles' and obstacles' volume in the blocks
        volume -= sum(solid.volume_in(box) for _, solid in pieces for box in d.fill_boxes)
        fluid = max(volume, 0.0) / dx ** 3
        walls = len(tank.wall_particles(spacing, d.walls.layers, d.walls.first_offset)) + \
            sum(len(solid.wall_particles(spacing, d.walls.layers, d.walls.first_offset)) for _, solid in pieces)
        per_particle = BYTES_PER_PARTICLE_3D if pair_list_skin(case) else BYTES_PER_PARTICLE_3D_CELLS
        rate = RATE_PER_THREAD_3D
    else:
        fluid_area = sum(polygon_area(clip_polygon(tank.vertices, box)) for box in d.fill_boxes)
        baffles = [polygon for b in case.baffle for polygon in baffle_polygons(b, tank)]
        fluid_area = max(fluid_area - sum(polygon_area(p) for p in baffles), 0.0)
        # the tank's wall layers are cheap to lay out (a line per layer): counted exactly; a baffle's
        # outline and interior lattice by its perimeter and area
        walls = len(wall_particles(tank, spacing, d.walls.layers, d.walls.first_offset)) + \
            sum(polygon_area(p) / spacing ** 2 + _perimeter(p) / spacing for p in baffles)
        fluid = fluid_area / dx ** 2
        per_particle, rate = BYTES_PER_PARTICLE, RATE_PER_THREAD
    radius = d.kernel.support * max(d.h, d.walls.h)
    lower, upper = sweep_box(case, build_motion(case), grid_margin(case, radius))
    cells = check_grid(case, lower, upper, radius / 2)
    n = fluid + walls
    h_min = min(d.h, d.walls.h)
    dt = float(case.time.dt) if case.time.dt != "auto" else case.time.cfl * h_min / d.sound_speed
    if case.time.dt == "auto" and d.nu > 0.0:  # the viscous limit (Morris et al. 1997) of a viscous liquid
        dt = min(dt, 0.125 * h_min * h_min / d.nu)
    steps = case.time.end / dt
    memory = BASE_MEMORY + per_particle * n + BYTES_PER_CELL * cells
    seconds = n * steps / (rate * max(1, threads))
    compiling = 0.0 if kernel_cache.kernels_cached(d.dim) else COMPILE_SECONDS[d.dim]
    return Estimate(int(round(fluid)), int(round(walls)), int(cells), float(memory), int(math.ceil(steps)),
                    float(seconds), compiling)


def _perimeter(polygon: np.ndarray) -> float:
    return float(np.sum(np.linalg.norm(np.roll(polygon, -1, axis=0) - polygon, axis=1)))
