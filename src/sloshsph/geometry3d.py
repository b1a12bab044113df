"""Three-dimensional tanks and their particles.

The tank frame of a 3D case has its origin at the inner bottom corner of the tank, x along
its length, y across it (its breadth) and z up; gravity points along −z by default.  This is
the 2D frame with the vertical moved from the second axis to the third: in both, the
vertical is the last axis.

A box tank's walls are the six faces of ``[0, L] × [0, B] × [0, H]`` (five for an open top).
Wall particles lie on the lattice that continues each face's in-plane spacing outwards, at
``offset + k·Δx_vp`` from the face for layer ``k`` — in 3D as the 2D walls do along each edge
(:mod:`sloshsph.geometry`), with the edges and corners of the shell filled by the same
lattice.  Fluid particles fill the ``[[fill]]`` blocks on a cubic lattice at ``dx/2`` from the
block faces (each block divided evenly, so the volume ρ0·V/ρ0 is exact), and only inside the
tank.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import GeometryError


@dataclass
class BoxTank:
    """A box tank ``[0, length] × [0, breadth] × [0, height]`` in the tank frame [m].

    Attributes
    ----------
    size : (3,) float64 — inner length, breadth and height [m]
    roof : bool — whether the top face is a wall
    """

    size: np.ndarray
    roof: bool

    dim = 3

    @property
    def lower(self) -> np.ndarray:
        return np.zeros(3)

    @property
    def upper(self) -> np.ndarray:
        return np.asarray(self.size, float)

    def contains(self, points: np.ndarray, margin: float = 0.0) -> np.ndarray:
        """True for tank-frame points inside the tank and at least ``margin`` from its walls
        (a negative margin grows the tank by −margin; an open tank extends upwards without
        end).  For a box the distance outside is the Euclidean one, as in 2D."""
        pts = np.asarray(points, float).reshape(-1, 3)
        lower, upper = self.lower, self.upper.copy()
        if not self.roof:
            upper[2] = np.inf
        if margin >= 0.0:
            return np.all((pts >= lower + margin) & (pts <= upper - margin), axis=1)
        outside = np.maximum(np.maximum(lower - pts, pts - upper), 0.0)
        return np.sqrt(np.sum(outside * outside, axis=1)) <= -margin

    def distance_to_walls(self, points: np.ndarray) -> np.ndarray:
        """Distance of each tank-frame point inside the tank to the nearest wall face [m]."""
        pts = np.asarray(points, float).reshape(-1, 3)
        gaps = np.concatenate([pts - self.lower, self.upper - pts], axis=1)
        if not self.roof:
            gaps = gaps[:, :5]
        return np.min(np.abs(gaps), axis=1)

    def inward_normal(self, point) -> np.ndarray:
        """Inward unit normal of the wall face nearest to ``point``."""
        return -nearest_face(self.lower, self.upper, point, top=self.roof)[1]

    def floor_at(self, x: float, y: float | None = None) -> float:
        """The bottom's height under (x, y) [m]."""
        return 0.0

    def volume_below(self, level: float) -> float:
        """The tank's volume below z = ``level`` [m³]."""
        return float(self.size[0] * self.size[1] * np.clip(level, 0.0, self.size[2]))

    def roof_at(self, x: float, y: float | None = None) -> float:
        return float(self.size[2])

    def faces(self) -> list[np.ndarray]:
        """The wall faces as quadrilaterals (4, 3) of the inner surface (for the VTK surface)."""
        return box_faces(self.lower, self.upper, top=self.roof)

    def wall_particles(self, spacing: float, layers: int, first_offset: float) -> np.ndarray:
        return box_wall_particles(self, spacing, layers, first_offset)

    def slice_outline(self, y: float) -> np.ndarray:
        """The tank's section by the plane at ``y``, a closed polyline (5, 3) in the x–z plane."""
        return rectangle_outline(float(self.size[0]), y, 0.0, float(self.size[2]))


def rectangle_outline(length: float, y: float, bottom: float, top: float) -> np.ndarray:
    """The closed rectangle [0, length] × [bottom, top] in the plane at ``y`` (x–z)."""
    return np.array([[0.0, y, bottom], [length, y, bottom], [length, y, top], [0.0, y, top], [0.0, y, bottom]])


def box_faces(lower, upper, top: bool = True) -> list[np.ndarray]:
    """The faces of the box ``lower``–``upper`` as quadrilaterals (4, 3), the top one only with
    ``top``."""
    (x0, y0, z0), (x1, y1, z1) = lower, upper
    c = np.array([[x0, y0, z0], [x1, y0, z0], [x1, y1, z0], [x0, y1, z0],
                  [x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]], float)
    quads = [[0, 3, 2, 1], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]]
    if top:
        quads.append([4, 5, 6, 7])
    return [c[q] for q in quads]


