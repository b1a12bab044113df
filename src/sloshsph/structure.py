"""A tank moved by its water: the rigid tank on a structure whose motion the liquid's loads
drive (``[motion] type = "structure"``), for tuned liquid dampers, anti-roll tanks and tanks on
suspensions.

Each DOF q (2D: sway x, heave y, roll θ about ``motion.pivot``; 3D: the six of ``six_dof``)
obeys ``M·q'' = − k·(q − b) − c·(q' − b') − f·sgn(q' − b') + L(t) + W·Q + G``: spring, damper,
dry friction, base motion b, load law L, the liquid's force or moment Q times the tank's depth
W (2D), and gravity G (the structure's static moment and moving masses for roll).  The roll
equation with a moving mass is SPHERIC benchmark 9's model (Bulian et al. 2010); the sway
equation the TLD's mass–spring–damper (Marsh et al. 2007).  With two or three rotations in 3D
the tank turns as one rigid body: Euler's equations projected on the free Euler angles
(Lagrange's equations; Goldstein, Classical Mechanics, ch. 4–5).  The state (q, q') is
integrated in the particles' own sub-steps (:mod:`sloshsph.integrators`), and
:meth:`Structure.respond` gives q'' from the loads of each rate evaluation.  Every term, unit
and sign: the docs' "Structures and TLDs" page, "The equations of motion".
"""

from __future__ import annotations

import math
from typing import Literal, Union

import numpy as np
from numba import njit
from pydantic import Field

from .errors import CaseError
from .frames import Kinematics, euler_axes, euler_pose
from .motion import MOTIONS, Motion, ramped_sine, read_table
from .options import Section
from .state import FLUID

DOFS = ("sway", "heave", "roll")  # 2D: q = (x, y, θ)
DOFS_3D = ("surge", "sway", "heave", "roll", "pitch", "yaw")  # 3D: q = (x, y, z, φ, θ, ψ)
ZERO = (0.0, 0.0, 0.0)


# --------------------------------------------------------------------------------------------
# options ([motion.structure])
# --------------------------------------------------------------------------------------------
class LawOptions(Section):
    """A law in time: none, a sinusoid A·r(t)·sin(2πt/T + φ) (r the smooth ramp of
    :func:`sloshsph.motion.smooth_ramp`), or a table (columns ``t`` and ``value``, cubic
    spline, the last value held after the table ends)."""

    type: Literal["none", "sinusoid", "table"] = Field("none", description='"none", "sinusoid" or "table"')
    amplitude: float = Field(0.0, description="sinusoid: amplitude (force [N], moment [N·m], base or moving "
                             "mass position [m], base roll [deg])")
    period: float = Field(1.0, gt=0, description="sinusoid: period [s]")
    phase: float = Field(0.0, description="sinusoid: phase φ [deg]")
    ramp: float = Field(0.0, ge=0, description="sinusoid: smooth ramp-in time [s]")
    file: str = Field("", description="table: CSV/whitespace file (relative to the case file)")
    columns: list[str] = Field(["t", "value"], description='table: column names in file order, "t", "value", "skip"')
    delimiter: Union[str, None] = Field(",", description='table: column separator ("": whitespace)')
    skip_rows: int = Field(0, ge=0, description="table: header rows to skip")


