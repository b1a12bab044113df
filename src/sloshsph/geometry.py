"""Tank outlines and particle generation.

A tank is a polygon in its own frame (origin at the bottom-left inner corner, x to the
right, y up), listed counter-clockwise.  Its walls are the polygon edges (without the roof
edge for an open tank); wall particles are laid on copies of the walls offset outwards by
``offset + k·Δx_vp`` for layer ``k``, at spacing Δx_vp.  Fluid particles fill the ``[[fill]]``
blocks on a square lattice at ``dx/2`` from the block edges, and only inside the tank.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import math

import numpy as np
from numba import njit, prange

from .errors import GeometryError
from .frames import tank_frame_point
from .geometry3d import (box_faces, box_tank, clip_polygon, cylinder_tank, inside_polygon, mesh_tank, nearest_face,
                         polygon_area, prismatic_tank, solid_box_particles)


@dataclass
class Tank:
    """A tank outline in the tank frame.

    Attributes
    ----------
    vertices : (V, 2) float64
        Counter-clockwise polygon of the inner wall surface [m].
    roof : bool
        Whether the top edge is a wall.
    """

    vertices: np.ndarray
    roof: bool

    dim = 2

    @property
    def lower(self) -> np.ndarray:
        return self.vertices.min(axis=0)

    @property
    def upper(self) -> np.ndarray:
        return self.vertices.max(axis=0)

    def volume_below(self, level: float) -> float:
        """The tank's area below y = ``level`` [m², per metre of depth]."""
        (x0, y0), (x1, _) = self.lower, self.upper
        return polygon_area(clip_polygon(self.vertices, (x0 - 1.0, x1 + 1.0, y0 - 1.0, level)))

    def wall_polylines(self) -> list[tuple[np.ndarray, bool]]:
        """Wall lines as (points, closed) in counter-clockwise order.

        A closed tank is one closed polygon; an open one is the polygon without its top edge
        (the edge from the top-right to the top-left corner), as an open polyline.
        """
        if self.roof:
            return [(self.vertices, True)]
        top = int(np.argmax(self.vertices[:, 1] + 1e-9 * self.vertices[:, 0]))
        rolled = np.roll(self.vertices, -(top + 1), axis=0)  # starts after the top-right corner
        return [(rolled, False)]

    def segments(self) -> np.ndarray:
        """Wall segments (S, 2, 2) of the inner surface."""
        segs = []
        for points, closed in self.wall_polylines():
            count = len(points) if closed else len(points) - 1
            for k in range(count):
                segs.append((points[k], points[(k + 1) % len(points)]))
        return np.asarray(segs, dtype=float)

    def contains(self, points: np.ndarray, margin: float = 0.0) -> np.ndarray:
        """True for tank-frame points inside the tank and at least ``margin`` from its walls.

        A negative ``margin`` grows the tank by that distance.  An open tank extends upwards
        without end.
        """
        points = np.ascontiguousarray(points, dtype=float).reshape(-1, 2)
        return _contains(points, self.outline(), self.segments().reshape(-1, 4), float(margin))

    def outline(self) -> np.ndarray:
        """The polygon :meth:`contains` tests: the vertices, for an open tank with the top
        raised far above the rim (it extends upwards without end)."""
        verts = self.vertices
        if not self.roof:
            verts = verts.copy()
            top = verts[:, 1].max()
            verts[np.isclose(verts[:, 1], top), 1] = top + 1.0e6
        return np.ascontiguousarray(verts, dtype=float)

    def distance_to_walls(self, points: np.ndarray) -> np.ndarray:
        """Distance of each point to the nearest wall segment [m]."""
        points = np.ascontiguousarray(points, dtype=float).reshape(-1, 2)
        return _distances(points, self.segments().reshape(-1, 4))

    def fluid_outside(self, x: np.ndarray, kind: np.ndarray, grow: float, frame) -> np.ndarray:
        """Mask of the fluid particles (laboratory-frame positions ``x``, the tank's pose
        ``frame`` as :meth:`sloshsph.engine.Engine.frame` gives it) outside the tank grown by
        ``grow`` [m]: :meth:`contains` with margin −grow, one pass, no copy of the positions."""
        return _fluid_outside(x, kind, self.outline(), self.segments().reshape(-1, 4), float(grow), *frame)

    def floor_at(self, x: float) -> float:
        """Lowest wall height at abscissa x (the tank bottom under a baffle) [m]."""
        return self._crossings(x).min()

    def roof_at(self, x: float) -> float:
        """Highest wall height at abscissa x [m]."""
        return self._crossings(x).max()

    def _crossings(self, x: float) -> np.ndarray:
        v = self.vertices
        ys = []
        for a, b in zip(v, np.roll(v, -1, axis=0)):
            if (a[0] - x) * (b[0] - x) <= 0 and a[0] != b[0]:
                ys.append(a[1] + (x - a[0]) / (b[0] - a[0]) * (b[1] - a[1]))
            elif a[0] == b[0] == x:
                ys.extend([a[1], b[1]])
        if not ys:
            raise GeometryError(f"x: {x} lies outside the tank")
        return np.asarray(ys)

    def inward_normal(self, point) -> np.ndarray:
        """Inward unit normal of the wall segment nearest to ``point``."""
        segs = self.segments()
        a, b = segs[:, 0], segs[:, 1]
        ab = b - a
        t = np.clip(np.einsum("ij,ij->i", np.asarray(point) - a, ab) / np.einsum("ij,ij->i", ab, ab), 0, 1)
        nearest = a + t[:, None] * ab
        k = int(np.argmin(np.sum((nearest - point) ** 2, axis=1)))
        tangent = ab[k] / np.linalg.norm(ab[k])
        return np.array([-tangent[1], tangent[0]])  # left of a counter-clockwise edge = inside