class SolidTank:
    """A closed 3D tank given by its signed distance (negative inside, the distance to the
    nearest wall surface): a section extruded along x (:class:`PrismaticTank`) or a horizontal
    cylinder (:class:`CylinderTank`).  Its walls are the points of a lattice of spacing Δx_vp
    whose distance outside the surface lies in the wall layers' band (:meth:`wall_particles`),
    as DualSPHysics fills a boundary from a lattice; the fluid is the fill blocks' lattice
    inside it (:func:`box_fluid_particles`)."""

    dim = 3
    roof = True

    def signed_distance(self, points: np.ndarray) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def contains(self, points: np.ndarray, margin: float = 0.0) -> np.ndarray:
        """Inside and at least ``margin`` from the walls (a negative margin grows the tank)."""
        return self.signed_distance(np.asarray(points, float).reshape(-1, 3)) <= -margin

    def distance_to_walls(self, points: np.ndarray) -> np.ndarray:
        return np.abs(self.signed_distance(np.asarray(points, float).reshape(-1, 3)))

    def inward_normal(self, point) -> np.ndarray:
        """−∇d at ``point`` (central differences), the unit normal into the tank."""
        p = np.asarray(point, float)
        eps = 1e-6 * float(np.max(self.upper - self.lower))
        grad = np.array([(self.signed_distance((p + eps * e)[None])[0] - self.signed_distance((p - eps * e)[None])[0])
                         / (2 * eps) for e in np.eye(3)])
        return -grad / np.linalg.norm(grad)

    def wall_particles(self, spacing: float, layers: int, first_offset: float) -> np.ndarray:
        """Wall particles (M, 3): the lattice points (spacing Δx_vp, aligned on the bounding
        box) whose distance outside the surface d lies in (first_offset − Δx_vp/2,
        first_offset + (layers − ½)·Δx_vp] — ``layers`` layers about ``first_offset`` out, the
        first on the surface itself when that is 0; built slab by slab along x."""
        depth = first_offset + layers * spacing
        lo, hi = self.lower - depth, self.upper + depth
        axes = [lo[a] + spacing * np.arange(int(np.ceil((hi[a] - lo[a]) / spacing)) + 1) for a in range(3)]
        yy, zz = np.meshgrid(axes[1], axes[2], indexing="ij")
        plane = np.column_stack([yy.ravel(), zz.ravel()])
        band_lo, band_hi = first_offset - 0.5 * spacing, first_offset + (layers - 0.5) * spacing
        slabs = []
        for x in axes[0]:
            pts = np.column_stack([np.full(len(plane), x), plane])
            d = self.signed_distance(pts)
            slabs.append(pts[(d > band_lo) & (d <= band_hi)])
        return np.ascontiguousarray(np.concatenate(slabs))

    def slice_outline(self, y: float) -> np.ndarray:
        return rectangle_outline(float(self.upper[0] - self.lower[0]), y, self.floor_at(0.0, y), self.roof_at(0.0, y))


def _segments_distance(points: np.ndarray, verts: np.ndarray) -> np.ndarray:
    """Distance of 2D points (M, 2) to the closed polygon ``verts`` (V, 2)."""
    best = np.full(len(points), np.inf)
    for a, b in zip(verts, np.roll(verts, -1, axis=0)):
        ab = b - a
        t = np.clip(((points - a) @ ab) / (ab @ ab), 0.0, 1.0)
        best = np.minimum(best, np.linalg.norm(points - (a + t[:, None] * ab), axis=1))
    return best


def inside_polygon(points: np.ndarray, verts: np.ndarray) -> np.ndarray:
    """Crossing-number test (even–odd rule; O'Rourke 1998, §7.4) of 2D points."""
    inside = np.zeros(len(points), bool)
    px, py = points[:, 0], points[:, 1]
    for (ax, ay), (bx, by) in zip(np.roll(verts, 1, axis=0), verts):
        crosses = (by > py) != (ay > py)
        with np.errstate(divide="ignore", invalid="ignore"):
            at = ax + (py - ay) * (bx - ax) / (by - ay)
        inside ^= crosses & (px < at)
    return inside


