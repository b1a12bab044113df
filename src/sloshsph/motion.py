"""Prescribed rigid motion of the tank (and everything fixed to it) and its registry.

A motion gives, at time t, the displacement d(t) of the tank-frame origin and the rotation
about a pivot, with their first and second derivatives, as a
:class:`~sloshsph.frames.Kinematics` (the transforms: :mod:`sloshsph.frames`).  Signs follow
SPHERIC benchmark 10: x right, y up, θ counter-clockwise (a positive roll lowers the left
wall); in 3D (z up) roll, pitch and yaw about x, y, z by the right-hand rule.  Case-file angles
and phases are in degrees, translations in metres.

Registry (``[motion] type``): ``none``, ``sinusoid``, ``roll``, ``six_dof``, ``table`` and
``piecewise`` (alias ``composite``: segments each continuing from the previous one's state, as
Bredmose et al. 2003's H10 stroke); ``structure`` is registered by :mod:`sloshsph.structure`.
The kinematics written out: the docs' "Design" page, "Motions".
"""

from __future__ import annotations

import math
from importlib import resources
from pathlib import Path

import numpy as np

from .errors import CaseError
from .frames import Kinematics


def smooth_ramp(t: float, duration: float) -> tuple[float, float, float]:
    """Ramp factor r(t) rising from 0 to 1 over ``duration`` with zero slope at both ends
    (r = (1 − cos(πt/T))/2), and its first two derivatives."""
    if duration <= 0.0 or t >= duration:
        return 1.0, 0.0, 0.0
    if t <= 0.0:
        return 0.0, 0.0, 0.0
    w = math.pi / duration
    return 0.5 * (1.0 - math.cos(w * t)), 0.5 * w * math.sin(w * t), 0.5 * w * w * math.cos(w * t)


def ramped_sine(t: float, amplitude: float, period: float, phase: float, ramp: float):
    """``A·r(t)·sin(ωt + φ)`` with the smooth ramp r, and its first two derivatives."""
    w = 2.0 * math.pi / period
    s, c = math.sin(w * t + phase), math.cos(w * t + phase)
    r, r1, r2 = smooth_ramp(t, ramp)
    f = amplitude * r * s
    f1 = amplitude * (r1 * s + r * w * c)
    f2 = amplitude * (r2 * s + 2.0 * r1 * w * c - r * w * w * s)
    return f, f1, f2


class Motion:
    """Base class: ``at(t)`` returns :class:`~sloshsph.frames.Kinematics` (the pivot belongs to
    the case: ``motion.pivot``, used by the engine).

    ``known_in_advance``: the whole motion can be evaluated before the run (every prescribed
    motion); the engine then sizes its neighbour grid once for the box the tank sweeps.  A
    motion that is only known as it happens (a tank moved by its water) says False, and the
    grid follows the tank, growing when the tank leaves it."""

    known_in_advance = True
    coupled = False  # its state is integrated with the particles, driven by the liquid's loads
    max_step = math.inf  # the longest time step the motion allows [s]

    dim = 2

    def at(self, t: float) -> Kinematics:
        return Kinematics.rest(self.dim)

    def sample(self, t: float) -> list[float]:
        """``x, y [m], theta [deg], vx, vy [m/s], omega [deg/s]`` at time t (motion.csv); in 3D
        ``x, y, z [m], roll, pitch, yaw [deg], vx, vy, vz [m/s], wx, wy, wz [deg/s]`` (ω in the
        laboratory frame)."""
        k = self.at(t)
        if k.dim == 3:
            angles = np.zeros(3) if k.angles is None else k.angles
            return [*(float(v) for v in k.d), *(math.degrees(v) for v in angles), *(float(v) for v in k.dv),
                    *(math.degrees(v) for v in k.angular_velocity())]
        return [float(k.d[0]), float(k.d[1]), math.degrees(k.theta), float(k.dv[0]), float(k.dv[1]),
                math.degrees(k.omega)]

    def state(self) -> dict[str, np.ndarray]:
        """The arrays of a motion's own state (a checkpoint keeps them); none when prescribed."""
        return {}

    def restore(self, arrays: dict[str, np.ndarray]) -> None:
        """Put a checkpoint's :meth:`state` back."""

    @property
    def moves(self) -> bool:
        return True


class NoMotion(Motion):
    def __init__(self, dim: int = 2):
        self.dim = dim

    @property
    def moves(self) -> bool:
        return False


AXES = {"x": 0, "y": 1, "z": 2}