class DofOptions(Section):
    """One degree of freedom of the structure (module docstring for the equation)."""

    mass: float = Field(0.0, ge=0, description="sway/heave: mass moving with the tank [kg]")
    inertia: float = Field(0.0, ge=0, description="roll: moment of inertia about the pivot, I0 [kg·m²]")
    stiffness: float = Field(0.0, ge=0, description="spring [N/m] or torsional spring [N·m/rad]")
    damping: float = Field(0.0, ge=0, description="linear damping [N·s/m] or [N·m·s/rad]")
    friction: float = Field(0.0, ge=0, description="dry (Coulomb) friction force [N] or moment [N·m]")
    static_moment: float = Field(0.0, description="roll: static moment S_G of the structure's weight about the "
                                 "pivot [kg·m] (negative: centre of gravity below the pivot, a pendulum)")
    initial: float = Field(0.0, description="initial displacement [m] or angle [deg]")
    initial_velocity: float = Field(0.0, description="initial velocity [m/s] or [deg/s]")
    release: float = Field(0.0, ge=0, description="held until this time [s] (turned to `initial` over "
                           "`approach`, then held), then let go from rest; 0: free from the start")
    approach: float = Field(0.0, ge=0, description="time over which a held DOF is turned from 0 to `initial` at "
                            "a constant rate [s]")
    load: LawOptions = Field(default_factory=LawOptions, description="external force [N] or moment [N·m] law")
    base: LawOptions = Field(default_factory=LawOptions, description="base motion [m] or [deg] the spring and "
                             "damper are attached to (ground motion)")


class MovingMassOptions(Section):
    """A mass sliding on a rail through the pivot: along the tank's x axis in 2D (roll) and in 3D
    for pitch or yaw, along y for a 3D roll."""

    mass: float = Field(..., gt=0, description="mass [kg]")
    position: LawOptions = Field(default_factory=LawOptions, description="ξ(t) along the rail from the pivot [m]")


class StructureOptions(Section):
    """[motion.structure]: the structure the tank sits on (:mod:`sloshsph.structure`)."""

    width: float = Field(1.0, gt=0, description="2D: the tank's depth normal to the plane [m]: the 2D loads per "
                         "metre are multiplied by it")
    surge: Union[DofOptions, None] = Field(None, description="3D: the surge DOF x (absent: held at 0)")
    sway: Union[DofOptions, None] = Field(None, description="the sway DOF x (3D: y) (absent: held at 0)")
    heave: Union[DofOptions, None] = Field(None, description="the heave DOF y (3D: z) (absent: held at 0)")
    roll: Union[DofOptions, None] = Field(None, description="the roll DOF θ about motion.pivot (3D: about x) "
                                          "(absent: held at 0)")
    pitch: Union[DofOptions, None] = Field(None, description="3D: the pitch DOF about y through motion.pivot "
                                           "(absent: held at 0)")
    yaw: Union[DofOptions, None] = Field(None, description="3D: the yaw DOF about z through motion.pivot "
                                         "(absent: held at 0)")
    moving_mass: list[MovingMassOptions] = Field(default_factory=list, description="masses on a rail (roll; 3D: "
                                                 "the one rotation)")
    held_inertia: float = Field(0.0, ge=0, description="3D with two rotations: the moment of inertia about the "
                                "pivot of the third, held axis [kg·m²] (it enters the other two's equations "
                                "once the tank has turned)")


# --------------------------------------------------------------------------------------------
# laws in time
# --------------------------------------------------------------------------------------------
class Law:
    """f(t), f'(t), f''(t) of a :class:`LawOptions` (``scale``: unit factor, e.g. deg → rad)."""

    def __init__(self, cfg: LawOptions, source_dir: str, key: str, scale: float = 1.0):
        self.type = cfg.type
        self.scale = scale
        self.cfg = cfg
        if cfg.type == "table":
            if not cfg.file:
                raise CaseError(f"{key}.file: a table law needs a file")
            if "t" not in cfg.columns or "value" not in cfg.columns:
                raise CaseError(f'{key}.columns: must name "t" and "value"')
            times, columns = read_table(cfg.file, source_dir, cfg.columns, cfg.delimiter, cfg.skip_rows, f"{key}.file")
            from scipy.interpolate import CubicSpline

            self.t1 = float(times[-1])
            self.t0 = float(times[0])
            self.spline = CubicSpline(times, columns["value"], bc_type="natural")

    def at(self, t: float) -> tuple[float, float, float]:
        if self.type == "none":
            return ZERO
        c = self.cfg
        if self.type == "sinusoid":
            f, f1, f2 = ramped_sine(t, c.amplitude, c.period, math.radians(c.phase), c.ramp)
        elif t >= self.t1:
            f, f1, f2 = float(self.spline(self.t1)), 0.0, 0.0
        else:
            tt = max(t, self.t0)
            f, f1, f2 = float(self.spline(tt)), float(self.spline(tt, 1)), float(self.spline(tt, 2))
        return f * self.scale, f1 * self.scale, f2 * self.scale

    @property
    def active(self) -> bool:
        return self.type != "none"