def rectangle_tank(width: float, height: float, roof: bool) -> Tank:
    verts = np.array([[0.0, 0.0], [width, 0.0], [width, height], [0.0, height]])
    return Tank(verts, roof)


def chamfered_tank(cfg) -> Tank:
    """Prismatic (LNG membrane) tank section: a rectangle whose four corners are cut by
    straight chamfers of [horizontal, vertical] size ``chamfer_bottom`` / ``chamfer_top``."""
    w, h = cfg.width, cfg.height
    (bx, by), (tx, ty) = cfg.chamfer_bottom, cfg.chamfer_top
    if min(bx, by, tx, ty) < 0 or 2 * max(bx, tx) >= w or by + ty >= h:
        raise GeometryError("tank.chamfer_bottom: chamfers must be ≥ 0, leave a flat bottom, roof "
                            "and a vertical wall part")
    pts = [[bx, 0.0], [w - bx, 0.0], [w, by], [w, h - ty], [w - tx, h], [tx, h], [0.0, h - ty], [0.0, by]]
    clean = [p for k, p in enumerate(pts) if not np.allclose(p, pts[k - 1])]
    return Tank(np.array(clean, float), cfg.roof)


def polygon_tank(cfg) -> Tank:
    """Any simple closed outline (listed either way round; stored counter-clockwise)."""
    verts = np.asarray(cfg.vertices, float)
    if verts.ndim != 2 or verts.shape[0] < 3 or verts.shape[1] != 2:
        raise GeometryError("tank.vertices: a polygon tank needs at least 3 points [[x, y], ...]")
    area = 0.5 * np.sum(verts[:, 0] * np.roll(verts[:, 1], -1) - np.roll(verts[:, 0], -1) * verts[:, 1])
    if abs(area) < 1e-12:
        raise GeometryError("tank.vertices: the polygon has no area")
    if area < 0:
        verts = verts[::-1].copy()
    return Tank(verts, cfg.roof)


TANK_SHAPES = {
    "rectangle": lambda tank: rectangle_tank(tank.width, tank.height, tank.roof),
    "chamfered": chamfered_tank,
    "polygon": polygon_tank,
    "box": box_tank,  # 3D (sloshsph.geometry3d)
    "prismatic": prismatic_tank,
    "cylinder": cylinder_tank,
    "mesh": mesh_tank,  # 3D: a closed surface (trimesh)
}


def build_tank(tank_options, source_dir: str = "") -> Tank:
    """The tank of a case's ``[tank]`` options (``source_dir``: the case file's folder, where a
    mesh tank's file is looked up)."""
    if tank_options.shape == "mesh":
        return _cached_mesh(tank_options.file, float(tank_options.scale), source_dir, tank_options)
    return TANK_SHAPES[tank_options.shape](tank_options)


_MESHES: dict = {}


def _cached_mesh(file: str, scale: float, source_dir: str, options):
    """A mesh tank read once per (file, its modification time, scale)."""
    import os

    path = file if os.path.isabs(file) or not source_dir else os.path.join(source_dir, file)
    key = (path, os.path.getmtime(path) if os.path.isfile(path) else None, scale)
    if key not in _MESHES:
        _MESHES[key] = mesh_tank(options, source_dir)
    return _MESHES[key]


# ------------------------------------------------------------------------------------------
# the fluid: fill blocks
# ------------------------------------------------------------------------------------------
def layer_depth(tank, volume: float) -> float:
    """The depth [m] of a layer from the tank's lowest point that holds ``volume`` [m³; 2D:
    m² per metre], from the tank's ``volume_below`` (Brent's root of volume_below − volume)."""
    from scipy.optimize import brentq

    bottom, top = float(tank.lower[-1]), float(tank.upper[-1])
    full = tank.volume_below(top)
    if volume >= full:
        unit = "m²" if tank.dim == 2 else "m³"
        raise GeometryError(f"volume: {volume:g} {unit} is not less than the tank holds ({full:.4g} {unit})")
    level = brentq(lambda z: tank.volume_below(z) - volume, bottom, top, xtol=1e-12 * max(top - bottom, 1.0))
    return float(level - bottom)


def fill_boxes(tank: Tank, fill) -> list[tuple[float, float, float, float]]:
    """Fluid blocks (the ``[[fill]]`` options) as (x0, x1, y0, y1) in the tank frame [m]; a
    ``depth`` block spans the tank's width from its lowest point (clipped to the outline when
    particles are made), up to the crest of an initial wave."""
    boxes = []
    for block in fill:
        if block.depth is not None:
            (lx, ly), (ux, _) = tank.lower, tank.upper
            top = ly + block.depth + (abs(block.wave_amplitude) if block.wave_start == "elevation" else 0.0)
            boxes.append((float(lx), float(ux), float(ly), float(top)))
        else:
            boxes.append((float(block.x[0]), float(block.x[1]), float(block.y[0]), float(block.y[1])))
    return boxes


def fill_surfaces(fill, boxes) -> list:
    """Per fill block, the initial free surface y(x) of a wavy depth layer, else None."""
    out = []
    for block, (x0, x1, y0, _) in zip(fill, boxes):
        if block.depth is not None and block.wave_amplitude and block.wave_start == "elevation":
            a, n, depth, length = block.wave_amplitude, block.wave_mode, block.depth, x1 - x0
            out.append(lambda x, a=a, n=n, d=depth, x0=x0, L=length, y0=y0:
                       y0 + d + a * np.cos(n * math.pi * (x - x0) / L))
        else:
            out.append(None)
    return out


