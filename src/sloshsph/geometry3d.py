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
        p = np.asarray(point, float)
        gaps = np.concatenate([np.abs(p - self.lower), np.abs(self.upper - p)])
        if not self.roof:
            gaps[5] = np.inf
        face = int(np.argmin(gaps))
        normal = np.zeros(3)
        normal[face % 3] = 1.0 if face < 3 else -1.0
        return normal

    def floor_at(self, x: float, y: float | None = None) -> float:
        """The bottom's height under (x, y) [m]."""
        return 0.0

    def roof_at(self, x: float, y: float | None = None) -> float:
        return float(self.size[2])

    def faces(self) -> list[np.ndarray]:
        """The wall faces as quadrilaterals (4, 3) of the inner surface (for the VTK surface)."""
        lx, ly, lz = self.size
        c = np.array([[0, 0, 0], [lx, 0, 0], [lx, ly, 0], [0, ly, 0],
                      [0, 0, lz], [lx, 0, lz], [lx, ly, lz], [0, ly, lz]], float)
        quads = [[0, 3, 2, 1], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]]
        if self.roof:
            quads.append([4, 5, 6, 7])
        return [c[q] for q in quads]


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