class Dof:
    """One DOF's constants (SI: angles in rad) and laws."""

    def __init__(self, axis: int, cfg: DofOptions, source_dir: str, key: str, rotational: bool):
        self.axis = axis
        self.rotational = rotational
        name = key.rsplit(".", 1)[-1]
        scale = math.radians(1.0) if rotational else 1.0
        if rotational:
            if cfg.mass:
                raise CaseError(f"{key}.mass: {name} has an inertia (kg·m²), not a mass; use {key}.inertia")
            if cfg.inertia <= 0.0:
                raise CaseError(f"{key}.inertia: the {name} DOF needs a moment of inertia > 0 [kg·m²]")
            if name == "yaw" and cfg.static_moment:
                raise CaseError(f"{key}.static_moment: the weight has no moment about the vertical axis; "
                                "yaw has none")
            self.mass = cfg.inertia
        else:
            if cfg.inertia:
                raise CaseError(f"{key}.inertia: sway and heave have a mass (kg); use {key}.mass")
            if cfg.static_moment:
                raise CaseError(f"{key}.static_moment: only a rotation (roll, pitch) has a static moment")
            if cfg.mass <= 0.0:
                raise CaseError(f"{key}.mass: the DOF needs a mass > 0 [kg]")
            self.mass = cfg.mass
        if cfg.approach > cfg.release:
            raise CaseError(f"{key}.approach: {cfg.approach:g} s is longer than the hold ({key}.release = "
                            f"{cfg.release:g} s)")
        if cfg.release > 0.0 and cfg.initial_velocity:
            raise CaseError(f"{key}.initial_velocity: a held DOF is released from rest; drop it or the release")
        self.k, self.c, self.f = cfg.stiffness, cfg.damping, cfg.friction
        self.s_g = cfg.static_moment
        self.initial, self.initial_velocity = cfg.initial * scale, cfg.initial_velocity * scale
        self.release, self.approach = cfg.release, cfg.approach
        self.load = Law(cfg.load, source_dir, f"{key}.load")
        self.base = Law(cfg.base, source_dir, f"{key}.base", scale)

    def held(self, t: float) -> tuple[float, float] | None:
        """(q, q') of the hold at time t, or None once released."""
        if t >= self.release:
            return None
        if self.approach > 0.0 and t < self.approach:
            rate = self.initial / self.approach
            return rate * t, rate
        return self.initial, 0.0

    def force(self, t: float, q, qd, coupling: float) -> float:
        """The DOF's own terms at (t, q, q') — spring and damper to the base, the ``load`` law,
        friction — and the ``coupling`` force or moment given."""
        a = self.axis
        b, b1, _ = self.base.at(t)
        rel = float(qd[a]) - b1
        force = -self.k * (float(q[a]) - b) - self.c * rel + self.load.at(t)[0] + coupling
        if self.f and rel != 0.0:
            force -= math.copysign(self.f, rel)
        return force

    def natural_frequency(self, g: float) -> float:
        """The DOF's own (empty) natural frequency [rad/s], stiffness and gravity moment."""
        k = self.k + (max(-self.s_g, 0.0) * g if self.rotational else 0.0)
        return math.sqrt(k / self.mass)


