"""Reference frames: the rigid pose of the tank and the transforms between its frame and the
laboratory's.

A pose (:class:`Kinematics`) gives, at one instant, the displacement ``d`` of the tank-frame
origin and the rotation about a pivot ``P`` (in 2D the roll angle θ about z, positive
counter-clockwise), with their first and second derivatives.  A tank-frame point ``X`` is
then at

    x = P + d + R(θ)·(X − P)
    v = d' + θ'·ẑ × r,       a = d'' + θ''·ẑ × r − θ'²·r,       r = x − P − d

The kernels here (:func:`place_rigid`, :func:`tank_frame_point`) are the 2D forms; a 3D pose
adds its rotation matrix and its own kernels beside them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from .state import FLUID


@dataclass
class Kinematics:
    """Rigid motion at one instant: displacement [m], roll angle [rad] and their derivatives."""

    d: np.ndarray  # (dim,) displacement of the tank-frame origin
    dv: np.ndarray  # (dim,) its velocity
    da: np.ndarray  # (dim,) its acceleration
    theta: float = 0.0
    omega: float = 0.0
    alpha: float = 0.0

    @classmethod
    def rest(cls, dim: int = 2) -> "Kinematics":
        return cls(np.zeros(dim), np.zeros(dim), np.zeros(dim))

    @property
    def dim(self) -> int:
        return int(self.d.shape[0])

    def rotation(self) -> np.ndarray:
        """R(θ), the (dim, dim) rotation from the tank frame to the laboratory's."""
        c, s = math.cos(self.theta), math.sin(self.theta)
        return np.array([[c, -s], [s, c]])


def transform(points_tank: np.ndarray, k: Kinematics, pivot: np.ndarray) -> np.ndarray:
    """Tank-frame points (M, dim) → laboratory frame."""
    c, s = math.cos(k.theta), math.sin(k.theta)
    rel = points_tank - pivot
    out = np.empty_like(points_tank, dtype=float)
    out[:, 0] = pivot[0] + k.d[0] + c * rel[:, 0] - s * rel[:, 1]
    out[:, 1] = pivot[1] + k.d[1] + s * rel[:, 0] + c * rel[:, 1]
    return out


def inverse_transform(points_lab: np.ndarray, k: Kinematics, pivot: np.ndarray) -> np.ndarray:
    """Laboratory-frame points (M, dim) → tank frame."""
    c, s = math.cos(k.theta), math.sin(k.theta)
    rel = points_lab - pivot - k.d
    out = np.empty_like(points_lab, dtype=float)
    out[:, 0] = pivot[0] + c * rel[:, 0] + s * rel[:, 1]
    out[:, 1] = pivot[1] - s * rel[:, 0] + c * rel[:, 1]
    return out


@njit(cache=True, inline="always")
def tank_frame_point(x, y, px, py, dx, dy, c, s):
    """One laboratory-frame point → tank frame (the arithmetic of :func:`inverse_transform`,
    operation for operation; ``c``, ``s``: cos and sin of the roll angle), for kernels that
    must not copy the positions."""
    rx = x - px - dx
    ry = y - py - dy
    return px + c * rx + s * ry, py - s * rx + c * ry


@njit(cache=True, error_model="numpy", fastmath=True, parallel=True)
def place_rigid(x, v, wall_acc, x_tank, v_slide, kind, move_fluid, px, py, dx_, dy_, vx_, vy_,
                ax_, ay_, theta, omega, alpha):
    """Place wall particles (and, with ``move_fluid``, fluid ones) where the rigid tank puts
    them: position, velocity (plus each particle's sliding velocity ``v_slide``, tank frame)
    and acceleration.  ``wall_acc`` and ``v_slide`` may be empty (not needed / no sliding
    wall)."""
    c = math.cos(theta)
    s = math.sin(theta)
    slide = v_slide.shape[0] > 0
    keep_acc = wall_acc.shape[0] > 0
    for i in prange(x.shape[0]):
        if kind[i] == FLUID and not move_fluid:
            continue
        rx = x_tank[i, 0] - px
        ry = x_tank[i, 1] - py
        lx = c * rx - s * ry  # rotated arm, lab frame
        ly = s * rx + c * ry
        x[i, 0] = px + dx_ + lx
        x[i, 1] = py + dy_ + ly
        ux = vx_ - omega * ly
        uy = vy_ + omega * lx
        if slide:
            ux += c * v_slide[i, 0] - s * v_slide[i, 1]
            uy += s * v_slide[i, 0] + c * v_slide[i, 1]
        v[i, 0] = ux
        v[i, 1] = uy
        if keep_acc:
            wall_acc[i, 0] = ax_ - alpha * ly - omega * omega * lx
            wall_acc[i, 1] = ay_ + alpha * lx - omega * omega * ly
