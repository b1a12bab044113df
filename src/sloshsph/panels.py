"""Wall panels: the mean pressure and the normal force on a piece of wall.

A ``[[panel]]`` is a segment of a wall in 2D (its two ends) or a planar polygon on a wall face
in 3D (its corners, in order).  It is read like a wall transducer at many points: the pressure
is interpolated (Shepard) one smoothing length into the liquid along the panel's normal at
points every half particle spacing over it; its reading is their mean, p̄ [Pa] (a dry point
counts 0, so that p̄·A is the force), and its normal force is F = p̄·A (2D: A the length, F in
N per metre of depth; 3D: A the area, F in N), the pressure integral ∫ p dA by the midpoint rule.
``output.wall_panels`` adds one panel per wall of the tank: each edge of a 2D outline
(``wall0``, ``wall1``, … counter-clockwise from the outline's first vertex) or each face of a 3D
box (``floor``, ``roof``, ``wall_x0``, ``wall_x1``, ``wall_y0``, ``wall_y1``).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .errors import CaseError
from .geometry import fluid_space
from .geometry3d import inside_polygon, polygon_area


class PanelPoints(NamedTuple):
    """A panel's sampling points (tank frame, offset into the liquid), its inward unit normal,
    and its size A (2D: length [m]; 3D: area [m²])."""

    points: np.ndarray
    normal: np.ndarray
    size: float


def panel_specs(case) -> list[tuple[str, np.ndarray]]:
    """Every panel of a case as (name, corners (K, dim)): the ``[[panel]]`` entries, then the
    tank's walls with ``output.wall_panels``."""
    specs = [(panel.name, np.asarray(panel.points, float)) for panel in case.panel]
    if case.output.wall_panels:
        specs += tank_walls(case.derived.tank, case.derived.dim)
    return specs


def tank_walls(tank, dim: int) -> list[tuple[str, np.ndarray]]:
    """The walls of a tank as panels: a 2D outline's edges; a 3D box's six faces (other 3D
    shapes have curved or meshed walls: none)."""
    if dim == 2:
        v = np.asarray(tank.vertices, float)
        return [(f"wall{k}", np.array([v[k], v[(k + 1) % len(v)]])) for k in range(len(v))]
    if type(tank).__name__ != "BoxTank":
        return []
    (x0, y0, z0), (x1, y1, z1) = np.asarray(tank.lower, float), np.asarray(tank.upper, float)
    faces = {"floor": [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0)],
             "roof": [(x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)],
             "wall_x0": [(x0, y0, z0), (x0, y1, z0), (x0, y1, z1), (x0, y0, z1)],
             "wall_x1": [(x1, y0, z0), (x1, y1, z0), (x1, y1, z1), (x1, y0, z1)],
             "wall_y0": [(x0, y0, z0), (x1, y0, z0), (x1, y0, z1), (x0, y0, z1)],
             "wall_y1": [(x0, y1, z0), (x1, y1, z0), (x1, y1, z1), (x0, y1, z1)]}
    return [(name, np.array(corners)) for name, corners in faces.items()]