class Structure(Motion):
    """The coupled motion (module docstring): its state ``q``, ``qd`` (3,; 3D: 6,) and the
    last ``qdd``, updated in place by the integrator (``dofs`` of the engine) and by
    :meth:`respond`."""

    known_in_advance = False
    coupled = True

    def __init__(self, cfg: StructureOptions, source_dir: str, g: float, dim: int = 2):
        self.dim = dim
        self.width = cfg.width
        self.g = g
        names = DOFS if dim == 2 else DOFS_3D
        self.vertical = 1 if dim == 2 else 2  # the heave DOF's index: the one that carries the weight
        first_rotation = 2 if dim == 2 else 3
        if dim == 2:
            for name in ("surge", "pitch", "yaw"):
                if getattr(cfg, name) is not None:
                    raise CaseError(f"motion.structure.{name}: a 2D structure has sway (x), heave (y) and roll; "
                                    f"{name} is a 3D DOF")
        else:
            if cfg.width != 1.0:
                raise CaseError("motion.structure.width: a 3D tank's loads are its own (N, N·m); width is the "
                                "depth of a 2D tank, drop it")
            turning = [name for name in DOFS_3D[3:] if getattr(cfg, name) is not None]
            if len(turning) == 2 and cfg.held_inertia <= 0.0:
                held = next(name for name in DOFS_3D[3:] if name not in turning)
                raise CaseError(f"motion.structure.held_inertia: a structure turning about {turning[0]} and "
                                f"{turning[1]} needs its moment of inertia about the {held} axis (> 0 kg·m²): "
                                "it enters their equations once the tank has turned")
            if len(turning) != 2 and cfg.held_inertia:
                raise CaseError("motion.structure.held_inertia: only a structure turning about two axes holds "
                                f"a third (it turns about {len(turning)}); drop it")
            shared = [(name, getattr(cfg, name).static_moment) for name in turning if name != "yaw"]
            if len(turning) > 1 and len(shared) == 2 and shared[0][1] != shared[1][1]:
                (first, s_first), (second, s_second) = shared
                raise CaseError(f"motion.structure.{second}.static_moment: a structure turning about two axes has "
                                f"one centre of gravity; give {second} the static moment of {first} "
                                f"({s_first:g} kg·m, not {s_second:g})")
        self.dofs: list[Dof] = []
        for axis, name in enumerate(names):
            options = getattr(cfg, name)
            if options is not None:
                self.dofs.append(Dof(axis, options, source_dir, f"motion.structure.{name}", axis >= first_rotation))
        if not self.dofs:
            listed = ", ".join(f"[motion.structure.{name}]" for name in names)
            raise CaseError(f"motion.structure: a structure needs at least one DOF ({listed})")
        self.masses = []
        rotations = [dof for dof in self.dofs if dof.rotational]
        # a moving mass's weight moment is −rail·m·g·ξ·cos θ (docstring): 2D and 3D roll 1,
        # pitch −1, yaw 0 (a rail in the horizontal plane)
        self.rail = 1.0 if dim == 2 or len(rotations) != 1 else {3: 1.0, 4: -1.0, 5: 0.0}[rotations[0].axis]
        for k, mass in enumerate(cfg.moving_mass):
            if dim == 2 and cfg.roll is None:
                raise CaseError(f"motion.structure.moving_mass.{k}: moving masses act on the roll DOF; give "
                                "[motion.structure.roll]")
            if dim == 3 and len(rotations) != 1:
                raise CaseError(f"motion.structure.moving_mass.{k}: moving masses ride on a structure with one "
                                f"rotation (roll: a rail along y; pitch or yaw: along x); it has {len(rotations)}")
            if mass.position.type == "none":
                raise CaseError(f"motion.structure.moving_mass.{k}.position: give the mass's position law")
            self.masses.append((mass.mass, Law(mass.position, source_dir, f"motion.structure.moving_mass.{k}.position")))
        self.liquid_weight = 0.0  # m_liquid·g [N], set by the engine from its particles
        self.rigid = dim == 3 and len(rotations) > 1  # turning about two or three axes (docstring)
        if self.rigid:
            inertia = np.full(3, cfg.held_inertia)
            for dof in rotations:
                inertia[dof.axis - 3] = dof.mass
            self.inertia = inertia  # I_b: principal moments along the tank's x, y, z [kg·m²]
            self.s_g = rotations[0].s_g  # S_G, shared (checked above; yaw, always last, has none)
        self.q = np.zeros(len(names))
        self.qd = np.zeros(len(names))
        self.qdd = np.zeros(len(names))
        for dof in self.dofs:
            self.q[dof.axis], self.qd[dof.axis] = dof.initial, dof.initial_velocity
        self.constrain(0.0)  # a DOF held at the start: its hold instead
        omega = max(dof.natural_frequency(g) for dof in self.dofs)
        # the scheme's own limit where no fluid sets a step (an empty tank): 200 steps a period
        self.max_step = 2.0 * math.pi / omega / 200.0 if omega > 0.0 else math.inf

    # -- the motion's interface ---------------------------------------------------------
    def constrain(self, t: float) -> None:
        """Set the DOFs held at time ``t`` to their hold (the integrators call it after each
        step, so that a held DOF's velocity is the hold's and a release starts from rest)."""
        for dof in self.dofs:
            hold = dof.held(t)
            if hold is not None:
                self.q[dof.axis], self.qd[dof.axis] = hold
                self.qdd[dof.axis] = 0.0

    def at(self, t: float) -> Kinematics:
        """The pose of the state now (held DOFs first set to their hold at ``t``)."""
        self.constrain(t)
        q, qd, qdd = self.q, self.qd, self.qdd
        if self.dim == 3:
            k = Kinematics(q[:3].copy(), qd[:3].copy(), qdd[:3].copy())
            k.set_angles(q[3:].copy(), qd[3:].copy(), qdd[3:].copy())
            return k
        k = Kinematics.rest()
        k.d[0], k.d[1], k.dv[0], k.dv[1], k.da[0], k.da[1] = q[0], q[1], qd[0], qd[1], qdd[0], qdd[1]
        k.theta, k.omega, k.alpha = float(q[2]), float(qd[2]), float(qdd[2])
        return k

    def respond(self, t: float, load) -> None:
        """q'' at time ``t`` of the current state under the liquid's ``load`` (Fx, Fy [N/m],
        Mz [N·m/m] in 2D; Fx, Fy, Fz [N], Mx, My, Mz [N·m] in 3D), into ``qdd``."""
        self.accelerations(t, self.q, self.qd, load, self.qdd)
        for dof in self.dofs:
            if dof.release > t:
                self.qdd[dof.axis] = 0.0

    def accelerations(self, t: float, q, qd, load, out=None) -> np.ndarray:
        """q'' (3,; 3D: 6,) of the structure's equations (module docstring) at (t, q, q') under
        the liquid's ``load`` (its components in the order of q); the DOFs not given stay at
        rest."""
        if out is None:
            out = np.zeros(self.q.shape[0])
        for dof in self.dofs:
            a = dof.axis
            if self.rigid and dof.rotational:
                continue  # solved together below
            force = dof.force(t, q, qd, self.width * load[a])
            mass = dof.mass
            if a == self.vertical:
                force += self.liquid_weight
            elif dof.rotational:
                theta, omega = float(q[a]), float(qd[a])
                force += self.g * dof.s_g * math.sin(theta)
                if self.masses:
                    c = math.cos(theta)
                    for m, law in self.masses:
                        xi, xi1, _ = law.at(t)
                        mass += m * xi * xi
                        force -= self.rail * m * self.g * xi * c + 2.0 * m * xi * xi1 * omega
            out[a] = force / mass
        if self.rigid:
            self._turn(t, q, qd, load, out)
        return out

    def _turn(self, t: float, q, qd, load, out) -> None:
        """q'' of the rotations of a rigid structure turning about two or three axes (the
        module docstring's Lagrange equations), into ``out[3:]``; a held angle's stays 0."""
        angles, rates = np.asarray(q[3:6], float), np.asarray(qd[3:6], float)
        rot, axes = euler_axes(angles)
        _, w, wdot_rates = euler_pose(angles, rates, np.zeros(3))  # ω and J'·q'
        inertia = rot @ np.diag(self.inertia) @ rot.T
        free = [dof for dof in self.dofs if dof.rotational and dof.release <= t]
        out[3:6] = 0.0
        if not free:
            return
        j = axes[:, [dof.axis - 3 for dof in free]]
        moment = np.asarray(load[3:6], float)
        phi, theta = float(angles[0]), float(angles[1])
        weight = self.g * self.s_g * np.array([math.cos(theta) * math.sin(phi), math.sin(theta) * math.cos(phi), 0.0])
        own = np.array([dof.force(t, q, qd, weight[dof.axis - 3]) for dof in free])
        rhs = j.T @ (moment - inertia @ wdot_rates - np.cross(w, inertia @ w)) + own
        qdd = np.linalg.solve(j.T @ inertia @ j, rhs)
        for dof, value in zip(free, qdd):
            out[dof.axis] = value

    def sample(self, t: float) -> list[float]:
        """``x, y [m], theta [deg], vx, vy [m/s], omega [deg/s]`` of the state now (motion.csv;
        3D: the columns of :meth:`Motion.sample`)."""
        if self.dim == 3:
            return super().sample(t)
        q, qd = self.q, self.qd
        return [float(q[0]), float(q[1]), math.degrees(q[2]), float(qd[0]), float(qd[1]), math.degrees(qd[2])]

    def free_decay(self) -> bool:
        """No external law, base motion or moving mass: the response is a free decay."""
        return not self.masses and not any(d.load.active or d.base.active for d in self.dofs)

    def state(self) -> dict[str, np.ndarray]:
        return {"q": self.q, "qd": self.qd, "qdd": self.qdd}

    def restore(self, arrays: dict[str, np.ndarray]) -> None:
        for name, a in self.state().items():
            a[:] = arrays[name]