def clip_polygon(polygon: np.ndarray, box) -> np.ndarray:
    """A polygon clipped to the rectangle ``box`` = (x0, x1, y0, y1) (Sutherland & Hodgman 1974)."""
    x0, x1, y0, y1 = box
    edges = [(0, x0, 1.0), (0, x1, -1.0), (1, y0, 1.0), (1, y1, -1.0)]  # axis, value, inside side
    points = [tuple(p) for p in polygon]
    for axis, value, side in edges:
        if not points:
            break
        clipped = []
        for k, cur in enumerate(points):
            prev = points[k - 1]
            inside_cur = side * (cur[axis] - value) >= 0
            inside_prev = side * (prev[axis] - value) >= 0
            if inside_cur != inside_prev:
                f = (value - prev[axis]) / (cur[axis] - prev[axis])
                clipped.append(tuple(prev[a] + f * (cur[a] - prev[a]) for a in range(2)))
            if inside_cur:
                clipped.append(cur)
        points = clipped
    return np.asarray(points, float).reshape(-1, 2)


def polygon_area(polygon: np.ndarray) -> float:
    """The area of a simple polygon (the shoelace formula)."""
    if len(polygon) < 3:
        return 0.0
    x, y = polygon[:, 0], polygon[:, 1]
    return 0.5 * abs(float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)))


@dataclass
class PrismaticTank(SolidTank):
    """A section (a convex polygon in the y–z plane, counter-clockwise) extruded along x over
    ``length``: the chamfered LNG-type tank (Faltinsen & Timokha 2009, ch. 1)."""

    section: np.ndarray
    length: float

    @property
    def lower(self) -> np.ndarray:
        return np.array([0.0, *self.section.min(axis=0)])

    @property
    def upper(self) -> np.ndarray:
        return np.array([self.length, *self.section.max(axis=0)])

    def signed_distance(self, points: np.ndarray) -> np.ndarray:
        yz = points[:, 1:]
        d2 = _segments_distance(yz, self.section)
        d2 = np.where(inside_polygon(yz, self.section), -d2, d2)
        dx = np.maximum(-points[:, 0], points[:, 0] - self.length)  # the end walls (negative inside)
        inside = np.minimum(np.maximum(d2, dx), 0.0)
        outside = np.sqrt(np.maximum(d2, 0.0) ** 2 + np.maximum(dx, 0.0) ** 2)
        return inside + outside

    def _crossings(self, y: float) -> np.ndarray:
        zs = []
        for (ay, az), (by, bz) in zip(self.section, np.roll(self.section, -1, axis=0)):
            if (ay - y) * (by - y) <= 0 and ay != by:
                zs.append(az + (y - ay) / (by - ay) * (bz - az))
        return np.asarray(zs)

    def floor_at(self, x: float, y: float | None = None) -> float:
        return float(self._crossings(0.5 * (self.lower[1] + self.upper[1]) if y is None else y).min())

    def roof_at(self, x: float, y: float | None = None) -> float:
        return float(self._crossings(0.5 * (self.lower[1] + self.upper[1]) if y is None else y).max())

    def volume_below(self, level: float) -> float:
        """The tank's volume below z = ``level`` [m³]: the section clipped there, times the length."""
        (y0, z0), (y1, _) = self.section.min(axis=0), self.section.max(axis=0)
        return polygon_area(clip_polygon(self.section, (y0 - 1.0, y1 + 1.0, z0 - 1.0, level))) * self.length

    def faces(self) -> list[np.ndarray]:
        ends = [np.column_stack([np.full(len(self.section), x), self.section]) for x in (0.0, self.length)]
        sides = [np.array([[0.0, *a], [self.length, *a], [self.length, *b], [0.0, *b]])
                 for a, b in zip(self.section, np.roll(self.section, -1, axis=0))]
        return [ends[0][::-1], ends[1], *sides]


