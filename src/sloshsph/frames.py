"""Reference frames: the rigid pose of the tank and the transforms between its frame and the
laboratory's.

A pose (:class:`Kinematics`) holds the displacement d of the tank-frame origin and the rotation
about a pivot P, with their first and second derivatives; a tank-frame point X is at
x = P + d + R·(X − P), v = d' + ω × r, a = d'' + dω/dt × r + ω × (ω × r), r = x − P − d.  In 2D
R is the roll θ about z (:func:`place_rigid`, :func:`tank_frame_point`); in 3D
R = Rz(ψ)·Ry(θ)·Rx(φ), roll, pitch and yaw in the order of ship motions (ISO 1151, z-y'-x''
Tait–Bryan angles; :func:`euler_pose`, :func:`place_rigid_3d`).  ω and dω/dt written out: the
docs' "Design" page, "Reference frames".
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
    angles: np.ndarray | None = None  # 3D: roll, pitch, yaw [rad] (None: level)
    rates: np.ndarray | None = None  # 3D: their first derivatives [rad/s]
    accels: np.ndarray | None = None  # 3D: their second derivatives [rad/s²]

    @classmethod
    def rest(cls, dim: int = 2) -> "Kinematics":
        return cls(np.zeros(dim), np.zeros(dim), np.zeros(dim))

    @property
    def dim(self) -> int:
        return int(self.d.shape[0])

    @classmethod
    def of_snapshot(cls, snap: dict) -> "Kinematics":
        """The pose a snapshot's attributes record (``tank_offset``, ``tank_angle``, in 3D
        ``tank_angles``; :meth:`sloshsph.io.SnapshotWriter.write`)."""
        d = np.asarray(snap["tank_offset"], float)
        angles = np.asarray(snap["tank_angles"], float) if "tank_angles" in snap else None
        return cls(d, np.zeros_like(d), np.zeros_like(d), float(snap["tank_angle"]), angles=angles)

    def set_angles(self, angles, rates, accels) -> None:
        """3D: the roll, pitch and yaw [rad] and their two derivatives."""
        self.angles = np.asarray(angles, float)
        self.rates = np.asarray(rates, float)
        self.accels = np.asarray(accels, float)

    def rotation(self) -> np.ndarray:
        """R(θ), the (dim, dim) rotation from the tank frame to the laboratory's."""
        c, s = math.cos(self.theta), math.sin(self.theta)
        if self.dim == 2:
            return np.array([[c, -s], [s, c]])
        return euler_pose(*self._euler())[0]

    def angular_velocity(self) -> np.ndarray:
        """ω (3D, laboratory frame) [rad/s]."""
        return euler_pose(*self._euler())[1]

    def angular_acceleration(self) -> np.ndarray:
        """dω/dt (3D, laboratory frame) [rad/s²]."""
        return euler_pose(*self._euler())[2]

    def _euler(self):
        zero = np.zeros(3)
        if self.angles is None:
            return zero, zero, zero
        return self.angles, (zero if self.rates is None else self.rates), (zero if self.accels is None else self.accels)