def _build(cfg, source_dir: str, gravity) -> Structure:
    if len(gravity) == 3:
        if gravity[0] != 0.0 or gravity[1] != 0.0:
            raise CaseError("fluid.gravity: a structure's equations take gravity along -z; give its magnitude")
        return Structure(cfg.structure, source_dir, -gravity[2], dim=3)
    if gravity[0] != 0.0:
        raise CaseError("fluid.gravity: a structure's equations take gravity along -y; give its magnitude")
    return Structure(cfg.structure, source_dir, -gravity[1])


@njit(cache=True, error_model="numpy")
def body_totals(x, load, kind, body, bodies, px, py):
    """Per body (0 the tank, k + 1 baffle k): force Fx, Fy [N/m] and moment Mz about (px, py)
    [N·m/m] of the per-wall-particle forces ``load``, shape (bodies, 3), summed in particle order
    (the same sums at every run).  The structure's load is the sum of the rows; forces.csv
    reports them one by one."""
    out = np.zeros((bodies, 3))
    for i in range(x.shape[0]):
        if kind[i] == FLUID:
            continue
        b = body[i]
        out[b, 0] += load[i, 0]
        out[b, 1] += load[i, 1]
        out[b, 2] += (x[i, 0] - px) * load[i, 1] - (x[i, 1] - py) * load[i, 0]
    return out


@njit(cache=True, error_model="numpy")
def body_totals_3d(x, load, kind, body, bodies, pivot):
    """The 3D :func:`body_totals`: per body the force (Fx, Fy, Fz) [N] and the moment
    (Mx, My, Mz) = Σ (x_i − P) × F_i [N·m] about ``pivot`` (3,), shape (bodies, 6), summed in
    particle order (the same sums at every run: a NumPy reduction's rounding follows the
    arrays' alignment)."""
    out = np.zeros((bodies, 6))
    for i in range(x.shape[0]):
        if kind[i] == FLUID:
            continue
        b = body[i]
        rx, ry, rz = x[i, 0] - pivot[0], x[i, 1] - pivot[1], x[i, 2] - pivot[2]
        fx, fy, fz = load[i, 0], load[i, 1], load[i, 2]
        out[b, 0] += fx
        out[b, 1] += fy
        out[b, 2] += fz
        out[b, 3] += ry * fz - rz * fy
        out[b, 4] += rz * fx - rx * fz
        out[b, 5] += rx * fy - ry * fx
    return out


MOTIONS["structure"] = _build