def panel_points(tank, solids, corners: np.ndarray, spacing: float, offset: float) -> PanelPoints:
    """The sampling points of a panel with ``corners`` (2D: the two ends; 3D: a planar polygon)
    every ``spacing`` over it, moved ``offset`` along the normal into the liquid (the side of
    the panel where :func:`sloshsph.geometry.fluid_space` is).  ValueError where the panel is
    degenerate or has liquid on neither side."""
    corners = np.asarray(corners, float)
    dim = corners.shape[1]
    if dim == 2:
        a, b = corners
        length = float(np.linalg.norm(b - a))
        if length <= 0.0:
            raise ValueError("the panel's two ends are the same point")
        n = max(1, math.ceil(length / spacing))
        points = a + ((np.arange(n) + 0.5) / n)[:, None] * (b - a)
        tangent = (b - a) / length
        normal, size, centre = np.array([-tangent[1], tangent[0]]), length, 0.5 * (a + b)
    else:
        centre = corners.mean(axis=0)
        # Newell's normal of a polygon (Sutherland et al. 1974): robust for any planar polygon
        nxt = np.roll(corners, -1, axis=0)
        newell = np.array([np.sum((corners[:, 1] - nxt[:, 1]) * (corners[:, 2] + nxt[:, 2])),
                           np.sum((corners[:, 2] - nxt[:, 2]) * (corners[:, 0] + nxt[:, 0])),
                           np.sum((corners[:, 0] - nxt[:, 0]) * (corners[:, 1] + nxt[:, 1]))])
        if len(corners) < 3 or np.linalg.norm(newell) <= 1e-12:
            raise ValueError("a 3D panel needs at least three corners that are not in a line")
        normal = newell / np.linalg.norm(newell)
        u = corners[1] - corners[0] - np.dot(corners[1] - corners[0], normal) * normal
        u /= np.linalg.norm(u)
        v = np.cross(normal, u)
        flat = np.column_stack([(corners - centre) @ u, (corners - centre) @ v])
        if np.max(np.abs((corners - centre) @ normal)) > 1e-6 * max(1.0, float(np.ptp(flat))):
            raise ValueError("a 3D panel's corners must lie in one plane")
        size = abs(polygon_area(flat))
        lo, hi = flat.min(axis=0), flat.max(axis=0)
        counts = np.maximum(1, np.ceil((hi - lo) / spacing)).astype(int)
        axes = [lo[k] + (np.arange(counts[k]) + 0.5) * (hi[k] - lo[k]) / counts[k] for k in range(2)]
        grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 2)
        grid = grid[inside_polygon(grid, flat)]
        if not len(grid):
            grid = flat.mean(axis=0, keepdims=True)
        points = centre + grid[:, :1] * u + grid[:, 1:] * v
    probe = 0.5 * offset
    sides = [bool(fluid_space(tank, solids, (centre + s * probe * normal)[None, :])[0]) for s in (1.0, -1.0)]
    if not any(sides):
        raise ValueError("there is no liquid space on either side of the panel")
    if not sides[0]:
        normal = -normal
    return PanelPoints(points + offset * normal, normal, size)


def build_panels(case, solids, wall_distance) -> list[tuple[str, PanelPoints]]:
    """Every panel of the case with its points; a CaseError naming ``panel.N.points`` where a
    panel is not on a wall (its corners and centre within dx/10 of one) or cannot be read."""
    d = case.derived
    dx = case.particles.dx
    tolerance = 0.1 * dx
    built = []
    for index, (name, corners) in enumerate(panel_specs(case)):
        where = f"panel.{index}.points" if index < len(case.panel) else f"output.wall_panels ({name})"
        if corners.ndim != 2 or corners.shape[1] != d.dim or len(corners) < (2 if d.dim == 2 else 3) or (
                d.dim == 2 and len(corners) != 2):
            shape = "the two ends [[x0, y0], [x1, y1]]" if d.dim == 2 else "three or more corners [[x, y, z], …]"
            raise CaseError(f"{where}: a {d.dim}D panel is given by {shape}")
        for point in [*corners, corners.mean(axis=0)]:
            distance = wall_distance(case, point)
            if distance > tolerance:
                at = ", ".join(f"{v:g}" for v in point)
                raise CaseError(f"{where}: the panel {name!r} is not on a wall: ({at}) is {1e3 * distance:.3g} mm "
                                f"from the nearest wall (within dx/10 = {1e3 * tolerance:.3g} mm)")
        try:
            built.append((name, panel_points(d.tank, solids, corners, 0.5 * dx, d.h)))
        except ValueError as err:
            raise CaseError(f"{where}: {err}") from None
    return built


def pressure_columns(case) -> list[str]:
    """The probes.csv columns that are wall or point pressures [Pa], whose impacts are counted:
    the pressure probes, then the panels' mean pressures."""
    from .config import PRESSURE_PROBES

    return [p.name for p in case.probe if p.type in PRESSURE_PROBES] + [name for name, _ in panel_specs(case)]


def max_dynamic_force(forces: dict, body: str, rest_until: float, start: float) -> float:
    """The largest |F(t) − F_rest| of ``body`` over t ≥ ``start`` [N; 2D N/m], F_rest its mean
    force over t < ``rest_until`` (the still start, before ``output.loads_from``: the liquid's
    weight and hydrostatic load, which a design load leaves out); NaN without its columns."""
    t = np.asarray(forces.get("time", []), float)
    columns = [forces[f"{body}_{axis}"] for axis in ("fx", "fy", "fz") if f"{body}_{axis}" in forces]
    keep = t >= start - 1e-12
    if not columns or not keep.any():
        return math.nan
    f = np.column_stack(columns)
    still = t < rest_until - 1e-12
    rest = f[still].mean(axis=0) if still.any() else f[0]
    return float(np.max(np.linalg.norm(f[keep] - rest, axis=1)))