def fill_velocities(fill, boxes, g: float) -> list:
    """Per fill block, a function (x, y) → (u, v) of the initial velocity, else None.

    Linear mode n of a rectangular tank (Faltinsen & Timokha 2009) at the instant the
    surface is flat: φ = B·cos(k x')·cosh(k y')/cosh(k h)·cos(ωt), B = g·a/ω, with x', y'
    measured from the block's lower-left corner.
    """
    out = []
    for block, (x0, x1, y0, _) in zip(fill, boxes):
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


# ------------------------------------------------------------------------------------------
# baffles: each shape becomes a closed polygon in the tank frame
# ------------------------------------------------------------------------------------------
def _vertical(b, tank: Tank) -> np.ndarray:
    if b.height <= 0:
        raise GeometryError("height: a vertical baffle needs height > 0")
    x0, x1 = b.x - 0.5 * b.thickness, b.x + 0.5 * b.thickness
    bottom, top = _mount_span(b, tank)
    return np.array([[x0, bottom], [x1, bottom], [x1, top], [x0, top]])


def _mount_span(b, tank: Tank) -> tuple[float, float]:
    """(lower, upper) y of a plate standing on the bottom or hung from the roof at x."""
    if b.mount == "bottom":
        base = tank.floor_at(b.x)
        return base, base + b.height
    top = tank.roof_at(b.x)
    return top - b.height, top


def _arrow(b, tank: Tank) -> np.ndarray:
    """A stem topped by an isosceles arrow head of base ``head_width`` and tip angle
    ``head_angle``; the tip is at the given height (pointing into the fluid)."""
    if b.height <= 0 or b.head_width <= b.thickness:
        raise GeometryError("head_width: an arrow baffle needs height > 0 and head_width > thickness")
    head = 0.5 * b.head_width / np.tan(np.radians(0.5 * b.head_angle))
    if head >= b.height:
        raise GeometryError("head_angle: the arrow head is taller than the baffle")
    t2, w2 = 0.5 * b.thickness, 0.5 * b.head_width
    base = tank.floor_at(b.x)
    y_head = base + b.height - head
    pts = np.array([[b.x - t2, base], [b.x + t2, base], [b.x + t2, y_head], [b.x + w2, y_head],
                    [b.x, base + b.height], [b.x - w2, y_head], [b.x - t2, y_head]])
    if b.mount == "roof":
        top = tank.roof_at(b.x)
        pts[:, 1] = top - (pts[:, 1] - base)
        pts = pts[::-1].copy()
    return pts


def _polyline(b, tank: Tank) -> np.ndarray:
    pts = np.asarray(b.points, float)
    if pts.ndim != 2 or len(pts) < 2 or pts.shape[1] != 2:
        raise GeometryError("points: a polyline baffle needs at least 2 points [[x, y], ...]")
    left = offset_polyline(pts, False, -0.5 * b.thickness)
    right = offset_polyline(pts, False, 0.5 * b.thickness)
    poly = np.vstack([right, left[::-1]])
    area = 0.5 * np.sum(poly[:, 0] * np.roll(poly[:, 1], -1) - np.roll(poly[:, 0], -1) * poly[:, 1])
    return poly if area > 0 else poly[::-1].copy()


def plate_spans(b, bottom: float, top: float) -> list[tuple[float, float]]:
    """The solid (lower, upper) pieces of a perforated plate spanning ``bottom``–``top``:
    ``b.openings`` horizontal slots, each ``b.opening_height`` high (or, where that is 0, an
    open fraction ``b.porosity`` of the plate shared among them), between ``openings + 1``
    solid pieces of equal height, so the plate keeps a solid foot at its mount and a solid
    edge at its free end.  No openings: one piece, the plain vertical plate."""
    n = int(b.openings)
    if n == 0:
        return [(bottom, top)]
    height = top - bottom
    slot = b.opening_height if b.opening_height > 0 else b.porosity * height / n
    solid = (height - n * slot) / (n + 1)
    if solid <= 0:
        raise GeometryError(f"openings: {n} openings of {slot:g} m leave no plate of the {height:g} m "
                            "baffle; fewer or lower openings")
    return [(bottom + k * (solid + slot), bottom + k * (solid + slot) + solid) for k in range(n + 1)]


def opening_height(b, height: float) -> float:
    """Height [m] of each opening of a perforated plate ``height`` high (0: no openings)."""
    if int(b.openings) == 0:
        return 0.0
    return b.opening_height if b.opening_height > 0 else b.porosity * height / int(b.openings)


def _perforated(b, tank: Tank) -> list[np.ndarray]:
    """A vertical plate with horizontal slots through it (:func:`plate_spans`), one polygon per
    solid piece; with ``openings = 0`` the "vertical" plate itself."""
    if b.height <= 0:
        raise GeometryError("height: a perforated baffle needs height > 0")
    x0, x1 = b.x - 0.5 * b.thickness, b.x + 0.5 * b.thickness
    return [np.array([[x0, lo], [x1, lo], [x1, hi], [x0, hi]]) for lo, hi in plate_spans(b, *_mount_span(b, tank))]


BAFFLE_SHAPES = {"vertical": _vertical, "arrow": _arrow, "polyline": _polyline, "perforated": _perforated}


