"""Virtual instruments sampled during a run.

* ``pressure`` — a wall transducer.  The sampling point is the transducer position moved a
  distance ``offset`` (default one smoothing length h) from the nearest wall into the fluid,
  along the wall's inward normal: the fluid particles keep a gap of about one spacing from a
  particle wall, so a point on the wall itself sees a truncated kernel.  The pressure there
  is the Shepard-normalised SPH interpolation over fluid particles
  ``p(x) = Σ_j p_j V_j W(x − x_j, h_j) / Σ_j V_j W(x − x_j, h_j)`` (e.g. Crespo et al. 2015,
  DualSPHysics), reported as 0 when the kernel sum ``Σ_j V_j W`` is below 0.1 (dry sensor).
* ``front`` — x of the leading fluid particle (largest tank-frame x) [m].
* ``elevation`` — free-surface height above the tank bottom at tank-frame ``x`` [m]: going up
  the tank-frame vertical from one smoothing length above the floor, the first point where
  the fluid colour function ``Σ_j V_j W`` falls below 0.5 (spray and jets above it are not
  counted, as a resistive wave gauge would not count them).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .boundaries.repulsion import repulsion_factor
from .motion import tank_frame_point
from .kernels import kernel_w_dw, pair_smoothing_length
from .neighbors import point_cell, row_slice
from .physics.momentum import artificial_viscosity, laminar_viscosity, pressure_term

FLUID = 0
DRY_THRESHOLD = 0.1


@njit(cache=True, error_model="numpy")
def _shepard(px, py, x, p, m, rho, h, kind, cell_of, cell_start, order, x0, y0, inv_size,
             ncx, ncy, reach, kid, support):
    """(Σ p_j V_j W, Σ V_j W) at the point (px, py) over fluid particles."""
    cell = point_cell(px, py, x0, y0, inv_size, ncx, ncy)
    num = 0.0
    den = 0.0
    for row in range(2 * reach + 1):
        start, stop = row_slice(cell, row, ncx, ncy, cell_start, reach)
        for k in range(start, stop):
            j = order[k]
            if kind[j] != FLUID:
                continue
            dx = px - x[j, 0]
            dy = py - x[j, 1]
            r = math.sqrt(dx * dx + dy * dy)
            if r >= support * h[j]:
                continue
            w, _ = kernel_w_dw(kid, r, h[j])
            vol = m[j] / rho[j]
            num += p[j] * vol * w
            den += vol * w
    return num, den


@njit(cache=True, error_model="numpy")
def sample_pressures(points, x, p, m, rho, h, kind, cell_of, cell_start, order, x0, y0,
                     inv_size, ncx, ncy, reach, kid, support, out):
    for k in range(points.shape[0]):
        num, den = _shepard(points[k, 0], points[k, 1], x, p, m, rho, h, kind, cell_of,
                            cell_start, order, x0, y0, inv_size, ncx, ncy, reach, kid, support)
        out[k] = num / den if den >= DRY_THRESHOLD else 0.0


@njit(cache=True, error_model="numpy")
def surface_height(bottom, top, step, start, x, p, m, rho, h, kind, cell_of, cell_start, order,
                   x0, y0, inv_size, ncx, ncy, reach, kid, support):
    """Free-surface height along the segment bottom→top (lab frame): the first point above
    ``start`` (distance from ``bottom``, past the wall's kernel deficiency) where the colour
    function ``Σ_j V_j W`` drops below 0.5, located by linear interpolation between samples
    ``step`` apart.  Spray and jets above the first surface are not counted.  Returns the
    distance from ``bottom`` [m]; 0 when the gauge is dry at ``start``.
    """
    lx = top[0] - bottom[0]
    ly = top[1] - bottom[1]
    length = math.sqrt(lx * lx + ly * ly)
    count = int((length - start) / step) + 1
    previous = 0.0
    for k in range(count):
        s = start + k * step
        px = bottom[0] + lx * s / length
        py = bottom[1] + ly * s / length
        _, colour = _shepard(px, py, x, p, m, rho, h, kind, cell_of, cell_start, order, x0, y0,
                             inv_size, ncx, ncy, reach, kid, support)
        if colour < 0.5:
            if k == 0:
                return 0.0
            return s - step + step * (previous - 0.5) / (previous - colour)
        previous = colour
    return length


@njit(cache=True, error_model="numpy")
def fluid_front(x, kind, moves, px, py, dx, dy, theta):
    """Largest tank-frame x of the fluid particles [m] (the surge front), without a copy of
    the positions."""
    c = math.cos(theta)
    s = math.sin(theta)
    front = -np.inf
    for i in range(x.shape[0]):
        if kind[i] != 0:
            continue
        if moves:
            front = max(front, tank_frame_point(x[i, 0], x[i, 1], px, py, dx, dy, c, s)[0])
        else:
            front = max(front, x[i, 0])
    return front


class ProbeSet:
    """All probes of a case; :meth:`sample` returns one row of values."""

    def __init__(self, engine):
        self.engine = engine
        case = engine.case
        self.names = [probe.name for probe in case.probe]
        self.kinds = [probe.type for probe in case.probe]
        h = case.smoothing_length()
        points = []
        self.face_points = 5
        for probe in case.probe:
            if probe.type == "pressure":
                offset = h if probe.offset == "auto" else float(probe.offset)
                point = np.asarray(probe.position, float)
                normal = engine.tank.inward_normal(point)
                tangent = np.array([normal[1], -normal[0]])
                centre = point + offset * normal
                # 5 points across the sensor face (all at the centre for a point sensor)
                for u in np.linspace(-0.5, 0.5, self.face_points) * probe.diameter:
                    points.append(centre + u * tangent)
        self.pressure_points_tank = np.asarray(points, float).reshape(-1, 2)
        self.elevation_x = [float(p.x) for p in case.probe if p.type == "elevation"]
        self._pressure = np.zeros(len(points))
        self._face = np.zeros(len(points) // self.face_points)
        self.step = 0.25 * case.particles.dx
        self.gauge_start = case.smoothing_length()  # above the floor's kernel deficiency

    def sample(self) -> list[float]:
        e = self.engine
        s = e.state
        g = e.grid
        args = (s.x, s.p, s.m, s.rho, s.h, s.kind, g.cell_of, g.cell_start, g.order,
                g.x0, g.y0, 1.0 / g.size, g.ncx, g.ncy, g.reach, e.kernel.kid, e.kernel.support)
        if len(self.pressure_points_tank):
            lab = np.ascontiguousarray(e.to_lab_frame(self.pressure_points_tank))
            sample_pressures(lab, *args, self._pressure)
            self._face = self._pressure.reshape(-1, self.face_points).mean(axis=1)
        values, k_pressure, k_elev = [], 0, 0
        front = None
        for kind in self.kinds:
            if kind == "pressure":
                values.append(float(self._face[k_pressure]))
                k_pressure += 1
            elif kind == "front":
                if front is None:
                    front = float(fluid_front(s.x, s.kind, *e.frame()))
                values.append(front)
            else:
                gauge_x = self.elevation_x[k_elev]
                k_elev += 1
                lower, upper = e.tank.lower[1], e.tank.upper[1]
                bottom = e.to_lab_frame(np.array([[gauge_x, lower]]))[0]
                top = e.to_lab_frame(np.array([[gauge_x, upper]]))[0]
                values.append(lower + float(surface_height(bottom, top, self.step, self.gauge_start, *args)))
        return values


@njit(cache=True, error_model="numpy", fastmath=True, parallel=True)
def wall_forces(x, v, v_visc, rho, p, c, m, h, kind, cell_of, cell_start, order, ncx, ncy, reach,
                kid, support, symmetrize_max, alpha, beta, nu, wall_mode, wall_strength, wall_r0,
                lj_p1, lj_p2, out):
    """Force [N per metre of depth] the fluid exerts on each wall particle (zero for fluid).

    Newton's third law on the pair terms of :func:`sloshsph.physics.rates.compute_rates`:
    ``F_w = Σ_f m_f [m_w (p_f/ρ_f² + p_w/ρ_w² + Π_fw) ∇_f W_fw − (laminar) − (repulsion)]``,
    gathered per wall particle (race free).
    """
    n = x.shape[0]
    support2 = support * support
    for i in prange(n):
        out[i, 0] = 0.0
        out[i, 1] = 0.0
        if kind[i] == FLUID:
            continue
        fx = 0.0
        fy = 0.0
        for row in range(2 * reach + 1):
            start, stop = row_slice(cell_of[i], row, ncx, ncy, cell_start, reach)
            for k in range(start, stop):
                j = order[k]
                if kind[j] != FLUID:
                    continue
                # pair seen from the fluid particle j: x_jw = x_j − x_i
                dx = x[j, 0] - x[i, 0]
                dy = x[j, 1] - x[i, 1]
                r2 = dx * dx + dy * dy
                hij = pair_smoothing_length(h[i], h[j], symmetrize_max)
                if r2 >= support2 * hij * hij or r2 == 0.0:
                    continue
                r = math.sqrt(r2)
                _, dwdr = kernel_w_dw(kid, r, hij)
                gx = dwdr * dx / r
                gy = dwdr * dy / r
                eta2 = 0.01 * hij * hij
                dvx = v[j, 0] - v[i, 0]
                dvy = v[j, 1] - v[i, 1]
                pij = pressure_term(p[j], rho[j], p[i], rho[i])
                visc, _ = artificial_viscosity(dvx * dx + dvy * dy, r2, hij, eta2, 0.5 * (c[i] + c[j]),
                                               0.5 * (rho[i] + rho[j]), alpha, beta)
                # acceleration of fluid j due to wall i, times m_j, with the sign reversed
                scale = m[j] * m[i] * (pij + visc)
                fx += scale * gx
                fy += scale * gy
                if nu > 0.0:
                    lam = laminar_viscosity(m[i], rho[j], rho[i], nu, dx * gx + dy * gy, r2, eta2)
                    fx -= m[j] * lam * (v[j, 0] - v_visc[i, 0])
                    fy -= m[j] * lam * (v[j, 1] - v_visc[i, 1])
                s = repulsion_factor(wall_mode, r, wall_r0, wall_strength, lj_p1, lj_p2)
                fx -= m[j] * s * dx
                fy -= m[j] * s * dy
        out[i, 0] = fx
        out[i, 1] = fy


class ForceSet:
    """Force (Fx, Fy) [N/m] and moment Mz [N·m/m] about the motion pivot of the fluid on the
    tank (body 0) and on each baffle (bodies 1 …), per metre of tank depth (2D)."""

    def __init__(self, engine):
        self.engine = engine
        self.count = 1 + len(engine.case.baffle)
        self.names = []
        for body in range(self.count):
            label = "tank" if body == 0 else f"baffle{body - 1}"
            self.names += [f"{label}_fx", f"{label}_fy", f"{label}_mz"]
        self._force = np.zeros((engine.state.n, 2))

    def sample(self) -> list[float]:
        e = self.engine
        s = e.state
        if self._force.shape[0] != s.n:
            self._force = np.zeros((s.n, 2))
        sph = e.case.sph
        wall_forces(s.x, s.v, e.v_visc, s.rho, s.p, e.c, s.m, s.h, s.kind, *e.grid.arrays(),
                    e.kernel.kid, e.kernel.support, sph.symmetrization == "max",
                    sph.artificial_viscosity.alpha, sph.artificial_viscosity.beta, e.nu,
                    e.boundary.mode, e.wall_strength, e.wall_r0, e.lj_p1, e.lj_p2, self._force)
        pivot = e.to_lab_frame(e.pivot[None, :])[0]
        arm = s.x - pivot
        moment = arm[:, 0] * self._force[:, 1] - arm[:, 1] * self._force[:, 0]
        body = np.where(s.kind == FLUID, self.count, s.body).astype(np.int64)
        fx = np.bincount(body, self._force[:, 0], self.count + 1)
        fy = np.bincount(body, self._force[:, 1], self.count + 1)
        mz = np.bincount(body, moment, self.count + 1)
        return [float(v) for k in range(self.count) for v in (fx[k], fy[k], mz[k])]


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