@dataclass
class CylinderTank(SolidTank):
    """A horizontal cylinder of ``diameter``, its axis along x at y = z = diameter/2,
    ``length`` long overall (a road or rail tanker's shell), with flat heads or, where
    ``head_depth`` a > 0, semi-ellipsoidal dished heads of that depth (the 2:1 head of pressure
    vessels has a = diameter/4): the shell then spans a ≤ x ≤ length − a and each head is the
    half-ellipsoid (u/a)² + (ρ/r)² = 1, u the distance beyond the shell's end, ρ from the axis."""

    diameter: float
    length: float
    head_depth: float = 0.0
    segments = 48  # the faces' polygon of the shell (for the ParaView surface)

    @property
    def lower(self) -> np.ndarray:
        return np.zeros(3)

    @property
    def upper(self) -> np.ndarray:
        return np.array([self.length, self.diameter, self.diameter])

    def _beyond_shell(self, x: np.ndarray) -> np.ndarray:
        """u: how far beyond the cylindrical shell's nearer end x lies (0 along the shell)."""
        a = self.head_depth
        return np.maximum(np.maximum(a - x, x - (self.length - a)), 0.0)

    def signed_distance(self, points: np.ndarray) -> np.ndarray:
        r = 0.5 * self.diameter
        rho = np.hypot(points[:, 1] - r, points[:, 2] - r)
        radial = rho - r
        if self.head_depth <= 0.0:  # flat heads: the exact distance to the capped cylinder
            dx = np.maximum(-points[:, 0], points[:, 0] - self.length)
            inside = np.minimum(np.maximum(radial, dx), 0.0)
            outside = np.sqrt(np.maximum(radial, 0.0) ** 2 + np.maximum(dx, 0.0) ** 2)
            return inside + outside
        # dished heads: the ellipsoid's level set F = q − 1, q = sqrt((u/a)² + (ρ/r)²), over its
        # gradient's length, the distance to first order in F (Taubin 1994) — exact along
        # the shell, where u = 0 and it is ρ − r
        a = self.head_depth
        u = self._beyond_shell(points[:, 0])
        q = np.sqrt((u / a) ** 2 + (rho / r) ** 2)
        grad = np.sqrt((u / (a * a)) ** 2 + (rho / (r * r)) ** 2) / np.maximum(q, 1e-300)
        head = (q - 1.0) / np.maximum(grad, 1e-300)
        return np.where(u > 0.0, head, radial)

    def _radius_at(self, x: float) -> float:
        """The radius of the tank's circular section at x (smaller within a dished head)."""
        r = 0.5 * self.diameter
        if self.head_depth <= 0.0:
            return r if 0.0 <= x <= self.length else 0.0
        u = float(self._beyond_shell(np.array([x]))[0])
        return r * float(np.sqrt(max(1.0 - (u / self.head_depth) ** 2, 0.0)))

    def floor_at(self, x: float, y: float | None = None) -> float:
        r = 0.5 * self.diameter
        radius = self._radius_at(x)
        y = r if y is None else y
        return float(r - np.sqrt(max(radius * radius - (y - r) ** 2, 0.0)))

    def roof_at(self, x: float, y: float | None = None) -> float:
        return float(self.diameter - self.floor_at(x, y))

    def slice_outline(self, y: float) -> np.ndarray:
        """The closed outline (x, y, z) of the section at y: a rectangle with flat heads, the
        heads' curves (16 steps each) with dished ones."""
        if self.head_depth <= 0.0:
            return super().slice_outline(y)
        a, L = self.head_depth, self.length
        theta = np.linspace(0.0, 0.5 * np.pi, 17)
        xs = np.concatenate([a - a * np.cos(theta), L - a + a * np.sin(theta)])
        floor = np.array([self.floor_at(x, y) for x in xs])
        bottom = np.column_stack([xs, np.full(len(xs), y), floor])
        top = np.column_stack([xs[::-1], np.full(len(xs), y), self.diameter - floor[::-1]])
        outline = np.vstack([bottom, top])
        return np.vstack([outline, outline[:1]])

    def volume_below(self, level: float) -> float:
        """The tank's volume below z = ``level`` [m³]: along x, the circular segment of the
        section of radius R(x) below the level, A = R²·acos((R − h)/R) − (R − h)·sqrt(2Rh − h²)
        with h = level − (r − R), times the shell's length, plus each head's integral over
        its depth (64-point Gauss–Legendre)."""
        r, a = 0.5 * self.diameter, self.head_depth

        def segment(radius):
            radius = np.asarray(radius, float)
            h = np.clip(level - (r - radius), 0.0, 2.0 * radius)
            with np.errstate(invalid="ignore", divide="ignore"):
                area = radius * radius * np.arccos(np.where(radius > 0, (radius - h) / np.maximum(radius, 1e-300), 1.0)) \
                    - (radius - h) * np.sqrt(np.maximum(2.0 * radius * h - h * h, 0.0))
            return np.where(radius > 0, area, 0.0)

        shell = float(segment(r)) * (self.length - 2.0 * a)
        if a <= 0.0:
            return shell
        nodes, weights = np.polynomial.legendre.leggauss(64)
        u = 0.5 * a * (nodes + 1.0)
        heads = 2.0 * 0.5 * a * float(np.sum(weights * segment(r * np.sqrt(1.0 - (u / a) ** 2))))
        return shell + heads

    def faces(self) -> list[np.ndarray]:
        r = 0.5 * self.diameter
        angles = np.linspace(0.0, 2 * np.pi, self.segments, endpoint=False)
        ring = np.column_stack([np.cos(angles), np.sin(angles)])
        a = self.head_depth
        if a > 0.0:  # stations along x: the heads' profile in 8 steps each (to 2 % of r at the poles)
            u = a * np.sin(np.linspace(0.5 * np.pi, 0.0, 9)[:-1]) * 0.9998
            xs = np.concatenate([(a - u), [a, self.length - a], (self.length - a + u[::-1])])
        else:
            xs = np.array([0.0, self.length])
        rings = [np.column_stack([np.full(len(ring), x), r + self._radius_at(x) * ring]) for x in xs]
        sides = [np.array([p, q, s, t]) for left, right in zip(rings[:-1], rings[1:])
                 for p, q, s, t in zip(left, right, np.roll(right, -1, axis=0), np.roll(left, -1, axis=0))]
        return [rings[0][::-1], rings[-1], *sides]


