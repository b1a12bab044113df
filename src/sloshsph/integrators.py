"""Time integrators as ``init``/``step`` over a documented state (the JAX-MD shape).

``init(particles)`` returns the integrator's state (a dataclass listing every field and shape);
``step(state, particles, system, t)`` advances one step and returns Δt, calling
``system.rates(t, follow)``, ``system.time_step()`` and ``system.last_rates()``; an integrator
never holds the engine.  ``step(..., dt=0.0)`` changes nothing: the warm-up that compiles it.

* leap-frog (Liu & Liu 2003, §4.5): one rate evaluation per step;
* symplectic predictor–corrector (position Verlet as DualSPHysics writes it): two per step.

A coupled motion (``system.dofs``, e.g. :class:`sloshsph.structure.Structure`) is advanced by
the same sub-steps, q as x and q' as v; walls with ``evolve_walls`` integrate their density
here; with variable h, dh/dt = −h/(d·ρ)·dρ/dt (Liu & Liu 2003).  The sub-steps written out:
the docs' "Design" page, "Time integrators".
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields, replace
from typing import NamedTuple

import numpy as np
from numba import njit, prange

from .state import FLUID, space
from .vectors import row, set_row, vadd, vscale


class IntegratorOptions(NamedTuple):
    """What an integrator needs to know of the case: ``evolve_walls`` (wall particles integrate
    their density), ``density_floor`` [kg/m³] (their clamp), ``variable_h``."""

    evolve_walls: bool
    density_floor: float
    variable_h: bool


# --------------------------------------------------------------------------------------------
# kernels (every one over the particles, writing only particle i)
# --------------------------------------------------------------------------------------------
@njit(cache=True, error_model="numpy", fastmath=True, parallel=True)
def _advance_density(rho, rho_from, drho, h, h_from, dt, kind, evolve_walls, floor, variable_h):
    """ρ = ρ_from + dt·ρ̇ (fluid, and walls that integrate their density, clamped ≥ floor);
    h likewise if variable."""
    for i in prange(rho.size):
        if kind[i] == FLUID:
            rho[i] = rho_from[i] + dt * drho[i]
            if variable_h:
                h[i] = h_from[i] * (1.0 - dt * drho[i] / (2.0 * rho_from[i]))
        elif evolve_walls:
            rho[i] = max(rho_from[i] + dt * drho[i], floor)


@njit(cache=True, error_model="numpy", fastmath=True, parallel=True)
def _kick(v, v_from, acc, dt, kind, like):
    """v = v_from + dt·a for fluid particles."""
    for i in prange(v.shape[0]):
        if kind[i] == FLUID:
            set_row(v, i, vadd(row(v_from, i, like), vscale(dt, row(acc, i, like))))


@njit(cache=True, error_model="numpy", fastmath=True, parallel=True)
def _drift(x, x_from, v, dx_xsph, dt, kind, like):
    """x = x_from + dt·(v + δx_XSPH) for fluid particles (``dx_xsph`` empty: no XSPH)."""
    xsph = dx_xsph.shape[0] > 0
    for i in prange(x.shape[0]):
        if kind[i] == FLUID:
            u = row(v, i, like)
            if xsph:
                u = vadd(u, row(dx_xsph, i, like))
            set_row(x, i, vadd(row(x_from, i, like), vscale(dt, u)))


@njit(cache=True, error_model="numpy", fastmath=True, parallel=True)
def _symplectic_density(rho, rho_from, drho, h, h_from, dt, kind, evolve_walls, floor, variable_h):
    """ρ^(n+1) = ρ^n(2 − ε)/(2 + ε), ε = −(ρ̇/ρ)^(n+½)Δt (DualSPHysics' symplectic update)."""
    for i in prange(rho.size):
        if kind[i] == FLUID or evolve_walls:
            eps = -drho[i] / rho[i] * dt
            new = rho_from[i] * (2.0 - eps) / (2.0 + eps)
            if kind[i] == FLUID:
                if variable_h:
                    h[i] = h_from[i] * (new / rho_from[i]) ** -0.5
                rho[i] = new
            else:
                rho[i] = max(new, floor)


@njit(cache=True, error_model="numpy", fastmath=True, parallel=True)
def _leapfrog_predict(v, rho, h, v_half, rho_half, h_half, acc, drho, half, kind, evolve_walls,
                      floor, variable_h, like):
    """Keep the half-step values (v, ρ, h → *_half) and predict those at t^n from them:
    v = v_half + half·a, ρ likewise — one pass over the particles instead of five."""
    for i in prange(rho.size):
        v_i = row(v, i, like)
        r = rho[i]
        set_row(v_half, i, v_i)
        rho_half[i] = r
        if kind[i] == FLUID:
            set_row(v, i, vadd(v_i, vscale(half, row(acc, i, like))))
            rho[i] = r + half * drho[i]
            if variable_h:
                h_half[i] = h[i]
                h[i] = h_half[i] * (1.0 - half * drho[i] / (2.0 * r))
        else:
            if variable_h:
                h_half[i] = h[i]
            if evolve_walls:
                rho[i] = max(r + half * drho[i], floor)


@njit(cache=True, error_model="numpy", fastmath=True, parallel=True)
def _leapfrog_finish(x, v, rho, h, v_from, rho_from, h_from, acc, drho, dx_xsph, kick, dt, kind,
                     evolve_walls, floor, variable_h, like):
    """Kick and drift in one pass: v = v_from + kick·a, ρ = ρ_from + kick·ρ̇ (h likewise),
    x += dt·(v + δx_XSPH) for fluid; walls that integrate their density clamped ≥ floor.
    ``*_from`` may be the arrays being updated (first step): each element is read before it
    is written.  ``dx_xsph`` empty: no XSPH."""
    xsph = dx_xsph.shape[0] > 0
    for i in prange(rho.size):
        if kind[i] == FLUID:
            r = rho_from[i]
            u = vadd(row(v_from, i, like), vscale(kick, row(acc, i, like)))
            set_row(v, i, u)
            if variable_h:
                h[i] = h_from[i] * (1.0 - kick * drho[i] / (2.0 * r))
            rho[i] = r + kick * drho[i]
            if xsph:
                u = vadd(u, row(dx_xsph, i, like))
            set_row(x, i, vadd(row(x, i, like), vscale(dt, u)))
        elif evolve_walls:
            rho[i] = max(rho_from[i] + kick * drho[i], floor)


# --------------------------------------------------------------------------------------------
class IntegratorState:
    """Base of the integrators' states: the per-particle fields (first axis N) that follow
    the particles when they are re-sorted or removed, and the scalars; a checkpoint stores
    both by name."""

    PER_PARTICLE: tuple[str, ...] = ()
    SCALARS: tuple[str, ...] = ()
    DOF: tuple[str, ...] = ()  # arrays of a coupled motion's state (not per particle)

    def per_particle(self, particles) -> list[np.ndarray]:
        """The per-particle arrays, each once (a field that is an alias of a particle array,
        such as ``h_half`` when h is constant, is left out: it moves with the particles)."""
        own = particles.arrays()
        return [a for a in (getattr(self, name) for name in self.PER_PARTICLE)
                if len(a) and not any(a is b for b in own)]

    def keep(self, indices: np.ndarray, particles) -> None:
        """Keep only the particles ``indices`` (call before the particles themselves keep
        them: aliases of particle arrays are re-pointed afterwards by :meth:`relink`)."""
        own = particles.arrays()
        for name in self.PER_PARTICLE:
            a = getattr(self, name)
            if len(a) and not any(a is b for b in own):
                setattr(self, name, np.ascontiguousarray(a[indices]))

    def relink(self, particles) -> None:
        """Point the fields that alias particle arrays at the particles' current arrays."""

    def restarted(self) -> "IntegratorState":
        """The same arrays with the scalars as ``init`` sets them: the state before a first
        step (what the warm-up leaves behind, without a second set of arrays)."""
        return replace(self, **{f.name: f.default for f in fields(self) if f.name in self.SCALARS})


@dataclass
class LeapfrogState(IntegratorState):
    """The leap-frog's state between steps.

    v_half : (N, dim) float64 — v^(n−½) [m/s] (after a step the particles hold it in ``v``)
    rho_half : (N,) float64 — ρ^(n−½) [kg/m³]
    h_half : (N,) float64 — h^(n−½) [m]; with constant h the particles' ``h`` itself
    dt_prev : float — the last step [s]
    started : bool — a first step has been taken (the predict sub-step is skipped before)
    variable_h : bool — whether ``h_half`` is its own array
    qd_half : (dofs,) float64 — a coupled motion's q'^(n−½) (empty without one)
    """

    v_half: np.ndarray
    rho_half: np.ndarray
    h_half: np.ndarray
    dt_prev: float = 0.0
    started: bool = False
    variable_h: bool = False
    qd_half: np.ndarray = field(default_factory=lambda: np.zeros(0))

    PER_PARTICLE = ("v_half", "rho_half", "h_half")
    SCALARS = ("dt_prev", "started")
    DOF = ("qd_half",)

    def relink(self, particles) -> None:
        if not self.variable_h:
            self.h_half = particles.h


@dataclass
class SymplecticState(IntegratorState):
    """The symplectic scheme's state: the values at t^n that the corrector starts from.

    x_n : (N, dim) float64 [m];  v_n : (N, dim) float64 [m/s];  rho_n : (N,) float64 [kg/m³];
    h_n : (N,) float64 [m];  q_n, qd_n : (dofs,) float64 — a coupled motion's q^n, q'^n (empty
    without one)
    """

    x_n: np.ndarray
    v_n: np.ndarray
    rho_n: np.ndarray
    h_n: np.ndarray
    q_n: np.ndarray = field(default_factory=lambda: np.zeros(0))
    qd_n: np.ndarray = field(default_factory=lambda: np.zeros(0))

    PER_PARTICLE = ("x_n", "v_n", "rho_n", "h_n")
    DOF = ("q_n", "qd_n")


class Leapfrog:
    """Leap-frog of Liu & Liu (2003); see the module docstring."""

    name = "leapfrog"
    State = LeapfrogState

    def __init__(self, options: IntegratorOptions):
        self.options = options

    def init(self, particles) -> LeapfrogState:
        n, dim = particles.x.shape
        variable = self.options.variable_h
        return LeapfrogState(np.zeros((n, dim)), np.zeros(n), np.zeros(n) if variable else particles.h,
                             variable_h=variable)

    def step(self, state: LeapfrogState, particles, system, t: float, dt: float | None = None) -> float:
        o = self.options
        s = particles
        like = space(s.dim)
        dofs = getattr(system, "dofs", None)
        if dofs is not None and state.qd_half.shape != dofs.qd.shape:
            state.qd_half = np.zeros_like(dofs.qd)
        if state.started:
            # predict: s.v, s.rho hold the half-step values: keep them, predict the values at t^n
            last = system.last_rates()
            _leapfrog_predict(s.v, s.rho, s.h, state.v_half, state.rho_half, state.h_half, last.acc, last.drho,
                              0.5 * state.dt_prev, s.kind, o.evolve_walls, o.density_floor, o.variable_h, like)
            if dofs is not None:
                state.qd_half[:] = dofs.qd
                dofs.qd[:] = state.qd_half + 0.5 * state.dt_prev * dofs.qdd
        # evaluate
        rates = system.rates(t, state.per_particle(s))
        if dt is None:
            dt = system.time_step()
        # kick and drift
        if state.started:
            kick = 0.5 * (state.dt_prev + dt)
            v_from, rho_from, h_from = state.v_half, state.rho_half, state.h_half
        else:
            kick = 0.5 * dt
            v_from, rho_from, h_from = s.v, s.rho, s.h
        _leapfrog_finish(s.x, s.v, s.rho, s.h, v_from, rho_from, h_from, rates.acc, rates.drho, rates.dx_xsph,
                         kick, dt, s.kind, o.evolve_walls, o.density_floor, o.variable_h, like)
        if dofs is not None:
            qd_from = state.qd_half if state.started else dofs.qd
            dofs.qd[:] = qd_from + kick * dofs.qdd
            dofs.q[:] = dofs.q + dt * dofs.qd
            dofs.constrain(t + dt)
        state.dt_prev = dt
        state.started = True
        return dt


class Symplectic:
    """Symplectic predictor–corrector (DualSPHysics form); see the module docstring."""

    name = "symplectic"
    State = SymplecticState

    def __init__(self, options: IntegratorOptions):
        self.options = options

    def init(self, particles) -> SymplecticState:
        n, dim = particles.x.shape
        return SymplecticState(np.zeros((n, dim)), np.zeros((n, dim)), np.zeros(n), np.zeros(n))

    def step(self, state: SymplecticState, particles, system, t: float, dt: float | None = None) -> float:
        o = self.options
        s = particles
        like = space(s.dim)
        dofs = getattr(system, "dofs", None)
        # evaluate at t^n
        rates = system.rates(t, state.per_particle(s))
        if dt is None:
            dt = system.time_step()
        if dofs is not None:  # predict the coupled motion to t^(n+½) as the particles
            state.q_n = dofs.q.copy()
            state.qd_n = dofs.qd.copy()
            dofs.q[:] = state.q_n + 0.5 * dt * state.qd_n
            dofs.qd[:] = state.qd_n + 0.5 * dt * dofs.qdd
        # predict to t^(n+½)
        state.x_n[:] = s.x
        state.v_n[:] = s.v
        state.rho_n[:] = s.rho
        state.h_n[:] = s.h
        _drift(s.x, state.x_n, s.v, rates.dx_xsph, 0.5 * dt, s.kind, like)
        _kick(s.v, state.v_n, rates.acc, 0.5 * dt, s.kind, like)
        _advance_density(s.rho, state.rho_n, rates.drho, s.h, state.h_n, 0.5 * dt, s.kind, o.evolve_walls,
                         o.density_floor, o.variable_h)
        # evaluate at t^(n+½)
        rates = system.rates(t + 0.5 * dt, state.per_particle(s))
        # correct
        _kick(s.v, state.v_n, rates.acc, dt, s.kind, like)
        _symplectic_density(s.rho, state.rho_n, rates.drho, s.h, state.h_n, dt, s.kind, o.evolve_walls,
                            o.density_floor, o.variable_h)
        _drift(s.x, s.x, s.v, rates.dx_xsph, 0.5 * dt, s.kind, like)
        if dofs is not None:
            dofs.qd[:] = state.qd_n + dt * dofs.qdd
            dofs.q[:] = dofs.q + 0.5 * dt * dofs.qd
            dofs.constrain(t + dt)
        return dt


INTEGRATORS = {"leapfrog": Leapfrog, "symplectic": Symplectic}


def state_fields(state: IntegratorState) -> tuple[dict[str, np.ndarray], dict]:
    """(per-particle arrays, scalars) of an integrator state, by field name (checkpoints)."""
    arrays = {f.name: getattr(state, f.name) for f in fields(state) if f.name in state.PER_PARTICLE + state.DOF}
    scalars = {name: getattr(state, name) for name in state.SCALARS}
    return arrays, scalars