def baffle_polygons(baffle, tank: Tank) -> list[np.ndarray]:
    """Counter-clockwise outlines of a baffle's solid pieces in the tank frame (one for every
    shape but a perforated plate)."""
    shape = BAFFLE_SHAPES[baffle.shape](baffle, tank)
    return list(shape) if isinstance(shape, list) else [shape]


PLATE_SHAPES_3D = ("vertical", "perforated")


class BoxSolid:
    """A solid box fixed to a 3D tank, ``lower``–``upper`` in the tank frame: a plate baffle's
    piece or an obstacle (:func:`sloshsph.geometry3d.solid_box_particles` lays its walls)."""

    def __init__(self, lower, upper):
        self.lower, self.upper = np.asarray(lower, float), np.asarray(upper, float)

    def wall_particles(self, spacing: float, layers: int, first_offset: float) -> np.ndarray:
        return solid_box_particles(self.lower, self.upper, spacing, layers, first_offset)

    def occupies(self, points: np.ndarray, grow: float) -> np.ndarray:
        """Mask of the points inside the box grown by ``grow`` [m] on every side."""
        return np.all((points > self.lower - grow) & (points < self.upper + grow), axis=1)

    def section(self, y: float) -> np.ndarray | None:
        """Its outline (M, 2) in the x–z plane cut at ``y``, or None where the plane misses it."""
        (x0, y0, z0), (x1, y1, z1) = self.lower, self.upper
        if not y0 <= y <= y1:
            return None
        return np.array([[x0, z0], [x1, z0], [x1, z1], [x0, z1]])

    def faces(self) -> list[np.ndarray]:
        return box_faces(self.lower, self.upper)

    def volume_in(self, box) -> float:
        """Its volume inside the block ``box`` = (x0, x1, y0, y1, z0, z1) [m³]."""
        extent = [max(0.0, min(box[2 * a + 1], self.upper[a]) - max(box[2 * a], self.lower[a])) for a in range(3)]
        return float(np.prod(extent))

    def nearest_face(self, point) -> tuple[float, np.ndarray]:
        """(distance, outward unit normal) of the box's surface nearest to ``point``: from
        outside, the Euclidean distance to the box (not to a face's plane, which a point beside
        the box can lie on) and the normal of the face it is beyond the most."""
        p = np.asarray(point, float)
        beyond = np.maximum(np.maximum(self.lower - p, p - self.upper), 0.0)
        if not np.any(beyond > 0.0):
            return nearest_face(self.lower, self.upper, p)
        axis = int(np.argmax(beyond))
        normal = np.zeros(3)
        normal[axis] = -1.0 if p[axis] < self.lower[axis] else 1.0
        return float(np.linalg.norm(beyond)), normal


class PrismSolid:
    """A baffle of any 2D shape in 3D: its outline (M, 2), counter-clockwise in the plane
    (u, z), extruded over ``span`` along the other horizontal axis.  ``axis`` 0: u is x and the
    outline runs across the breadth (a transverse baffle); 1: u is y, along the length (a
    longitudinal one).  Its wall particles are the 2D baffle's (:func:`solid_particles`: the
    outline half a spacing inside, and the interior's lattice) repeated at every spacing along
    the extrusion, centred in the span as a box's are."""

    def __init__(self, outline: np.ndarray, axis: int, span: tuple[float, float]):
        self.outline = np.asarray(outline, float)
        self.axis = axis
        self.along = 1 - axis  # the extrusion's axis
        self.span = (float(span[0]), float(span[1]))
        self._solid = Tank(self.outline, True)
        lo, hi = np.zeros(3), np.zeros(3)
        lo[[axis, 2]], hi[[axis, 2]] = self.outline.min(axis=0), self.outline.max(axis=0)
        lo[self.along], hi[self.along] = self.span
        self.lower, self.upper = lo, hi

    def _to_3d(self, uz: np.ndarray, s: np.ndarray) -> np.ndarray:
        out = np.empty((len(uz), 3))
        out[:, self.axis], out[:, 2], out[:, self.along] = uz[:, 0], uz[:, 1], s
        return out

    def wall_particles(self, spacing: float, layers: int, first_offset: float) -> np.ndarray:
        section = solid_particles(self.outline, spacing)
        s0, s1 = self.span
        n = max(1, int(np.floor((s1 - s0 - 2.0 * first_offset) / spacing + 1e-9)) + 1)
        along = 0.5 * (s0 + s1) - 0.5 * (n - 1) * spacing + spacing * np.arange(n)
        uz = np.tile(section, (n, 1))
        return np.ascontiguousarray(self._to_3d(uz, np.repeat(along, len(section))))

    def occupies(self, points: np.ndarray, grow: float) -> np.ndarray:
        s = points[:, self.along]
        near = (s > self.span[0] - grow) & (s < self.span[1] + grow)
        near[near] = self._solid.contains(points[near][:, [self.axis, 2]], margin=-grow)
        return near

    def section(self, y: float) -> np.ndarray | None:
        if self.axis == 0:
            return self.outline.copy() if self.span[0] <= y <= self.span[1] else None
        # a longitudinal baffle cut across its outline at u = y: the z range it fills there
        if not self.lower[1] <= y <= self.upper[1]:
            return None
        z0, z1 = self._solid.floor_at(y), self._solid.roof_at(y)
        (x0, x1) = self.span
        return np.array([[x0, z0], [x1, z0], [x1, z1], [x0, z1]])

    def volume_in(self, box) -> float:
        """Its volume inside the block ``box`` = (x0, x1, y0, y1, z0, z1) [m³]: the outline
        clipped to the block's section times the overlap of the spans."""
        a = self.axis
        area = polygon_area(clip_polygon(self.outline, (box[2 * a], box[2 * a + 1], box[4], box[5])))
        along = self.along
        overlap = max(0.0, min(box[2 * along + 1], self.span[1]) - max(box[2 * along], self.span[0]))
        return float(area * overlap)

    def faces(self) -> list[np.ndarray]:
        s0, s1 = self.span
        n = len(self.outline)
        ends = [self._to_3d(self.outline, np.full(n, s)) for s in (s0, s1)]
        sides = [self._to_3d(np.array([a, b, b, a]), np.array([s0, s0, s1, s1]))
                 for a, b in zip(self.outline, np.roll(self.outline, -1, axis=0))]
        return [ends[0][::-1], ends[1], *sides]

    def nearest_face(self, point) -> tuple[float, np.ndarray]:
        """(distance, outward unit normal) of the solid's face nearest to ``point``: an edge of
        the outline (the end caps lie on the tank's walls)."""
        p = np.asarray(point, float)
        uz = p[[self.axis, 2]]
        distance = float(self._solid.distance_to_walls(uz[None, :])[0])
        inward = self._solid.inward_normal(uz)  # into the solid
        normal = np.zeros(3)
        normal[self.axis], normal[2] = -inward[0], -inward[1]
        return distance, normal