class MeshTank(SolidTank):
    """The user's own closed tank: a watertight triangulated surface (STL, OBJ, PLY … read by
    trimesh, Dawson-Haggerty et al.), scaled by ``scale`` and moved so that its bounding box
    starts at the origin (the tank frame: x along the length, z up).  Distances are trimesh's
    (its closest-point query over the triangles)."""

    def __init__(self, mesh):
        self.mesh = mesh
        self._lower = np.zeros(3)
        self._upper = np.asarray(mesh.bounds[1] - mesh.bounds[0], float)

    @property
    def lower(self) -> np.ndarray:
        return self._lower

    @property
    def upper(self) -> np.ndarray:
        return self._upper

    def signed_distance(self, points: np.ndarray) -> np.ndarray:
        from trimesh.proximity import signed_distance

        out = np.empty(len(points))
        for k in range(0, len(points), 200_000):  # trimesh's query holds a few arrays per point
            out[k:k + 200_000] = -signed_distance(self.mesh, points[k:k + 200_000])  # trimesh: + inside
        return out

    def volume_below(self, level: float) -> float:
        """The tank's volume below z = ``level`` [m³]: the surface cut there (trimesh's plane
        slice, left open), and by the divergence theorem with F = (0, 0, z − level) the volume
        is Σ (z̄ − level)·n_z·A over its triangles (centroid height z̄, outward area vector
        n·A) — the open cut in the plane adds nothing, F vanishing there."""
        if level <= 0.0:
            return 0.0
        if level >= self._upper[2]:
            return float(self.mesh.volume)
        from trimesh.intersections import slice_faces_plane

        vertices, faces = slice_faces_plane(self.mesh.vertices, self.mesh.faces, plane_normal=np.array([0.0, 0.0, -1.0]),
                                            plane_origin=np.array([0.0, 0.0, level]))[:2]
        tri = np.asarray(vertices, float)[faces]
        area_z = 0.5 * np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])[:, 2]
        return float(np.sum((tri[:, :, 2].mean(axis=1) - level) * area_z))

    def _heights(self, x: float, y: float) -> np.ndarray:
        top = float(self._upper[2]) + 1.0
        hits, _, _ = self.mesh.ray.intersects_location([[x, y, top]], [[0.0, 0.0, -1.0]])
        if not len(hits):
            raise GeometryError(f"tank.file: the vertical at (x, y) = ({x:g}, {y:g}) m misses the mesh")
        return hits[:, 2]

    def floor_at(self, x: float, y: float | None = None) -> float:
        return float(self._heights(x, 0.5 * self._upper[1] if y is None else y).min())

    def roof_at(self, x: float, y: float | None = None) -> float:
        return float(self._heights(x, 0.5 * self._upper[1] if y is None else y).max())

    def faces(self) -> list[np.ndarray]:
        return list(np.asarray(self.mesh.triangles, float))

    def slice_outline(self, y: float) -> np.ndarray:
        section = self.mesh.section(plane_origin=[0.0, y, 0.0], plane_normal=[0.0, 1.0, 0.0])
        if section is None:
            return rectangle_outline(float(self._upper[0]), y, 0.0, float(self._upper[2]))
        loops = [np.asarray(d, float) for d in section.discrete]
        loop = max(loops, key=len)
        return np.vstack([loop, loop[:1]])


