"""Virtual instruments sampled during a run.

* ``pressure`` — a wall transducer.  The sampling point is the transducer position moved a
  distance ``offset`` (default one smoothing length h) from the nearest wall into the fluid,
  along the wall's inward normal: the fluid particles keep a gap of about one spacing from a
  particle wall, so a point on the wall itself sees a truncated kernel.  The pressure there
  is the Shepard-normalised SPH interpolation over fluid particles
  ``p(x) = Σ_j p_j V_j W(x − x_j, h_j) / Σ_j V_j W(x − x_j, h_j)`` (e.g. Crespo et al. 2015,
  DualSPHysics), reported as 0 when the kernel sum ``Σ_j V_j W`` is below 0.1 (dry sensor).
* ``front`` — x of the leading fluid particle (largest tank-frame x) [m].
* ``elevation`` — free-surface height at tank-frame ``x`` (3D: ``x``, ``y``) [m], in the tank
  frame's z: going up the tank-frame vertical from one smoothing length above the floor under
  the gauge (a chamfer, a curved shell, a baffle or an obstacle below it), the first point
  where the fluid colour function ``Σ_j V_j W`` falls below 0.5 (spray and jets above it are
  not counted, as a resistive wave gauge would not count them); the floor's height when dry.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .config import PRESSURE_PROBES
from .frames import tank_frame_point
from .kernels import kernel_w_dw
from .geometry3d import wall_normal
from .panels import build_panels
from .setup import body_names, gauge_columns, solid_shapes, solids, wall_distance
from .neighbors import block_slice, block_slices, cell_index
from .state import FLUID
from .vectors import row, vadd, vdiv, vdot, vscale, vsub

DRY_THRESHOLD = 0.1


@njit(cache=True, error_model="numpy")
def _shepard(point, x, p, m, rho, h, kind, cell_start, order, origin, inv_size, counts, reach, kid, support):
    """(Σ p_j V_j W, Σ V_j W) at ``point`` (a tuple) over fluid particles."""
    dim = len(counts)
    cell = cell_index(point, origin, inv_size, counts)
    num = 0.0
    den = 0.0
    for part in range(block_slices(counts, reach)):
        start, stop = block_slice(cell, part, counts, cell_start, reach)
        for k in range(start, stop):
            j = order[k]
            if kind[j] != FLUID:
                continue
            xij = vsub(point, row(x, j, counts))
            r = math.sqrt(vdot(xij, xij))
            if r >= support * h[j]:
                continue
            w, _ = kernel_w_dw(kid, r, h[j], dim)
            vol = m[j] / rho[j]
            num += p[j] * vol * w
            den += vol * w
    return num, den


@njit(cache=True, error_model="numpy")
def sample_pressures(points, x, p, m, rho, h, kind, cell_start, order, origin, inv_size, counts, reach, kid,
                     support, out):
    for k in range(points.shape[0]):
        num, den = _shepard(row(points, k, counts), x, p, m, rho, h, kind, cell_start, order, origin, inv_size,
                            counts, reach, kid, support)
        out[k] = num / den if den >= DRY_THRESHOLD else 0.0


@njit(cache=True, error_model="numpy")
def surface_height(bottom, top, samples, first, below, full, x, p, m, rho, h, kind, cell_start, order, origin,
                   inv_size, counts, reach, kid, support):
    """Free-surface height along the segment bottom→top (lab frame, tuples) of a gauge's
    :class:`~sloshsph.geometry.GaugeColumn` (``samples``, ``first``, ``below``, ``full``: heights
    from ``bottom`` [m]): the first sample where the colour function ``Σ_j V_j W`` drops below
    0.5, located by linear interpolation from the sample before it; at a stretch's first sample
    the column's ``below`` (the floor: a dry gauge); ``full`` when it never drops.  Spray and
    jets above the first surface are not counted.
    """
    seg = vsub(top, bottom)
    length = math.sqrt(vdot(seg, seg))
    previous = 0.0
    for k in range(samples.shape[0]):
        s = samples[k]
        point = vadd(bottom, vdiv(vscale(s, seg), length))
        _, colour = _shepard(point, x, p, m, rho, h, kind, cell_start, order, origin, inv_size, counts, reach,
                             kid, support)
        if colour < 0.5:
            if first[k]:
                return below[k]
            step = s - samples[k - 1]
            return s - step + step * (previous - 0.5) / (previous - colour)
        previous = colour
    return full


@njit(cache=True, error_model="numpy")
def fluid_front(x, kind, moves, px, py, dx, dy, theta):
    """Largest tank-frame x of the fluid particles [m] (the surge front), without a copy of
    the positions."""
    c = math.cos(theta)
    s = math.sin(theta)
    front = -np.inf
    for i in range(x.shape[0]):
        if kind[i] != FLUID:
            continue
        if moves:
            front = max(front, tank_frame_point(x[i, 0], x[i, 1], px, py, dx, dy, c, s)[0])
        else:
            front = max(front, x[i, 0])
    return front


FACE_POINTS = 5  # sampling points per transducer face


def face_points(centre: np.ndarray, normal: np.ndarray, diameter: float) -> list[np.ndarray]:
    """The :data:`FACE_POINTS` sampling points of a transducer face of ``diameter`` centred at
    ``centre`` with the wall's inward ``normal`` (all at the centre for a point sensor).  2D:
    evenly across the face's width.  3D: the centre and four points on the two in-plane axes
    at radius R·sqrt(5/8) (R = d/2), whose mean is the disc's mean of every polynomial of
    degree 3 (the disc's second moment R²/4 matched: 2ρ²/5 = R²/4)."""
    if len(centre) == 2:
        tangent = np.array([normal[1], -normal[0]])
        return [centre + u * tangent for u in np.linspace(-0.5, 0.5, FACE_POINTS) * diameter]
    helper = np.eye(3)[int(np.argmin(np.abs(normal)))]
    t1 = np.cross(normal, helper)
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(normal, t1)
    rho = 0.5 * diameter * math.sqrt(5.0 / 8.0)
    return [centre, centre + rho * t1, centre - rho * t1, centre + rho * t2, centre - rho * t2]


class ProbeSet:
    """All probes of a case; :meth:`sample` returns one row of values."""

    def __init__(self, engine):
        self.engine = engine
        case = engine.case
        self.names = [probe.name for probe in case.probe]
        self.kinds = [probe.type for probe in case.probe]
        h = case.derived.h
        points = []
        self.face_points = FACE_POINTS
        for probe in case.probe:
            if probe.type == "point_pressure":  # in the liquid: no wall, no face
                points.extend(face_points(np.asarray(probe.position, float), np.eye(engine.params.dim)[-1], 0.0))
            elif probe.type == "pressure":
                offset = h if probe.offset == "auto" else float(probe.offset)
                point = np.asarray(probe.position, float)
                normal = engine.tank.inward_normal(point) if engine.params.dim == 2 else \
                    wall_normal(engine.tank, [solid for _, solid in solids(engine.case)], point)
                centre = point + offset * normal
                points.extend(face_points(centre, normal, probe.diameter))
        self.dim = engine.params.dim
        self.pressure_points_tank = np.asarray(points, float).reshape(-1, self.dim)
        self.elevation_x = [float(p.x) for p in case.probe if p.type == "elevation"]
        self.elevation_y = [float(p.y or 0.0) for p in case.probe if p.type == "elevation"]
        self.columns = gauge_columns(case)
        self.wet_at_start = [self._wet_below(k) for k in range(len(self.columns))]
        self._pressure = np.zeros(len(points))
        self._face = np.zeros(len(points) // self.face_points)
        # transducers with a bandwidth: their index among the pressure probes, time constant,
        # and the filter's state (the reading), updated every step by :meth:`filter_step`
        pressure = [p for p in case.probe if p.type in PRESSURE_PROBES]
        self.filtered = np.array([k for k, p in enumerate(pressure) if p.low_pass > 0.0], int)
        self.tau = np.array([1.0 / (2.0 * math.pi * pressure[k].low_pass) for k in self.filtered])
        self.reading = np.full(len(self.filtered), np.nan)  # nan: not started (takes the first value)
        # wall panels (sloshsph.panels): their points, where each starts, their sizes; two columns each
        panels = build_panels(case, solid_shapes(case), wall_distance)
        self.panel_names = [name for name, _ in panels]
        self.panel_points_tank = np.concatenate([pp.points for _, pp in panels]) if panels else \
            np.zeros((0, self.dim))
        # each point's foot on the wall (one smoothing length back along the panel's normal)
        self.panel_feet_tank = np.concatenate([pp.points - case.derived.h * pp.normal for _, pp in panels]) \
            if panels else np.zeros((0, self.dim))
        self.panel_starts = np.cumsum([0] + [len(pp.points) for _, pp in panels])[:-1]
        self.panel_sizes = np.array([pp.size for _, pp in panels], float)
        self._panel_p = np.zeros(len(self.panel_points_tank))
        for name in self.panel_names:
            self.names += [name, f"{name}_force"]
            self.kinds += ["panel", "panel_force"]

    def panel_readings(self) -> np.ndarray:
        """(mean pressure [Pa], normal force [N; 2D N/m]) of every panel now, flat in column order."""
        if not self.panel_names:
            return np.zeros(0)
        e = self.engine
        lab = self._sample_at(self.panel_points_tank, self._panel_p)
        # to the wall: p_w = p + ρ0 (g − a)·(x_w − x), the hydrostatic part of the pressure's
        # gradient in the accelerating tank (as Adami et al. 2012 extrapolate to wall particles)
        k = e.kin
        drive = np.asarray(e.gravity, float) - (np.asarray(k.da, float) if k is not None else 0.0)
        rise = (e.to_lab_frame(self.panel_feet_tank) - lab) @ drive
        wall = np.where(self._panel_p != 0.0, self._panel_p + e.params.rho0 * rise, 0.0)
        mean = np.add.reduceat(wall, self.panel_starts) / np.diff([*self.panel_starts, len(wall)])
        return np.column_stack([mean, mean * self.panel_sizes]).ravel()

    def _pressures(self) -> np.ndarray:
        """The (face-averaged) pressure of every pressure probe now."""
        self._sample_at(self.pressure_points_tank, self._pressure)
        return self._pressure.reshape(-1, self.face_points).mean(axis=1)

    def _sample_at(self, points_tank: np.ndarray, out: np.ndarray) -> np.ndarray:
        """The pressure (Shepard; 0 where dry) at tank-frame points into ``out``; their lab-frame places."""
        e = self.engine
        s = e.particles
        g = e.grid
        lab = np.ascontiguousarray(e.to_lab_frame(points_tank))
        sample_pressures(lab, s.x, s.p, s.m, s.rho, s.h, s.kind, g.cell_start, g.order, g.origin, 1.0 / g.size,
                         g.counts, g.reach, e.kernel.kid, e.kernel.support, out)
        return lab

    def filter_step(self, dt: float) -> None:
        """Advance the transducers' first-order low-pass over a step ``dt`` [s] with the
        pressure now: y ← y + (1 − exp(−dt/τ))·(p − y), the exact update of τ·y' = p − y for p
        held over the step (the RC front end of a transducer's amplifier, e.g. Lobovsky et
        al. 2014 filter theirs; τ = 1/(2π f_c))."""
        if not len(self.filtered):
            return
        p = self._started(self._pressures()[self.filtered])
        self.reading += -np.expm1(-dt / self.tau) * (p - self.reading)

    def _started(self, p: np.ndarray) -> np.ndarray:
        """``p``, after a filter not started yet (nan) has taken it as its reading."""
        start = np.isnan(self.reading)
        self.reading[start] = p[start]
        return p

    def sample(self) -> list[float]:
        e = self.engine
        s = e.particles
        g = e.grid
        args = (s.x, s.p, s.m, s.rho, s.h, s.kind, g.cell_start, g.order, g.origin, 1.0 / g.size, g.counts,
                g.reach, e.kernel.kid, e.kernel.support)
        if len(self.pressure_points_tank):
            self._face = self._pressures().copy()
            if len(self.filtered):
                self._started(self._face[self.filtered])
                self._face[self.filtered] = self.reading
        values, k_pressure, k_elev = [], 0, 0
        front = None
        for kind in self.kinds:
            if kind in PRESSURE_PROBES:
                values.append(float(self._face[k_pressure]))
                k_pressure += 1
            elif kind == "front":
                if front is None:
                    if self.dim == 3:
                        fluid = s.x[s.kind == FLUID]
                        front = float(e.to_tank_frame(fluid)[:, 0].max()) if len(fluid) else -np.inf
                    else:
                        front = float(fluid_front(s.x, s.kind, *e.frame()))
                values.append(front)
            elif kind == "elevation":
                plan = [self.elevation_x[k_elev]] + ([self.elevation_y[k_elev]] if self.dim == 3 else [])
                column = self.columns[k_elev]
                k_elev += 1
                lower, upper = e.tank.lower[-1], e.tank.upper[-1]
                bottom = tuple(float(v) for v in e.to_lab_frame(np.array([[*plan, lower]]))[0])
                top = tuple(float(v) for v in e.to_lab_frame(np.array([[*plan, upper]]))[0])
                values.append(lower + float(surface_height(bottom, top, column.samples, column.first, column.below,
                                                           column.full, *args)))
        values.extend(float(v) for v in self.panel_readings())
        return values

    def _wet_below(self, k: int) -> bool:
        """Whether fluid particles lie in elevation gauge ``k``'s column now (within one spacing
        of its vertical, in the tank frame): at set-up, the start's still water."""
        s = self.engine.particles
        fluid = self.engine.to_tank_frame(s.x[s.kind == FLUID])
        plan = [self.elevation_x[k]] + ([self.elevation_y[k]] if self.dim == 3 else [])
        near = np.all(np.abs(fluid[:, :-1] - np.asarray(plan)) <= self.engine.case.particles.dx, axis=1)
        return bool(np.any(near))

    def dry_gauges(self, values: np.ndarray) -> list[str]:
        """The elevation gauges (names) that read their floor at every sample of ``values`` (rows
        of :meth:`sample`) though fluid lay in their column at the start: a gauge that cannot
        see the water it stands in (check its position)."""
        dry, k_elev = [], 0
        lower = float(self.engine.tank.lower[-1])
        for index, (name, kind) in enumerate(zip(self.names, self.kinds)):
            if kind != "elevation":
                continue
            floor = lower + self.columns[k_elev].floor
            if self.wet_at_start[k_elev] and len(values) and np.all(values[:, index] <= floor + 1e-9):
                dry.append(name)
            k_elev += 1
        return dry


class ForceSet:
    """Force (Fx, Fy) [N/m] and moment Mz [N·m/m] about the motion pivot of the fluid on the
    tank (body 0) and on each baffle (bodies 1 …), per metre of tank depth (2D); in 3D the
    force (Fx, Fy, Fz) [N] and moment (Mx, My, Mz) [N·m]."""

    def __init__(self, engine):
        self.engine = engine
        labels = body_names(engine.case)
        self.count = len(labels)
        parts = ("fx", "fy", "mz") if engine.params.dim == 2 else ("fx", "fy", "fz", "mx", "my", "mz")
        self.names = [f"{label}_{part}" for label in labels for part in parts]
        self._force = np.zeros((engine.particles.n, engine.particles.dim))

    def sample(self) -> list[float]:
        """Fx, Fy, Mz of each body from the current state (the wall loads of
        :meth:`sloshsph.engine.Engine.wall_loads`, summed per body)."""
        e = self.engine
        s = e.particles
        if self._force.shape[0] != s.n:
            self._force = np.zeros((s.n, s.dim))
        per_body = e.body_loads(e.wall_loads(self._force))
        return [float(v) for row_ in per_body for v in row_]


def impacts(times: np.ndarray, pressure: np.ndarray, threshold: float,
            separation: float = 0.05) -> list[dict]:
    """Impact events of one transducer history.

    An impact starts when p rises above ``threshold`` and ends when it falls below
    ``threshold/2``; excursions that start less than ``separation`` [s] after the previous
    one ended belong to the same impact (acoustic ripples of weakly-compressible SPH and the
    double peak of a breaking wave would otherwise split it).  For
    each: the time the threshold was crossed, the peak and its time, the rise time (crossing
    to peak) [s], the duration [s] and the pressure impulse ``I = ∫ p dt`` over the event
    [Pa·s] (Peregrine 2003).
    """
    spans, k, n = [], 0, len(times)
    while k < n:
        if pressure[k] <= threshold:
            k += 1
            continue
        start = k
        while k < n and pressure[k] > 0.5 * threshold:
            k += 1
        if spans and times[start] - times[spans[-1][1] - 1] < separation:
            spans[-1] = (spans[-1][0], k)
        else:
            spans.append((start, k))
    events = []
    for start, stop in spans:
        seg_t, seg_p = times[start:stop], pressure[start:stop]
        peak = int(np.argmax(seg_p))
        impulse = float(np.trapezoid(seg_p, seg_t)) if stop - start > 1 else 0.0
        events.append({"start": float(seg_t[0]), "peak": float(seg_p[peak]), "time": float(seg_t[peak]),
                       "rise_time": float(seg_t[peak] - seg_t[0]),
                       "duration": float(seg_t[-1] - seg_t[0]), "impulse": impulse})
    return events
