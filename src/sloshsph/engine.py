"""The SPH engine: a case turned into particles, parameters and work arrays.

:class:`Engine` owns the particle state and evaluates the rates (:meth:`Engine.evaluate`)
and the adaptive time step (:meth:`Engine.time_step`).  It resolves every option of the case
once, at set-up, into the scalars the Numba loops take; the integrators
(:mod:`sloshsph.integrators`) and the time loop (:mod:`sloshsph.simulation`) use it.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .boundaries import BOUNDARIES
from .boundaries.extrapolation import extrapolate_wall_pressure
from .config import Case
from .geometry import (Tank, baffle_polygon, build_tank, fluid_particles, solid_particles, surface_above,
                       wall_particles)
from .motion import Kinematics, build_motion, inverse_transform, transform
from .kernels import KERNELS
from .neighbors import CellGrid
from .physics.eos import hydrostatic_density, tait_b, update_pressure
from .physics.rates import (DIFFUSION_FOURTAKAS, DIFFUSION_MOLTENI, DIFFUSION_NONE, compute_rates,
                            summation_density)
from .state import FLUID, WALL, Particles, permute_in_place

DIFFUSION = {"none": DIFFUSION_NONE, "molteni": DIFFUSION_MOLTENI, "fourtakas": DIFFUSION_FOURTAKAS}


def build_particles(case: Case, tank: Tank) -> Particles:
    """Fluid lattice plus wall layers and baffles, with a hydrostatic initial density."""
    boundary = BOUNDARIES[case.sph.boundary]
    dx = case.particles.dx
    spacing = case.boundary_spacing()
    rho0 = case.fluid.density
    gx, gy = case.fluid.gravity_vector()
    g = math.hypot(gx, gy)
    b = tait_b(rho0, case.sound_speed(), case.fluid.gamma)

    solids = [baffle_polygon(baffle, tank) for baffle in case.baffle]
    fluid, fluid_surface, fluid_block, fluid_area = fluid_particles(tank, case.fill_boxes(), dx, solids,
                                                        case.fill_surfaces())
    walls = [wall_particles(tank, spacing, case.boundary_layers(), case.first_layer_offset())]
    bodies = [np.zeros(len(walls[0]), np.int16)]
    for k, polygon in enumerate(solids):
        pts = solid_particles(polygon, spacing)
        walls.append(pts)
        bodies.append(np.full(len(pts), k + 1, np.int16))
    walls = np.concatenate(walls)
    wall_surface = surface_above(walls, case.fill_boxes())

    x = np.concatenate([fluid, walls])
    n_f, n_w = len(fluid), len(walls)
    kind = np.concatenate([np.full(n_f, FLUID, np.int8), np.full(n_w, WALL, np.int8)])
    surface = np.concatenate([fluid_surface, wall_surface])
    depth = surface - x[:, 1]
    rho = hydrostatic_density(depth, rho0, g, b, case.fluid.gamma)
    if not boundary.dynamic_density:
        rho[n_f:] = rho0  # repulsive walls: virtual particles at the reference density
    m = np.concatenate([rho0 * fluid_area, np.full(n_w, rho0 * spacing * spacing)])
    h = np.concatenate([np.full(n_f, case.smoothing_length()),
                        np.full(n_w, case.boundary_smoothing_length())])
    body = np.concatenate([np.full(n_f, -1, np.int16), *bodies])
    v_slide = np.zeros_like(x)
    if case.tank.lid_velocity != 0.0 and case.tank.roof:
        lid = (kind == WALL) & (body == 0) & (x[:, 1] >= tank.upper[1] - 1e-9)
        v_slide[lid, 0] = case.tank.lid_velocity
    for index, velocity in enumerate(case.fill_velocities()):
        if velocity is not None:  # initial fluid velocity relative to the tank
            mine = np.nonzero(fluid_block == index)[0]
            v_slide[mine, 0], v_slide[mine, 1] = velocity(x[mine, 0], x[mine, 1])
    return Particles(x=x, v=np.zeros_like(x), rho=rho, p=np.zeros(n_f + n_w), m=m, h=h, kind=kind,
                     x_tank=x.copy(), pid=np.arange(n_f + n_w, dtype=np.int32), body=body, v_slide=v_slide)


@njit(cache=True, error_model="numpy", fastmath=True, parallel=True)
def _rigid_motion(x, v, wall_acc, x_tank, v_slide, kind, move_fluid, px, py, dx_, dy_, vx_, vy_,
                  ax_, ay_, theta, omega, alpha):
    """Place wall particles (and, at t = 0, fluid ones) where the rigid tank puts them.
    ``wall_acc`` and ``v_slide`` may be empty (not needed / no sliding wall)."""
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


class Engine:
    """Particles + resolved parameters + the rate evaluation of one case."""

    def __init__(self, case: Case):
        self.case = case
        self.tank = build_tank(case)
        self.state = build_particles(case, self.tank)
        self.boundary = BOUNDARIES[case.sph.boundary]
        self.kernel = KERNELS[case.sph.kernel]
        sph = case.sph
        self.rho0 = case.fluid.density
        self.gamma = case.fluid.gamma
        self.c0 = case.sound_speed()
        self.b = tait_b(self.rho0, self.c0, self.gamma)
        self.gx, self.gy = case.fluid.gravity_vector()
        self.nu = case.fluid.viscosity if sph.laminar_viscosity else 0.0
        if self.boundary.force is not None:
            strength, r0, p1, p2 = self.boundary.force(case)
        else:
            strength, r0, p1, p2 = 0.0, 0.0, 0, 0
        self.wall_strength, self.wall_r0, self.lj_p1, self.lj_p2 = strength, r0, p1, p2
        self.diffusion = DIFFUSION[sph.density_diffusion.type]
        self.delta = sph.density_diffusion.delta
        self.summation = sph.density == "summation"
        self.extrapolate_walls = case.walls_have_pressure() and not self.boundary.dynamic_density
        self.motion = build_motion(case)
        pivot = case.motion.pivot
        if pivot == "auto":
            mid = 0.5 * (self.tank.lower[0] + self.tank.upper[0])
            pivot = [mid, self.tank.floor_at(mid)]
        self.pivot = np.asarray(pivot, float)
        self.kin = Kinematics.rest()
        self.kin_time = 0.0  # time of the last place_walls (self.kin is the motion then)

        n = self.state.n
        self.acc = np.zeros((n, 2))
        self.drho = np.zeros(n)
        # arrays a case may not need are empty (0 bytes per particle; every kernel checks)
        self.dx_xsph = np.zeros((n, 2) if sph.xsph > 0.0 else (0, 2))
        self.c = np.zeros(n)
        # prescribed wall acceleration [m/s²]: read by the wall-pressure extrapolation only
        self.wall_acc = np.zeros((n, 2) if self.extrapolate_walls else (0, 2))
        self.no_slip = case.sph.no_slip
        # velocity the laminar term sees: the no-slip image on walls with extrapolated pressure,
        # else the velocity itself (an alias, no copy)
        self.v_visc = np.zeros((n, 2)) if self.extrapolate_walls else self.state.v
        self._rho_work = np.zeros(n) if self.summation else np.zeros(0)
        self._pair_work = np.zeros((n, 2))  # the pair loop's per-particle p/ρ² and m/ρ
        self._uniform_h = bool(np.all(self.state.h == self.state.h[0]))
        # with one h for all, the adaptive step needs only two maxima of the pair loop (see
        # compute_rates); otherwise every particle's μ_max
        self._fold_dt = self._uniform_h and not sph.variable_h and case.time.dt == "auto"
        self.mu_max = np.zeros(0 if self._fold_dt else n)
        self._a_max = self._cmu_max = 0.0
        self.grid = self._make_grid()
        self.steps_since_sort = 0
        self.place_walls(0.0, move_fluid=True)
        s = self.state
        if not np.any(s.v_slide[s.kind == WALL]):
            s.v_slide = np.zeros((0, 2))  # fluid's initial velocities are in v now; no wall slides
        if not self.motion.moves:
            s.x_tank = np.zeros((0, 2))  # a tank at rest is placed once: its frame is the lab's
        if case.sph.sort_interval and case.sph.neighbors == "cell_list":
            # start in cell order: particles are built row by row, the pair loop walks cells
            # column by column
            self.grid.build(self.state.x)
            self.sort_by_cell()
        update_pressure(self.state.rho, self.state.p, self.c, self.rho0, self.b, self.gamma, self.c0)

    # ------------------------------------------------------------------------------------
    def place_walls(self, t: float, move_fluid: bool = False) -> None:
        """Put wall particles where the tank is at time ``t``: position, velocity and
        acceleration of the rigid motion (plus a sliding lid).  ``move_fluid`` also places the
        fluid, moving rigidly with the tank (the initial state)."""
        s = self.state
        if not self.motion.moves and not move_fluid:
            return
        k = self.motion.at(t)
        self.kin = k
        self.kin_time = t
        _rigid_motion(s.x, s.v, self.wall_acc, s.x_tank, s.v_slide, s.kind, move_fluid,
                      self.pivot[0], self.pivot[1], k.d[0], k.d[1], k.dv[0], k.dv[1], k.da[0],
                      k.da[1], k.theta, k.omega, k.alpha)

    def frame(self) -> tuple[bool, float, float, float, float, float]:
        """The tank's pose for the Numba passes that work in the tank frame without copying
        the positions: ``(moves, pivot x, pivot y, displacement x, y, roll angle)`` at the time
        of the last :meth:`place_walls` (the tank at rest when it does not move)."""
        if not self.motion.moves:
            return False, float(self.pivot[0]), float(self.pivot[1]), 0.0, 0.0, 0.0
        k = self.kin
        return True, float(self.pivot[0]), float(self.pivot[1]), float(k.d[0]), float(k.d[1]), float(k.theta)

    def to_tank_frame(self, points: np.ndarray) -> np.ndarray:
        """Laboratory-frame points → tank frame at the current time."""
        if not self.motion.moves:
            return points
        return inverse_transform(points, self.kin, self.pivot)

    def to_lab_frame(self, points: np.ndarray) -> np.ndarray:
        """Tank-frame points → laboratory frame at the current time."""
        if not self.motion.moves:
            return points
        return transform(points, self.kin, self.pivot)

    def support_radius(self) -> float:
        return self.kernel.support * float(self.state.h.max())

    def _make_grid(self, radius: float | None = None) -> CellGrid:
        size = self.support_radius() if radius is None else radius
        margin = (self.case.boundary_layers() + 2) * self.case.boundary_spacing() + size
        lower = self.tank.lower - margin
        upper = self.tank.upper + margin
        if self.motion.moves:
            lower, upper = self._motion_envelope(lower, upper)
        if not self.tank.roof:
            upper = upper + np.array([0.0, 0.5 * (self.tank.upper[1] - self.tank.lower[1])])
        single = self.case.sph.neighbors == "all_pairs"
        return CellGrid.covering(lower, upper, size, self.state.n, single_cell=single)

    def _motion_envelope(self, lower, upper):
        """Box covering the tank box at every time of the run (sampled every 5 ms)."""
        corners = np.array([[lower[0], lower[1]], [upper[0], lower[1]], [upper[0], upper[1]],
                            [lower[0], upper[1]]])
        lo, hi = lower.copy(), upper.copy()
        for t in np.arange(0.0, self.case.time.end + 0.005, 0.005):
            pts = transform(corners, self.motion.at(float(t)), self.pivot)
            lo = np.minimum(lo, pts.min(axis=0))
            hi = np.maximum(hi, pts.max(axis=0))
        return lo, hi

    def rebuild_neighbours(self) -> None:
        """Bin particles into cells; every ``sort_interval`` calls also re-sort them by cell."""
        if self.case.sph.variable_h and self.support_radius() > self.grid.size * self.grid.reach:
            self.grid = self._make_grid()
        self.grid.build(self.state.x)
        interval = self.case.sph.sort_interval
        if interval and self.case.sph.neighbors == "cell_list":
            self.steps_since_sort += 1
            if self.steps_since_sort >= interval:
                self.steps_since_sort = 0
                self.sort_by_cell()

    # per-particle work arrays of the engine that follow a re-sort or a removal
    PER_PARTICLE = ("acc", "drho", "dx_xsph", "mu_max", "wall_acc", "c")

    def _per_particle(self) -> list[np.ndarray]:
        arrays = self.state.arrays() + [getattr(self, name) for name in self.PER_PARTICLE]
        if self.extrapolate_walls:
            arrays.append(self.v_visc)
        if self.integrator is not None:
            # h_half is h itself when h is constant: permute it once
            arrays += [a for a in self.extra_arrays() if not any(a is b for b in arrays)]
        return arrays

    def sort_by_cell(self) -> None:
        """Permute all per-particle arrays into cell order (memory locality in the pair loop),
        in place: no array is copied (see :func:`~sloshsph.state.permute_in_place`)."""
        permute_in_place(self._per_particle(), self.grid.order)
        self.grid.build(self.state.x)

    # the integrator's own per-particle arrays (names in ``integrator.per_particle``) follow
    # every re-sort
    integrator = None

    def extra_arrays(self) -> list[np.ndarray]:
        return [getattr(self.integrator, name) for name in self.integrator.per_particle] if self.integrator else []

    def set_extra_arrays(self, arrays: list[np.ndarray]) -> None:
        if self.integrator:
            for name, array in zip(self.integrator.per_particle, arrays):
                setattr(self.integrator, name, array)

    # ------------------------------------------------------------------------------------
    def evaluate(self) -> None:
        """Neighbours, (summation) density, pressure, then every rate, at the current state."""
        self.rebuild_neighbours()
        s = self.state
        sym_max = self.case.sph.symmetrization == "max"
        if self.summation:
            summation_density(s.x, s.rho, s.m, s.h, s.kind, *self.grid.arrays(),
                              self.kernel.kid, self.kernel.support, sym_max, self._rho_work)
            s.rho, self._rho_work = self._rho_work, s.rho
        update_pressure(s.rho, s.p, self.c, self.rho0, self.b, self.gamma, self.c0)
        if self.extrapolate_walls:
            extrapolate_wall_pressure(s.x, s.v, s.rho, s.p, s.h, s.kind, self.wall_acc, self.v_visc,
                                      self.no_slip, *self.grid.arrays(), self.kernel.kid, self.kernel.support,
                                      sym_max, self.gx, self.gy, self.rho0, self.b, self.gamma)
        sph = self.case.sph
        if not self.extrapolate_walls:
            self.v_visc = s.v
        maxima = compute_rates(s.x, s.v, self.v_visc, s.rho, s.p, self.c, s.m, s.h, s.kind, *self.grid.arrays(),
                      self.kernel.kid, self.kernel.support, sym_max,
                      sph.artificial_viscosity.alpha, sph.artificial_viscosity.beta, self.nu,
                      sph.xsph, self.diffusion, self.delta, self.c0, self.rho0, self.b, self.gamma,
                      self.gx, self.gy, self.boundary.mode, self.wall_strength, self.wall_r0,
                      self.lj_p1, self.lj_p2, self.acc, self.drho, self.dx_xsph, self.mu_max,
                      work=self._pair_work, uniform_h=False if sph.variable_h else self._uniform_h)
        self._a_max, self._cmu_max = maxima

    def time_step(self) -> float:
        """Adaptive step (Monaghan 1992): CFL·min(sqrt(h/|a|), h/(c + max μ)), viscous limit."""
        if self.case.time.dt != "auto":
            return float(self.case.time.dt)
        s = self.state
        if self._fold_dt:  # the same minima, from the pair loop's maxima (exact: see compute_rates)
            h = float(s.h[0])
            dt_f = math.sqrt(h / self._a_max) if self._a_max > 0.0 else math.inf
            dt_cv = h / self._cmu_max if self._cmu_max > 0.0 else math.inf
            return float(cfl_step(dt_f, dt_cv, h, self.case.time.cfl, self.nu))
        return adaptive_dt(self.acc, s.h, self.c, self.mu_max, s.kind, self.case.time.cfl, self.nu)

    def check_health(self) -> str | None:
        """A diagnosis (one sentence) when the state has blown up, else None."""
        s = self.state
        code, index = health(s.x, s.rho, s.kind, self.rho0, self.case.output.max_density_ratio)
        if code == 0:
            return None
        where = (f"fluid particle {int(s.pid[index])} at ({s.x[index, 0]:.4g}, {s.x[index, 1]:.4g}) m, "
                 f"density {s.rho[index]:.5g} kg/m³")
        if code == 1:
            return f"non-finite position or density ({where})"
        return (f"density left [ρ0/{self.case.output.max_density_ratio:g}, "
                f"ρ0·{self.case.output.max_density_ratio:g}] ({where})")

    def box(self) -> tuple[float, float, float, float]:
        """The simulation box (x0, x1, y0, y1) [m]: the neighbour grid, which covers the tank
        at every time of the motion.  A particle outside it has no neighbours any more."""
        g = self.grid
        return g.x0, g.x0 + g.ncx * g.size, g.y0, g.y0 + g.ncy * g.size

    def escaped(self) -> np.ndarray:
        """Indices of the fluid particles outside :meth:`box` (for an open tank: below or
        beside it; spray thrown above an open tank falls back, and meanwhile the binning puts
        it in the top row of cells, which loses it no neighbour)."""
        x0, x1, y0, y1 = self.box()
        if not self.tank.roof:
            y1 = np.inf
        s = self.state
        return np.nonzero(outside_box(s.x, s.kind, x0, x1, y0, y1))[0]

    def remove_particles(self, indices: np.ndarray) -> None:
        """Take the particles ``indices`` out of the simulation (every per-particle array)."""
        keep = np.setdiff1d(np.arange(self.state.n), indices)
        self.state.keep(keep)
        self.set_extra_arrays([np.ascontiguousarray(a[keep]) for a in self.extra_arrays()])
        for name in (*self.PER_PARTICLE, "_pair_work"):
            a = getattr(self, name)
            if len(a):
                setattr(self, name, np.ascontiguousarray(a[keep]))
        if self.summation:
            self._rho_work = np.zeros(self.state.n)
        self.v_visc = np.ascontiguousarray(self.v_visc[keep]) if self.extrapolate_walls else self.state.v
        if self.integrator is not None and not getattr(self.integrator, "variable_h", True):
            self.integrator.h_half = self.state.h  # an alias of h when h is constant
        self.grid.build(self.state.x)


@njit(cache=True, error_model="numpy", fastmath=False, parallel=True)
def adaptive_dt(acc, h, c, mu_max, kind, cfl, nu):
    n = h.size
    dt_f = np.inf
    dt_cv = np.inf
    h_min = np.inf
    for i in prange(n):
        if kind[i] != FLUID:
            continue
        a = math.sqrt(acc[i, 0] ** 2 + acc[i, 1] ** 2)
        if a > 0.0:
            dt_f = min(dt_f, math.sqrt(h[i] / a))
        dt_cv = min(dt_cv, h[i] / (c[i] + mu_max[i]))
        h_min = min(h_min, h[i])
    return cfl_step(dt_f, dt_cv, h_min, cfl, nu)


@njit(cache=True, error_model="numpy")
def cfl_step(dt_f, dt_cv, h_min, cfl, nu):
    """Δt = CFL·min(Δt_f, Δt_cv) from the force limit sqrt(h/|a|) and the acoustic-viscous
    limit h/(c + μ_max) (Monaghan 1992), capped with a laminar viscosity ν > 0 by the viscous
    diffusion limit 0.125·h²/ν (Morris et al. 1997)."""
    dt = cfl * min(dt_f, dt_cv)
    if nu > 0.0:
        dt = min(dt, 0.125 * h_min * h_min / nu)
    return dt


@njit(cache=True, error_model="numpy")
def health(x, rho, kind, rho0, ratio):
    """``(code, index)``: 0 fine, 1 NaN/Inf position or density, 2 density out of bounds."""
    for i in range(rho.size):
        if kind[i] != FLUID:
            continue
        if not (math.isfinite(x[i, 0]) and math.isfinite(x[i, 1]) and math.isfinite(rho[i])):
            return 1, i
        if rho[i] > rho0 * ratio or rho[i] < rho0 / ratio:
            return 2, i
    return 0, 0


@njit(cache=True, error_model="numpy", parallel=True)
def outside_box(x, kind, x0, x1, y0, y1):
    """Mask of fluid particles outside [x0, x1] × [y0, y1] (or not finite)."""
    out = np.zeros(x.shape[0], np.bool_)
    for i in prange(x.shape[0]):
        if kind[i] == FLUID:
            out[i] = not (x0 <= x[i, 0] <= x1 and y0 <= x[i, 1] <= y1)
    return out