def mesh_tank(cfg, source_dir: str = "") -> MeshTank:
    """``[tank] shape = "mesh"``: the closed surface in ``file`` (beside the case file),
    multiplied by ``scale`` (0.001 for a mesh in millimetres)."""
    from pathlib import Path

    try:
        import trimesh
    except ImportError:
        raise GeometryError('tank.shape: "mesh" reads the surface with trimesh: pip install "sloshsph[mesh]"') from None
    if not cfg.file:
        raise GeometryError("tank.file: a mesh tank needs its surface file (STL, OBJ, PLY)")
    path = Path(cfg.file)
    if not path.is_absolute() and source_dir:
        path = Path(source_dir) / path
    if not path.is_file():
        raise GeometryError(f"tank.file: {cfg.file!r} not found")
    try:
        mesh = trimesh.load(str(path), force="mesh")
    except Exception as err:  # trimesh raises many kinds for a file it cannot parse
        raise GeometryError(f"tank.file: cannot read {path.name} as a surface mesh ({err})") from None
    if len(mesh.faces) == 0:
        raise GeometryError(f"tank.file: {path.name} holds no triangles")
    if not mesh.is_watertight:
        raise GeometryError(f"tank.file: the surface in {path.name} is not closed (not watertight): a tank must "
                            "hold its water; close the holes in the mesh")
    mesh = mesh.copy()
    mesh.apply_scale(float(cfg.scale))
    mesh.apply_translation(-mesh.bounds[0])
    if mesh.volume < 0:
        mesh.invert()  # inward-facing triangles: turn them so that the inside is the tank's
    return MeshTank(mesh)


def prismatic_tank(cfg) -> PrismaticTank:
    """``[tank] shape = "prismatic"``: the chamfered section (``breadth`` × ``height`` with
    ``chamfer_bottom``/``chamfer_top`` = [across, vertical] cuts, as the 2D "chamfered" tank)
    extruded along x over ``width``."""
    if cfg.breadth is None:
        raise GeometryError("tank.breadth: a prismatic tank needs its breadth (the section's width, along y) [m]")
    if not cfg.roof:
        raise GeometryError("tank.roof: a prismatic tank is closed")
    b, h = float(cfg.breadth), float(cfg.height)
    (bw, bh), (tw, th) = cfg.chamfer_bottom, cfg.chamfer_top
    if bw < 0 or bh < 0 or tw < 0 or th < 0 or 2 * max(bw, tw) >= b or bh + th >= h:
        raise GeometryError("tank.chamfer_bottom: the chamfers must be ≥ 0 and leave a flat bottom, roof and sides")
    verts = [(bw, 0.0), (b - bw, 0.0), (b, bh), (b, h - th), (b - tw, h), (tw, h), (0.0, h - th), (0.0, bh)]
    section = [v for k, v in enumerate(verts) if k == 0 or v != verts[k - 1]]
    if section[-1] == section[0]:
        section.pop()
    return PrismaticTank(np.array(section, float), float(cfg.width))


def cylinder_tank(cfg) -> CylinderTank:
    """``[tank] shape = "cylinder"``: a horizontal cylinder ``width`` long overall (along x)
    of diameter ``height``, flat heads or, with ``head_depth`` > 0, dished (semi-ellipsoidal)
    heads that deep."""
    if cfg.breadth is not None and abs(cfg.breadth - cfg.height) > 1e-12:
        raise GeometryError("tank.breadth: a cylinder's breadth is its diameter, tank.height; leave breadth out")
    if not cfg.roof:
        raise GeometryError("tank.roof: a cylinder is closed")
    head = float(cfg.head_depth)
    if 2.0 * head >= cfg.width:
        raise GeometryError(f"tank.head_depth: two heads of {head:g} m do not fit the {cfg.width:g} m long tank")
    return CylinderTank(float(cfg.height), float(cfg.width), head)


def box_tank(cfg) -> BoxTank:
    """The ``[tank] shape = "box"`` of a case: ``width`` (x) × ``breadth`` (y) × ``height`` (z)."""
    if cfg.breadth is None:
        raise GeometryError('tank.breadth: a box tank needs its breadth (the y extent) [m]')
    return BoxTank(np.array([cfg.width, cfg.breadth, cfg.height], float), cfg.roof)


def _face_coordinates(extent: float, spacing: float, first_offset: float, layers: int) -> tuple[np.ndarray, np.ndarray]:
    """Coordinates along one axis of the shell lattice — ``layers`` outside the low face (the
    first at ``first_offset``, on the face itself when that is 0), the inside divided evenly
    at about ``spacing``, ``layers`` outside the high face — and which of them are the wall
    layers' (not the inside's)."""
    n = max(1, int(round(extent / spacing)))
    inside = (np.arange(n) + 0.5) * extent / n
    out = first_offset + spacing * np.arange(layers)
    coords = np.concatenate([-out[::-1], inside, extent + out])
    layer = np.concatenate([np.ones(layers, bool), np.zeros(n, bool), np.ones(layers, bool)])
    return coords, layer