class Sinusoid(Motion):
    """Sway (``direction = "x"``) or heave (``"y"``) — in 3D surge, sway or heave along x, y,
    z: ``A·r(t)·sin(2πt/T + φ)``."""

    def __init__(self, direction: str, amplitude: float, period: float, phase_deg: float, ramp: float,
                 dim: int = 2):
        self.axis = AXES[direction]
        if self.axis >= dim:
            raise CaseError(f'motion.direction: "{direction}" is not an axis of a {dim}D case')
        self.dim = dim
        self.amplitude, self.period = amplitude, period
        self.phase, self.ramp = math.radians(phase_deg), ramp

    def at(self, t: float) -> Kinematics:
        k = Kinematics.rest(self.dim)
        k.d[self.axis], k.dv[self.axis], k.da[self.axis] = ramped_sine(
            t, self.amplitude, self.period, self.phase, self.ramp)
        return k


class Roll(Motion):
    """Roll ``θ0·r(t)·sin(2πt/T + φ)`` about ``pivot`` (tank frame); in 3D about the
    coordinate axis ``axis`` (0 roll about x, 1 pitch about y, 2 yaw about z)."""

    def __init__(self, amplitude_deg: float, period: float, phase_deg: float, ramp: float, dim: int = 2,
                 axis: int = 2):
        self.amplitude = math.radians(amplitude_deg)
        self.period, self.phase, self.ramp = period, math.radians(phase_deg), ramp
        self.dim, self.axis = dim, axis

    def at(self, t: float) -> Kinematics:
        k = Kinematics.rest(self.dim)
        f = ramped_sine(t, self.amplitude, self.period, self.phase, self.ramp)
        if self.dim == 3:
            values = np.zeros((3, 3))
            values[:, self.axis] = f
            k.set_angles(*values)
        else:
            k.theta, k.omega, k.alpha = f
        return k


class Table(Motion):
    """Motion from a time series (columns t, and any of x, y [m], theta [deg]), interpolated
    by cubic splines (C², so velocities and accelerations are continuous and consistent with
    the positions).  Outside the table's time span the last state is held."""

    def __init__(self, times: np.ndarray, columns: dict[str, np.ndarray], dim: int = 2):
        from scipy.interpolate import CubicSpline

        self.dim = dim
        angles = [name for name in ("roll", "pitch", "yaw") if name in columns]
        if dim == 2 and (angles or "z" in columns):
            raise CaseError("motion.columns: z, roll, pitch and yaw are columns of a 3D case's table; use theta in 2D")
        if dim == 3 and "theta" in columns:
            raise CaseError("motion.columns: in 3D name the angle columns roll, pitch, yaw (about x, y, z)")
        self.t0, self.t1 = float(times[0]), float(times[-1])
        self.splines = {name: CubicSpline(times, values, bc_type="natural")
                        for name, values in columns.items()}

    def _eval(self, name: str, t: float) -> tuple[float, float, float]:
        spline = self.splines.get(name)
        if spline is None:
            return 0.0, 0.0, 0.0
        if t >= self.t1:
            return float(spline(self.t1)), 0.0, 0.0
        tt = max(t, self.t0)
        return float(spline(tt)), float(spline(tt, 1)), float(spline(tt, 2))

    def at(self, t: float) -> Kinematics:
        k = Kinematics.rest(self.dim)
        k.d[0], k.dv[0], k.da[0] = self._eval("x", t)
        k.d[1], k.dv[1], k.da[1] = self._eval("y", t)
        if self.dim == 3:
            k.d[2], k.dv[2], k.da[2] = self._eval("z", t)
            k.set_angles(*np.radians(np.array([self._eval(name, t) for name in ("roll", "pitch", "yaw")]).T))
            return k
        th = self._eval("theta", t)
        k.theta, k.omega, k.alpha = (math.radians(v) for v in th)
        return k