class _SectionBox:
    """A 3D tank's bounding box seen in a baffle's plane, as the 2D shapes read a tank: the
    floor at its lowest point and the roof at its top, everywhere (a plate's mount)."""

    def __init__(self, bottom: float, top: float):
        self.bottom, self.top = bottom, top

    def floor_at(self, u: float) -> float:
        return self.bottom

    def roof_at(self, u: float) -> float:
        return self.top


def baffle_solids_3d(b, tank) -> list:
    """A 3D tank's baffle as solids in the tank frame: a plate (vertical, perforated) as its
    boxes (:func:`baffle_boxes_3d`), any other 2D shape (arrow, polyline) as the 2D baffle's
    outline in the plane x–z at the tank's mid-breadth (``orientation = "transverse"``, ``x``
    its position, polyline points [[x, z], ...]) or y–z (``"longitudinal"``, ``y`` its
    position, points [[y, z], ...]) extruded over the tank's bounding box (:class:`PrismSolid`)."""
    if b.shape in PLATE_SHAPES_3D:
        return [BoxSolid(lo, hi) for lo, hi in baffle_boxes_3d(b, tank)]
    lower, upper = np.asarray(tank.lower, float), np.asarray(tank.upper, float)
    axis = 0 if b.orientation == "transverse" else 1
    plane = b if axis == 0 else b.model_copy(update={"x": b.y})
    outline = BAFFLE_SHAPES[b.shape](plane, _SectionBox(float(lower[2]), float(upper[2])))
    along = 1 - axis
    return [PrismSolid(outline, axis, (float(lower[along]), float(upper[along])))]


def baffle_boxes_3d(b, tank) -> list[tuple[np.ndarray, np.ndarray]]:
    """A 3D tank's plate baffle as (lower, upper) boxes in the tank frame, one per solid piece
    (:func:`plate_spans`): ``orientation = "transverse"`` a plate across the breadth at ``x``,
    ``"longitudinal"`` one along the length at ``y``; ``thickness`` thick, ``height`` up from
    the tank's lowest point (``mount = "bottom"``) or down from its top (``"roof"``), spanning
    the tank's bounding box (particles outside a curved tank are left out when it is built)."""
    if b.shape not in PLATE_SHAPES_3D:
        raise GeometryError(f'shape: {b.shape!r} is not a plate ("vertical" or "perforated")')
    if b.height <= 0:
        raise GeometryError("height: a plate baffle needs height > 0")
    lower, upper = np.asarray(tank.lower, float), np.asarray(tank.upper, float)
    bottom, top = (lower[2], lower[2] + b.height) if b.mount == "bottom" else (upper[2] - b.height, upper[2])
    axis, at = (0, b.x) if b.orientation == "transverse" else (1, b.y)
    boxes = []
    for z0, z1 in plate_spans(b, bottom, top) if b.shape == "perforated" else [(bottom, top)]:
        lo, hi = lower.copy(), upper.copy()
        lo[axis], hi[axis] = at - 0.5 * b.thickness, at + 0.5 * b.thickness
        lo[2], hi[2] = z0, z1
        boxes.append((lo, hi))
    return boxes


def solid_particles(polygon: np.ndarray, spacing: float) -> np.ndarray:
    """Wall particles filling a solid: its outline moved Δx_vp/2 inwards, sampled at the
    spacing, plus a lattice of the interior; a plate thinner than 2Δx_vp gets one row."""
    from matplotlib.path import Path as MplPath  # baffles only: the solver process stays lean

    path = MplPath(polygon)
    inner = offset_polyline(polygon, True, -0.5 * spacing)
    pts = [sample_polyline(inner, True, spacing)]
    lo, hi = polygon.min(axis=0), polygon.max(axis=0)
    gx = np.arange(lo[0] + spacing, hi[0], spacing)
    gy = np.arange(lo[1] + spacing, hi[1], spacing)
    if len(gx) and len(gy):
        xx, yy = np.meshgrid(gx, gy)
        grid = np.column_stack([xx.ravel(), yy.ravel()])
        inside = path.contains_points(grid)
        seg_tank = Tank(polygon, True)
        grid = grid[inside & (seg_tank.distance_to_walls(grid) > 0.99 * spacing)]
        pts.append(grid)
    cloud = np.concatenate(pts)
    # points of the inward outline that fell outside a very thin plate: project onto the axis
    outside = ~path.contains_points(cloud, radius=1e-12)
    if np.any(outside):
        cloud[outside] = _nearest_inside(cloud[outside], polygon)
    return _dedupe(cloud, 0.5 * spacing)