def box_wall_particles(tank: BoxTank, spacing: float, layers: int, first_offset: float) -> np.ndarray:
    """Wall particle positions (M, 3) of a box tank in the tank frame: every point of the
    shell lattice (:func:`_face_coordinates` along each axis) with at least one coordinate
    in a wall layer; for an open tank, none above the rim.  Built slab by slab along x (the
    inner box is never laid out: a 10⁷-particle tank's shell is made without its interior)."""
    (xs, x_layer), (ys, y_layer), (zs, z_layer) = (_face_coordinates(float(e), spacing, first_offset, layers)
                                                   for e in tank.size)
    if not tank.roof:
        keep = ~z_layer | (zs <= tank.size[2])  # no roof layers (a layer on the rim's plane stays)
        zs, z_layer = zs[keep], z_layer[keep]
    yy, zz = np.meshgrid(ys, zs, indexing="ij")
    plane = np.column_stack([yy.ravel(), zz.ravel()])
    on_ring = np.logical_or.outer(y_layer, z_layer).ravel()
    ring = plane[on_ring]
    slabs = []
    for x, layer in zip(xs, x_layer):
        cut = plane if layer else ring
        slabs.append(np.column_stack([np.full(len(cut), x), cut]))
    return np.ascontiguousarray(np.concatenate(slabs))


def solid_box_particles(lower, upper, spacing: float, layers: int, first_offset: float) -> np.ndarray:
    """Wall particles (M, 3) of a solid box ``lower``–``upper`` (an obstacle): its lattice from
    ``first_offset`` inside each face at ``spacing``, only the points within the wall layers'
    depth (``first_offset + (layers − 1)·spacing``) of its surface; an axis thinner than the
    offsets gets one coordinate, on its mid-plane (a plate thinner than its wall layers)."""
    axes = []
    for lo, hi in zip(lower, upper):
        n = int(np.floor((hi - lo - 2.0 * first_offset) / spacing + 1e-9)) + 1
        if n < 1:
            axes.append(np.array([0.5 * (lo + hi)]))
        else:
            start = 0.5 * (lo + hi) - 0.5 * (n - 1) * spacing  # centred
            axes.append(start + spacing * np.arange(n))
    xx, yy, zz = np.meshgrid(*axes, indexing="ij")
    pts = np.column_stack([xx.ravel(), yy.ravel(), zz.ravel()])
    depth = np.min(np.minimum(pts - np.asarray(lower), np.asarray(upper) - pts), axis=1)
    return np.ascontiguousarray(pts[depth <= first_offset + (layers - 1) * spacing + 1e-9 + 0.5 * spacing])


def nearest_face(lower, upper, point, top: bool = True) -> tuple[float, np.ndarray]:
    """(distance, outward unit normal) of the face of the box ``lower``–``upper`` nearest to
    ``point`` (the top face only with ``top``)."""
    p = np.asarray(point, float)
    gaps = np.concatenate([np.abs(p - np.asarray(lower)), np.abs(np.asarray(upper) - p)])
    if not top:
        gaps[5] = np.inf
    face = int(np.argmin(gaps))
    normal = np.zeros(3)
    normal[face % 3] = -1.0 if face < 3 else 1.0
    return float(gaps[face]), normal


def wall_normal(tank, obstacles, point) -> np.ndarray:
    """The unit normal into the fluid of the solid surface nearest to ``point``: a tank face's
    inward normal, or an obstacle face's outward one (``obstacles``: solids with a
    ``nearest_face(point)``, :class:`sloshsph.geometry.BoxSolid` and ``PrismSolid``)."""
    normal = tank.inward_normal(point)
    best = float(tank.distance_to_walls(np.asarray(point, float))[0])
    for solid in obstacles:
        distance, outward = solid.nearest_face(point)
        if distance < best:
            best, normal = distance, outward
    return normal


def fill_boxes_3d(tank: BoxTank, fill) -> list[tuple[float, ...]]:
    """Fluid blocks (the ``[[fill]]`` options) as (x0, x1, y0, y1, z0, z1) in the tank frame
    [m]; a ``depth`` block spans the tank's length and breadth from its bottom."""
    boxes = []
    for block in fill:
        if block.depth is not None:
            lower, upper = tank.lower, tank.upper
            boxes.append((float(lower[0]), float(upper[0]), float(lower[1]), float(upper[1]),
                          float(lower[2]), float(lower[2] + block.depth)))
        else:
            boxes.append((float(block.x[0]), float(block.x[1]), float(block.y[0]), float(block.y[1]),
                          float(block.z[0]), float(block.z[1])))
    return boxes