class CriticallyDamped(Motion):
    """Approach to a target displacement as a critically damped oscillator,
    x'' + 2λx' + λ²(x − X) = 0, from the state (x0, v0) it starts with:
    x(τ) = X + (x0 − X + (v0 + λ(x0 − X))τ)·e^(−λτ) — position and velocity continuous."""

    def __init__(self, direction: str, target: float, rate: float, dim: int = 2):
        self.axis = AXES[direction]
        if self.axis >= dim:
            raise CaseError(f'motion.segments: direction "{direction}" is not an axis of a {dim}D case')
        self.dim = dim
        self.target, self.rate = target, rate
        self.x0 = self.v0 = 0.0

    def start_from(self, x0: float, v0: float) -> None:
        self.x0, self.v0 = x0, v0

    def at(self, tau: float) -> Kinematics:
        lam, big_x = self.rate, self.target
        a = self.x0 - big_x
        b = self.v0 + lam * a
        e = math.exp(-lam * tau)
        k = Kinematics.rest(self.dim)
        k.d[self.axis] = big_x + (a + b * tau) * e
        k.dv[self.axis] = (b - lam * (a + b * tau)) * e
        k.da[self.axis] = (-2.0 * lam * b + lam * lam * (a + b * tau)) * e
        return k


class Piecewise(Motion):
    """Segments ``(until, motion)`` in time order.  Periodic segments use the global time
    (their ramp starts at t = 0); a critically damped segment runs on the time since its
    start and starts from the displacement and velocity the previous segment reached."""

    def __init__(self, segments: list[tuple[float, Motion]]):
        self.segments: list[tuple[float, float, Motion]] = []
        self.dim = segments[0][1].dim if segments else 2
        start = 0.0
        for until, motion in segments:
            if isinstance(motion, CriticallyDamped) and self.segments:
                k = self._eval(self.segments[-1], start)
                motion.start_from(float(k.d[motion.axis]), float(k.dv[motion.axis]))
            self.segments.append((start, until, motion))
            start = until

    @staticmethod
    def _eval(segment, t: float) -> Kinematics:
        start, _, motion = segment
        return motion.at(t - start if isinstance(motion, CriticallyDamped) else t)

    def at(self, t: float) -> Kinematics:
        for segment in self.segments:
            if t < segment[1]:
                return self._eval(segment, t)
        return self._eval(self.segments[-1], t)  # the last segment goes on


DOFS = {"surge": 0, "sway": 1, "heave": 2, "roll": 3, "pitch": 4, "yaw": 5}


class SixDof(Motion):
    """3D: a sum of sinusoids ``A·r(t)·sin(2πt/T + φ)``, each on one of the six degrees of
    freedom (surge, sway, heave [m]; roll, pitch, yaw [deg]), the angles composed as
    R = Rz(yaw)·Ry(pitch)·Rx(roll) (:mod:`sloshsph.frames`)."""

    def __init__(self, components: list[tuple[int, float, float, float, float]]):
        self.components = components  # (dof, amplitude [m or rad], period, phase [rad], ramp)
        self.dim = 3

    def at(self, t: float) -> Kinematics:
        k = Kinematics.rest(3)
        values = np.zeros((3, 6))
        for dof, amplitude, period, phase, ramp in self.components:
            values[:, dof] += ramped_sine(t, amplitude, period, phase, ramp)
        k.d[:], k.dv[:], k.da[:] = values[:, :3]
        k.set_angles(*values[:, 3:])
        return k


def _six_dof(cfg, source_dir: str, gravity=None) -> SixDof:
    if _dim(gravity) != 3:
        raise CaseError('motion.type: "six_dof" moves a 3D tank; a 2D tank has sinusoid and roll')
    if not cfg.components:
        raise CaseError("motion.components: a six_dof motion needs at least one component")
    parts = []
    for c in cfg.components:
        dof = DOFS[c.dof]
        amplitude = math.radians(c.amplitude) if dof >= 3 else c.amplitude
        parts.append((dof, amplitude, c.period, math.radians(c.phase), c.ramp))
    return SixDof(parts)


def build_motion(case) -> Motion:
    """The case's motion object (resolved once at set-up); a bad table file or segment list
    is a :class:`~sloshsph.errors.CaseError`.  ``case``: a resolved case
    (:class:`sloshsph.setup.Case`).  Registry entries are called with the motion section, the
    case file's folder and the gravity vector (gx, gy) [m/s²]."""
    return MOTIONS[case.motion.type](case.motion, case.case.source_dir, case.derived.gravity)