def euler_pose(angles, rates, accels) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(R, ω, dω/dt) of the roll, pitch, yaw ``angles`` [rad] with their ``rates`` and
    ``accels``: R = Rz(ψ)·Ry(θ)·Rx(φ) and the angular velocity and acceleration of the module
    docstring, in the laboratory frame."""
    (phi, theta, psi), (dphi, dtheta, dpsi), (ddphi, ddtheta, ddpsi) = angles, rates, accels
    rzy, rx, (e_roll, e_pitch, ez) = _euler_factors(phi, theta, psi)
    w = dpsi * ez + dtheta * e_pitch + dphi * e_roll
    wdot = (ddpsi * ez + ddtheta * e_pitch + ddphi * e_roll + dtheta * np.cross(dpsi * ez, e_pitch)
            + dphi * np.cross(dpsi * ez + dtheta * e_pitch, e_roll))
    return rzy @ rx, w, wdot


def euler_axes(angles) -> tuple[np.ndarray, np.ndarray]:
    """(R, J) of the roll, pitch, yaw ``angles`` [rad]: the rotation R = Rz(ψ)·Ry(θ)·Rx(φ) and
    the (3, 3) matrix J whose columns are the axes the three angles turn about, in the
    laboratory frame, (Rz·Ry·x̂, Rz·ŷ, ẑ): ω = J·(φ', θ', ψ') (module docstring)."""
    rzy, rx, axes = _euler_factors(*angles)
    return rzy @ rx, np.column_stack(axes)


def _euler_factors(phi, theta, psi):
    """Rz·Ry, Rx and the three angles' axes (Rz·Ry·x̂, Rz·ŷ, ẑ) of :func:`euler_pose`."""
    rz = axis_rotation(2, math.cos(psi), math.sin(psi))
    ry = axis_rotation(1, math.cos(theta), math.sin(theta))
    rx = axis_rotation(0, math.cos(phi), math.sin(phi))
    rzy = rz @ ry
    return rzy, rx, (rzy[:, 0], rz[:, 1], np.array([0.0, 0.0, 1.0]))


def axis_rotation(axis: int, c: float, s: float) -> np.ndarray:
    """The rotation by the angle of cosine ``c`` and sine ``s`` about coordinate axis ``axis``
    (right-handed: Rodrigues' formula with ê a unit axis)."""
    r = np.eye(3)
    a, b = (axis + 1) % 3, (axis + 2) % 3
    r[a, a], r[a, b], r[b, a], r[b, b] = c, -s, s, c
    return r


def transform(points_tank: np.ndarray, k: Kinematics, pivot: np.ndarray) -> np.ndarray:
    """Tank-frame points (M, dim) → laboratory frame."""
    if k.dim == 3:
        return pivot + k.d + (points_tank - pivot) @ k.rotation().T
    c, s = math.cos(k.theta), math.sin(k.theta)
    rel = points_tank - pivot
    out = np.empty_like(points_tank, dtype=float)
    out[:, 0] = pivot[0] + k.d[0] + c * rel[:, 0] - s * rel[:, 1]
    out[:, 1] = pivot[1] + k.d[1] + s * rel[:, 0] + c * rel[:, 1]
    return out


def inverse_transform(points_lab: np.ndarray, k: Kinematics, pivot: np.ndarray) -> np.ndarray:
    """Laboratory-frame points (M, dim) → tank frame."""
    if k.dim == 3:
        return pivot + (points_lab - pivot - k.d) @ k.rotation()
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


@njit(cache=True, error_model="numpy", fastmath=True, parallel=True)
def place_rigid_3d(x, v, wall_acc, x_tank, v_slide, kind, move_fluid, pivot, d, dv, da, rot, omega, alpha):
    """The 3D :func:`place_rigid`: ``pivot``, ``d``, ``dv``, ``da``, ``omega`` (ω) and
    ``alpha`` (dω/dt) are (3,) arrays in the laboratory frame, ``rot`` the (3, 3) rotation R;
    x = P + d + R·(X − P), v = d' + ω × r (+ R·v_slide), a = d'' + α × r + ω × (ω × r)."""
    slide = v_slide.shape[0] > 0
    keep_acc = wall_acc.shape[0] > 0
    for i in prange(x.shape[0]):
        if kind[i] == FLUID and not move_fluid:
            continue
        rx = x_tank[i, 0] - pivot[0]
        ry = x_tank[i, 1] - pivot[1]
        rz = x_tank[i, 2] - pivot[2]
        lx = rot[0, 0] * rx + rot[0, 1] * ry + rot[0, 2] * rz  # rotated arm, lab frame
        ly = rot[1, 0] * rx + rot[1, 1] * ry + rot[1, 2] * rz
        lz = rot[2, 0] * rx + rot[2, 1] * ry + rot[2, 2] * rz
        x[i, 0] = pivot[0] + d[0] + lx
        x[i, 1] = pivot[1] + d[1] + ly
        x[i, 2] = pivot[2] + d[2] + lz
        wx = omega[1] * lz - omega[2] * ly  # ω × r
        wy = omega[2] * lx - omega[0] * lz
        wz = omega[0] * ly - omega[1] * lx
        ux = dv[0] + wx
        uy = dv[1] + wy
        uz = dv[2] + wz
        if slide:
            for a in range(3):
                turned = rot[a, 0] * v_slide[i, 0] + rot[a, 1] * v_slide[i, 1] + rot[a, 2] * v_slide[i, 2]
                if a == 0:
                    ux += turned
                elif a == 1:
                    uy += turned
                else:
                    uz += turned
        v[i, 0] = ux
        v[i, 1] = uy
        v[i, 2] = uz
        if keep_acc:
            wall_acc[i, 0] = da[0] + alpha[1] * lz - alpha[2] * ly + omega[1] * wz - omega[2] * wy
            wall_acc[i, 1] = da[1] + alpha[2] * lx - alpha[0] * lz + omega[2] * wx - omega[0] * wz
            wall_acc[i, 2] = da[2] + alpha[0] * ly - alpha[1] * lx + omega[0] * wy - omega[1] * wx