def box_fluid_particles(tank: BoxTank, boxes, dx: float):
    """Fluid lattice positions (F, 3), the free-surface height above each [m], the index of
    the fill block each came from, and the lattice cell volume of each [m³].

    Overlapping blocks are merged (a point inside an earlier block is left out); points
    outside the tank or closer than 0.4·dx to a wall are left out (the lattice spacing is
    within ±dx/(2n) of dx)."""
    points, surface, origin, volumes = [], [], [], []
    for index, box in enumerate(boxes):
        spans = [(box[2 * a], box[2 * a + 1]) for a in range(3)]
        counts = [max(1, int(round((hi - lo) / dx))) for lo, hi in spans]
        axes = [lo + (np.arange(n) + 0.5) * (hi - lo) / n for (lo, hi), n in zip(spans, counts)]
        xx, yy, zz = np.meshgrid(*axes, indexing="ij")
        block = np.column_stack([xx.ravel(), yy.ravel(), zz.ravel()])
        for earlier in boxes[:index]:
            lo = np.array(earlier[0::2]) - 1e-12
            hi = np.array(earlier[1::2]) + 1e-12
            block = block[~np.all((block >= lo) & (block <= hi), axis=1)]
        points.append(block)
        surface.append(np.full(len(block), box[5]))
        origin.append(np.full(len(block), index))
        volume = 1.0
        for (lo, hi), n in zip(spans, counts):
            volume *= (hi - lo) / n
        volumes.append(np.full(len(block), volume))
    if not points:
        return np.zeros((0, 3)), np.zeros(0), np.zeros(0, int), np.zeros(0)
    pts = np.concatenate(points)
    inside = tank.contains(pts, margin=0.4 * dx)
    return (pts[inside], np.concatenate(surface)[inside], np.concatenate(origin)[inside],
            np.concatenate(volumes)[inside])


def surface_above_3d(points: np.ndarray, boxes, reach: float) -> np.ndarray:
    """Height of the fluid surface above each (wall) point at t = 0 [m]: the highest top of
    the blocks whose plan (x, y), grown by ``reach`` (the wall shell's thickness, so the
    walls beside a block count as under it), holds the point; 0 elsewhere."""
    surf = np.zeros(len(points))
    for x0, x1, y0, y1, _, z1 in boxes:
        under = ((points[:, 0] >= x0 - reach) & (points[:, 0] <= x1 + reach) &
                 (points[:, 1] >= y0 - reach) & (points[:, 1] <= y1 + reach))
        surf = np.where(under, np.maximum(surf, z1), surf)
    return surf


def mode_velocity_3d(block, box, g: float):
    """The initial velocity (u, v, w)(x, y, z) of a 3D depth layer that starts flat with the
    linear sloshing mode (m, n) = (``wave_mode``, ``wave_mode_y``) of a box, or None.

    The potential φ = B·cos(kx x')·cos(ky y')·cosh(k z')/cosh(k h)·cos(ωt), kx = mπ/L,
    ky = nπ/B, k² = kx² + ky², ω² = g·k·tanh(k h), B = g·a/ω (Faltinsen & Timokha 2009,
    §4.3), at the instant the surface is flat; x', y', z' from the block's lower corner.  The
    surface then rises to a·cos(kx x')·cos(ky y') a quarter period later."""
    if block.depth is None or not block.wave_amplitude or block.wave_start != "velocity":
        return None
    x0, x1, y0, y1, z0, _ = box
    depth = block.depth
    kx = block.wave_mode * np.pi / (x1 - x0)
    ky = block.wave_mode_y * np.pi / (y1 - y0)
    k = float(np.hypot(kx, ky))
    omega = float(np.sqrt(g * k * np.tanh(k * depth)))
    b = g * block.wave_amplitude / omega

    def velocity(x, y, z):
        xs, ys, zs = x - x0, y - y0, z - z0
        ch = np.cosh(k * zs) / np.cosh(k * depth)
        sh = np.sinh(k * zs) / np.cosh(k * depth)
        u = -b * kx * np.sin(kx * xs) * np.cos(ky * ys) * ch
        v = -b * ky * np.cos(kx * xs) * np.sin(ky * ys) * ch
        w = b * k * np.cos(kx * xs) * np.cos(ky * ys) * sh
        return u, v, w

    return velocity