def _nearest_inside(points: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    from matplotlib.path import Path as MplPath

    centre = polygon.mean(axis=0)
    out = points.copy()
    path = MplPath(polygon)
    for k in range(len(points)):
        p = points[k]
        for f in np.linspace(0.1, 1.0, 10):
            q = p + f * (centre - p)
            if path.contains_point(q):
                out[k] = q
                break
    return out


def _dedupe(points: np.ndarray, distance: float) -> np.ndarray:
    keep = []
    for p in points:
        if not keep or np.min(np.sum((np.asarray(keep) - p) ** 2, axis=1)) > distance * distance:
            keep.append(p)
    return np.asarray(keep)


def offset_polyline(points: np.ndarray, closed: bool, distance: float) -> np.ndarray:
    """Offset a counter-clockwise polyline outwards (to its right) by ``distance`` (miter joins)."""
    n = len(points)
    count = n if closed else n - 1
    normals = []
    for k in range(count):
        d = points[(k + 1) % n] - points[k]
        d = d / np.linalg.norm(d)
        normals.append(np.array([d[1], -d[0]]))  # right of the edge = outside
    out = np.empty_like(points, dtype=float)
    for k in range(n):
        if closed:
            n_prev, n_next = normals[k - 1], normals[k % count]
        else:
            n_prev = normals[max(k - 1, 0)]
            n_next = normals[min(k, count - 1)]
        bisector = n_prev + n_next
        bisector /= np.linalg.norm(bisector)
        out[k] = points[k] + bisector * distance / max(np.dot(bisector, n_next), 1e-6)
    return out


def sample_polyline(points: np.ndarray, closed: bool, spacing: float) -> np.ndarray:
    """Points along a polyline at (about) ``spacing``, each edge divided evenly."""
    n = len(points)
    count = n if closed else n - 1
    out = []
    for k in range(count):
        a, b = points[k], points[(k + 1) % n]
        pieces = max(1, int(round(np.linalg.norm(b - a) / spacing)))
        t = np.arange(pieces) / pieces
        out.append(a + t[:, None] * (b - a))
    if not closed:
        out.append(points[-1:])
    return np.concatenate(out)


def wall_particles(tank: Tank, spacing: float, layers: int, first_offset: float) -> np.ndarray:
    """Wall particle positions (M, 2) in the tank frame."""
    out = []
    for points, closed in tank.wall_polylines():
        for layer in range(layers):
            distance = first_offset + layer * spacing
            line = offset_polyline(points, closed, distance) if distance > 0 else points
            out.append(sample_polyline(line, closed, spacing))
    return np.concatenate(out)


def fluid_particles(tank: Tank, boxes, dx: float, solids=(), surfaces=None):
    """Fluid lattice positions (F, 2), the free-surface height above each [m], the index of
    the fill block each came from, and the lattice cell area of each [m²] (the block is
    divided evenly, so the spacing is within half a particle of dx and the mass ρ0·area
    matches the volume exactly).

    Overlapping blocks are merged (a lattice point already taken is not repeated); points
    outside the tank, closer than 0.4·dx to a wall, or inside or closer than 0.4·dx to a solid
    (baffle polygon) are left out.  ``surfaces[k]``, when given, is the initial free surface
    y(x) of block k (a wavy layer): only points below it are kept.
    """
    points, surface, origin, areas = [], [], [], []
    surfaces = surfaces or [None] * len(boxes)
    for index, ((x0, x1, y0, y1), top) in enumerate(zip(boxes, surfaces)):
        nx = max(1, int(round((x1 - x0) / dx)))
        ny = max(1, int(round((y1 - y0) / dx)))
        gx = x0 + (np.arange(nx) + 0.5) * (x1 - x0) / nx
        gy = y0 + (np.arange(ny) + 0.5) * (y1 - y0) / ny
        xx, yy = np.meshgrid(gx, gy, indexing="xy")
        block = np.column_stack([xx.ravel(), yy.ravel()])
        level = np.full(len(block), y1)
        if top is not None:
            level = top(block[:, 0])
            keep = block[:, 1] < level
            block, level = block[keep], level[keep]
        if points:
            taken = np.concatenate(points)
            keep = np.ones(len(block), bool)
            for k in range(0, len(block), 4096):
                chunk = block[k:k + 4096]
                d2 = np.min(np.sum((chunk[:, None, :] - taken[None, :, :]) ** 2, axis=-1), axis=1)
                keep[k:k + 4096] = d2 > (0.5 * dx) ** 2
            block, level = block[keep], level[keep]
        points.append(block)
        surface.append(level)
        origin.append(np.full(len(block), index))
        areas.append(np.full(len(block), (x1 - x0) / nx * (y1 - y0) / ny))
    if not points:  # an empty tank (a structure's reference run)
        return np.zeros((0, 2)), np.zeros(0), np.zeros(0, int), np.zeros(0)
    pts = np.concatenate(points)
    surf = np.concatenate(surface)
    src = np.concatenate(origin)
    area = np.concatenate(areas)
    inside = tank.contains(pts, margin=0.4 * dx)  # lattice spacing is within ±dx/(2n) of dx
    for polygon in solids:
        solid = Tank(polygon, True)
        inside &= ~solid.contains(pts, margin=-0.4 * dx)
    return pts[inside], surf[inside], src[inside], area[inside]


def surface_above(points: np.ndarray, boxes) -> np.ndarray:
    """Height of the fluid surface above each (wall) point at t = 0, from the fill blocks [m].

    A point below a block (within its x range, clamped to it) takes the highest block top.
    """
    surf = np.zeros(len(points))
    for x0, x1, y0, y1 in boxes:
        under = (points[:, 0] >= x0 - 1e-9) & (points[:, 0] <= x1 + 1e-9)
        surf = np.where(under, np.maximum(surf, y1), surf)
    return surf


# -- point-in-polygon and distance kernels (the tank tests of set-up and of the leak check) --

@njit(cache=True, inline="always")
def _in_polygon(px, py, verts):
    """Crossing-number test (even–odd rule; O'Rourke 1998, §7.4) of one point."""
    inside = False
    nv = verts.shape[0]
    ax, ay = verts[nv - 1, 0], verts[nv - 1, 1]
    for k in range(nv):
        bx, by = verts[k, 0], verts[k, 1]
        if (by > py) != (ay > py):
            if px < ax + (py - ay) * (bx - ax) / (by - ay):
                inside = not inside
        ax, ay = bx, by
    return inside


@njit(cache=True, inline="always")
def _segment_distance(px, py, segs):
    """Distance from one point to the nearest of the segments ``segs`` (S, 4): (ax, ay, bx, by)."""
    best = np.inf
    for k in range(segs.shape[0]):
        ax, ay, bx, by = segs[k, 0], segs[k, 1], segs[k, 2], segs[k, 3]
        ux, uy = bx - ax, by - ay
        t = ((px - ax) * ux + (py - ay) * uy) / (ux * ux + uy * uy)
        t = min(max(t, 0.0), 1.0)
        best = min(best, math.hypot(px - (ax + t * ux), py - (ay + t * uy)))
    return best


@njit(cache=True, inline="always")
def _inside_with_margin(px, py, verts, segs, margin):
    """Inside the polygon and at least ``margin`` from the segments; a negative margin grows
    the polygon by −margin."""
    inside = _in_polygon(px, py, verts)
    if margin > 0.0 and inside:
        return _segment_distance(px, py, segs) >= margin
    if margin < 0.0 and not inside:
        return _segment_distance(px, py, segs) <= -margin
    return inside


@njit(cache=True, parallel=True)
def _contains(points, verts, segs, margin):
    out = np.zeros(points.shape[0], np.bool_)
    for i in prange(points.shape[0]):
        out[i] = _inside_with_margin(points[i, 0], points[i, 1], verts, segs, margin)
    return out


@njit(cache=True, parallel=True)
def _distances(points, segs):
    """Distance of each point (N, 2) to the nearest of the segments (M, 4: x0, y0, x1, y1) [m]."""
    out = np.empty(points.shape[0])
    for i in prange(points.shape[0]):
        out[i] = _segment_distance(points[i, 0], points[i, 1], segs)
    return out


@njit(cache=True, parallel=True)
def _fluid_outside(x, kind, verts, segs, grow, moves, px, py, dx, dy, theta):
    c = math.cos(theta)
    s = math.sin(theta)
    out = np.zeros(x.shape[0], np.bool_)
    for i in prange(x.shape[0]):
        if kind[i] != 0:
            continue
        if moves:
            tx, ty = tank_frame_point(x[i, 0], x[i, 1], px, py, dx, dy, c, s)
        else:
            tx, ty = x[i, 0], x[i, 1]
        out[i] = not _inside_with_margin(tx, ty, verts, segs, -grow)
    return out


# --------------------------------------------------------------------------------------------
# ghost nodes of the modified dynamic boundary (mDBC)
# --------------------------------------------------------------------------------------------
def ghost_offsets(walls: np.ndarray, samples: np.ndarray) -> np.ndarray:
    """mDBC ghost nodes (English et al. 2022): each wall particle's mirror image across the
    wall surface, as the offset x_g − x_w = 2·(P(x_w) − x_w) in the tank frame, P the nearest
    point of the surface (``samples``: points on it, :func:`surface_samples`).  Across a face
    the image is the reflection in its plane; beyond an edge or a corner of the fluid's domain
    the nearest point is the edge or the corner itself, so the image is the point reflection
    through it, as English et al. mirror their corner particles."""
    from scipy.spatial import cKDTree  # set-up only: the solver process stays lean

    if not len(walls):
        return np.zeros_like(walls)
    _, nearest = cKDTree(samples).query(walls)
    return np.ascontiguousarray(2.0 * (samples[nearest] - walls))


def surface_samples(tank, solids, spacing: float) -> np.ndarray:
    """Points on the surface that bounds the fluid — the tank's walls and each solid's outline
    (2D: closed polygons (M, 2); 3D: :class:`BoxSolid` / :class:`PrismSolid`) — at most
    ``spacing`` apart, without those the fluid never touches: outside the tank, or inside
    another solid.  Nearest-point queries on them are off by at most spacing/√2 along the
    surface (spacing/2 in 2D) and by a second-order amount across it."""
    if tank.dim == 2:
        parts = [sample_polyline(points, closed, spacing) for points, closed in tank.wall_polylines()]
        parts += [sample_polyline(polygon, True, spacing) for polygon in solids]
    else:
        faces = list(tank.faces()) + [face for solid in solids for face in solid.faces()]
        parts = [_sample_face(face, spacing) for face in faces]
    cloud = np.concatenate(parts)
    return np.ascontiguousarray(cloud[fluid_space(tank, solids, cloud, margin=-1e-6 * spacing)])


def fluid_space(tank, solids, points: np.ndarray, margin: float = 0.0) -> np.ndarray:
    """Mask of the tank-frame ``points`` where liquid can be: inside the tank and outside every
    solid fixed to it (2D: closed polygons (M, 2); 3D: :class:`BoxSolid` / :class:`PrismSolid`),
    at least ``margin`` from both (a negative margin takes in their surfaces)."""
    points = np.ascontiguousarray(points, dtype=float).reshape(-1, tank.dim)
    keep = tank.contains(points, margin=margin)
    for solid in solids:
        if tank.dim == 2:
            keep &= ~Tank(np.asarray(solid, float), True).contains(points, margin=-margin)
        else:
            keep &= ~solid.occupies(points, margin)
    return keep


class GaugeColumn(NamedTuple):
    """Where an elevation gauge looks for the free surface: heights along the tank-frame
    vertical through its plan position, measured from the tank's lowest point [m].

    samples : heights where the colour function is read, each at least ``clearance`` above the
        floor (or solid) below it and below the wall above it: there the kernel is not cut off
    first : whether each sample opens a stretch of liquid space (after the floor or a solid)
    below : the reading where the colour is below ½ at a first sample: the floor under the
        first stretch (a dry gauge), else the underside of the solid it passed
    full : the reading where the colour never falls below ½ (the roof, or the column's top)
    floor : the floor under the gauge
    """

    samples: np.ndarray
    first: np.ndarray
    below: np.ndarray
    full: float
    floor: float


def gauge_column(tank, solids, plan, clearance: float, step: float) -> GaugeColumn:
    """The :class:`GaugeColumn` at tank-frame ``plan`` ((x,) in 2D, (x, y) in 3D): the vertical
    is cut into the stretches where liquid can be (:func:`fluid_space`, their ends found by
    bisection to 1e-9 of the tank's height), each sampled every ``step`` from ``clearance``
    above its bottom to ``clearance`` below its top (to its top where it is open sky).
    Raises GeometryError when the vertical never enters the liquid's space with that room."""
    low, high = float(tank.lower[-1]), float(tank.upper[-1])
    plan = [float(v) for v in plan]
    fine = min(step, 0.25 * clearance)
    z = np.linspace(low - fine, high + fine, int(np.ceil((high - low) / fine)) + 3)
    inside = fluid_space(tank, solids, np.array([[*plan, v] for v in z]))

    def edge(a: float, b: float) -> float:  # inside at b, not at a: the boundary between
        for _ in range(60):
            mid = 0.5 * (a + b)
            if fluid_space(tank, solids, np.array([[*plan, mid]]))[0]:
                b = mid
            else:
                a = mid
            if abs(b - a) < 1e-9 * max(high - low, 1e-12):
                break
        return 0.5 * (a + b)

    stretches = []  # (bottom, top, open above) of each run of liquid space
    k = 0
    while k < len(z):
        if not inside[k]:
            k += 1
            continue
        start = k
        while k < len(z) and inside[k]:
            k += 1
        bottom = edge(z[start - 1], z[start]) if start > 0 else low
        top = edge(z[k], z[k - 1]) if k < len(z) else high
        stretches.append((bottom, top, k == len(z)))
    if not stretches:
        raise GeometryError("lies in a wall or a solid from the bottom to the top of the tank")
    samples, first, below = [], [], []
    previous_top = stretches[0][0]
    for bottom, top, sky in stretches:
        end = min(top, high) if sky else top - clearance
        heights = bottom + clearance + step * np.arange(max(0, int(np.floor((end - bottom - clearance) / step)) + 1))
        if len(heights):
            samples.extend(heights)
            first.extend([True] + [False] * (len(heights) - 1))
            below.extend([previous_top] * len(heights))
        previous_top = min(top, high)
    if not samples:
        raise GeometryError(f"has no stretch of liquid space {2 * clearance:g} m high above it (two smoothing "
                            "lengths, to read the surface clear of the walls)")
    return GaugeColumn(np.asarray(samples) - low, np.asarray(first), np.asarray(below) - low,
                       previous_top - low, stretches[0][0] - low)


def _sample_face(face: np.ndarray, spacing: float) -> np.ndarray:
    """Points of a planar polygon (K, 3) at most ``spacing`` apart: its edges and a square
    lattice of its inside, in the plane's own axes (the crossing-number test, any polygon)."""
    face = np.asarray(face, float)
    centre = face.mean(axis=0)
    normal = np.zeros(3)
    for a, b in zip(face, np.roll(face, -1, axis=0)):  # Newell's normal
        normal += np.cross(a - centre, b - centre)
    normal /= np.linalg.norm(normal)
    u = face[1] - face[0]
    u -= normal * (u @ normal)
    u /= np.linalg.norm(u)
    w = np.cross(normal, u)
    flat = np.column_stack([(face - centre) @ u, (face - centre) @ w])
    lo, hi = flat.min(axis=0), flat.max(axis=0)
    gu = lo[0] + spacing * np.arange(int(np.ceil((hi[0] - lo[0]) / spacing)) + 1)
    gw = lo[1] + spacing * np.arange(int(np.ceil((hi[1] - lo[1]) / spacing)) + 1)
    uu, ww = np.meshgrid(gu, gw, indexing="ij")
    grid = np.column_stack([uu.ravel(), ww.ravel()])
    grid = grid[inside_polygon(grid, flat)]
    edges = sample_polyline(face, True, spacing)
    return np.concatenate([centre + grid[:, :1] * u + grid[:, 1:] * w, edges])


segment_distances = _distances  # the public name (setup.wall_distance)