def read_table(file: str, source_dir: str, names: list[str], delimiter, skip_rows: int,
               key: str) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """(times, {column: values}) of a table file (CSV or whitespace; ``#`` lines skipped), looked
    up beside the case file, then among the packaged motion records; every problem a
    :class:`~sloshsph.errors.CaseError` naming ``key``."""
    path = Path(file)
    if not path.is_absolute() and source_dir:
        path = Path(source_dir) / path
    if not path.is_file():
        packaged = resources.files("sloshsph") / "data" / "motion" / file
        if packaged.is_file():
            path = Path(str(packaged))
        else:
            raise CaseError(f"{key}: {file!r} not found")
    lines = [line for line in path.read_text(encoding="utf-8", errors="replace").splitlines()
             if line.strip() and not line.lstrip().startswith("#")][skip_rows:]
    try:
        data = np.loadtxt(lines, delimiter=delimiter, ndmin=2)
    except ValueError as err:
        raise CaseError(f"{key}: cannot read {path.name} as numbers: {err}") from None
    if data.shape[0] < 2:
        raise CaseError(f"{key}: {path.name} has {data.shape[0]} row(s) of numbers; a table needs two or more")
    if not np.all(np.isfinite(data)):
        raise CaseError(f"{key}: {path.name} holds values that are not finite numbers")
    if data.shape[1] < len(names):
        raise CaseError(f"{key.rsplit('.', 1)[0]}.columns: {len(names)} names but {path.name} has "
                        f"{data.shape[1]} columns")
    columns = {name: data[:, k] for k, name in enumerate(names) if name not in ("t", "skip")}
    times = data[:, names.index("t")]
    if np.any(np.diff(times) <= 0):
        raise CaseError(f"{key}: the time column of {path.name} must increase strictly")
    return times, columns


def _dim(gravity) -> int:
    """The case's dimension, read from its gravity vector (2 or 3 components)."""
    return 2 if gravity is None else len(gravity)


def _table(cfg, source_dir: str, gravity=None) -> Table:
    return Table(*read_table(cfg.file, source_dir, cfg.columns, cfg.delimiter, cfg.skip_rows, "motion.file"),
                 dim=_dim(gravity))


ROTATIONS = {"roll": 0, "pitch": 1, "yaw": 2}  # 3D: the axis each rotation turns about


def _rotation(kind: str, amplitude, period, phase, ramp, dim: int, key: str) -> Roll:
    """A sinusoidal rotation: in 2D only ``roll`` (about z); in 3D roll, pitch or yaw."""
    if dim == 2:
        if kind != "roll":
            raise CaseError(f'{key}: "{kind}" is a 3D rotation; a 2D tank rolls ("roll", about z)')
        return Roll(amplitude, period, phase, ramp)
    return Roll(amplitude, period, phase, ramp, dim=3, axis=ROTATIONS[kind])


def _segment(seg, index, dim: int = 2) -> Motion:
    if seg.type == "sinusoid":
        return Sinusoid(seg.direction, seg.amplitude, seg.period, seg.phase, seg.ramp, dim)
    if seg.type in ROTATIONS:
        return _rotation(seg.type, seg.amplitude, seg.period, seg.phase, seg.ramp, dim,
                         f"motion.segments.{index}.type")
    if seg.type == "critically_damped":
        return CriticallyDamped(seg.direction, seg.target, seg.rate, dim)
    raise CaseError(f"motion.segments.{index}.type: unknown segment type {seg.type!r}")


def _piecewise(cfg, source_dir: str, gravity=None) -> Piecewise:
    if not cfg.segments:
        raise CaseError("motion.segments: a piecewise motion needs at least one segment")
    parts = []
    last = 0.0
    for index, seg in enumerate(cfg.segments):
        if seg.until <= last:
            raise CaseError(f"motion.segments.{index}.until: segments must end in increasing time order")
        last = seg.until
        parts.append((seg.until, _segment(seg, index, _dim(gravity))))
    return Piecewise(parts)


MOTIONS = {
    "none": lambda cfg, source_dir, gravity: NoMotion(_dim(gravity)),
    "sinusoid": lambda cfg, source_dir, gravity: Sinusoid(cfg.direction, cfg.amplitude, cfg.period, cfg.phase,
                                                          cfg.ramp, _dim(gravity)),
    "roll": lambda cfg, source_dir, gravity: _rotation("roll", cfg.amplitude, cfg.period, cfg.phase, cfg.ramp,
                                                       _dim(gravity), "motion.type"),
    "pitch": lambda cfg, source_dir, gravity: _rotation("pitch", cfg.amplitude, cfg.period, cfg.phase, cfg.ramp,
                                                        _dim(gravity), "motion.type"),
    "yaw": lambda cfg, source_dir, gravity: _rotation("yaw", cfg.amplitude, cfg.period, cfg.phase, cfg.ramp,
                                                      _dim(gravity), "motion.type"),
    "table": _table,
    "six_dof": _six_dof,
    "piecewise": _piecewise,
    "composite": _piecewise,
}
