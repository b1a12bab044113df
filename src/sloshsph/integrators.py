"""Time integrators.  Each advances an :class:`~sloshsph.engine.Engine` by one step.

Leap-frog (Liu & Liu 2003, §4.5; one rate evaluation per step)::

    predict   v^n = v^(n−½) + ½Δt_(n−1)·a^(n−1),   ρ^n likewise       (skipped at n = 0)
    evaluate  a^n, (dρ/dt)^n at (x^n, v^n, ρ^n);  Δt_n from them
    kick      v^(n+½) = v^(n−½) + ½(Δt_(n−1) + Δt_n)·a^n              (n = 0: v^0 + ½Δt_0·a^0)
    drift     x^(n+1) = x^n + Δt_n·(v^(n+½) + δx_XSPH)

Symplectic predictor–corrector (position Verlet in the form DualSPHysics uses; two rate
evaluations per step)::

    evaluate  a^n at (x^n, v^n, ρ^n);  Δt from them
    predict   x^(n+½) = x^n + ½Δt·(v^n + δx_XSPH),  v^(n+½) = v^n + ½Δt·a^n,  ρ^(n+½) = ρ^n + ½Δt·ρ̇^n
    evaluate  a^(n+½), ρ̇^(n+½)
    correct   v^(n+1) = v^n + Δt·a^(n+½),   ρ^(n+1) = ρ^n·(2 − ε)/(2 + ε),  ε = −(ρ̇/ρ)^(n+½)·Δt,
              x^(n+1) = x^(n+½) + ½Δt·(v^(n+1) + δx_XSPH)

Only fluid particles move under the rates; wall particles are placed by the engine at each
stage time.  Dynamic walls integrate their density and keep it ≥ ρ0.  With variable h,
``dh/dt = −h/(2ρ)·dρ/dt`` (Liu & Liu 2003) is integrated with the density.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .state import FLUID


@njit(cache=True, error_model="numpy", fastmath=True, parallel=True)
def _advance_density(rho, rho_from, drho, h, h_from, dt, kind, dynamic_walls, rho0, variable_h):
    """ρ = ρ_from + dt·ρ̇ (fluid, and dynamic walls clamped ≥ ρ0); h likewise if variable."""
    for i in prange(rho.size):
        if kind[i] == FLUID:
            rho[i] = rho_from[i] + dt * drho[i]
            if variable_h:
                h[i] = h_from[i] * (1.0 - dt * drho[i] / (2.0 * rho_from[i]))
        elif dynamic_walls:
            rho[i] = max(rho_from[i] + dt * drho[i], rho0)


@njit(cache=True, error_model="numpy", fastmath=True, parallel=True)
def _kick(v, v_from, acc, dt, kind):
    """v = v_from + dt·a for fluid particles."""
    for i in prange(v.shape[0]):
        if kind[i] == FLUID:
            v[i, 0] = v_from[i, 0] + dt * acc[i, 0]
            v[i, 1] = v_from[i, 1] + dt * acc[i, 1]


@njit(cache=True, error_model="numpy", fastmath=True, parallel=True)
def _drift(x, x_from, v, dx_xsph, dt, kind):
    """x = x_from + dt·(v + δx_XSPH) for fluid particles (``dx_xsph`` empty: no XSPH)."""
    xsph = dx_xsph.shape[0] > 0
    for i in prange(x.shape[0]):
        if kind[i] == FLUID:
            ux = v[i, 0]
            uy = v[i, 1]
            if xsph:
                ux += dx_xsph[i, 0]
                uy += dx_xsph[i, 1]
            x[i, 0] = x_from[i, 0] + dt * ux
            x[i, 1] = x_from[i, 1] + dt * uy


@njit(cache=True, error_model="numpy", fastmath=True, parallel=True)
def _symplectic_density(rho, rho_from, drho, h, h_from, dt, kind, dynamic_walls, rho0, variable_h):
    """ρ^(n+1) = ρ^n(2 − ε)/(2 + ε), ε = −(ρ̇/ρ)^(n+½)Δt (DualSPHysics' symplectic update)."""
    for i in prange(rho.size):
        if kind[i] == FLUID or dynamic_walls:
            eps = -drho[i] / rho[i] * dt
            new = rho_from[i] * (2.0 - eps) / (2.0 + eps)
            if kind[i] == FLUID:
                if variable_h:
                    h[i] = h_from[i] * (new / rho_from[i]) ** -0.5
                rho[i] = new
            else:
                rho[i] = max(new, rho0)


@njit(cache=True, error_model="numpy", fastmath=True, parallel=True)
def _leapfrog_predict(v, rho, h, v_half, rho_half, h_half, acc, drho, half, kind, dynamic_walls,
                      rho0, variable_h):
    """Keep the half-step values (v, ρ, h → *_half) and predict those at t^n from them:
    v = v_half + half·a, ρ likewise — one pass over the particles instead of five."""
    for i in prange(rho.size):
        vx, vy, r = v[i, 0], v[i, 1], rho[i]
        v_half[i, 0] = vx
        v_half[i, 1] = vy
        rho_half[i] = r
        if kind[i] == FLUID:
            v[i, 0] = vx + half * acc[i, 0]
            v[i, 1] = vy + half * acc[i, 1]
            rho[i] = r + half * drho[i]
            if variable_h:
                h_half[i] = h[i]
                h[i] = h_half[i] * (1.0 - half * drho[i] / (2.0 * r))
        else:
            if variable_h:
                h_half[i] = h[i]
            if dynamic_walls:
                rho[i] = max(r + half * drho[i], rho0)


@njit(cache=True, error_model="numpy", fastmath=True, parallel=True)
def _leapfrog_finish(x, v, rho, h, v_from, rho_from, h_from, acc, drho, dx_xsph, kick, dt, kind,
                     dynamic_walls, rho0, variable_h):
    """Kick and drift in one pass: v = v_from + kick·a, ρ = ρ_from + kick·ρ̇ (h likewise),
    x += dt·(v + δx_XSPH) for fluid; dynamic walls' density clamped ≥ ρ0.  ``*_from`` may be
    the arrays being updated (first step): each element is read before it is written.
    ``dx_xsph`` empty: no XSPH."""
    xsph = dx_xsph.shape[0] > 0
    for i in prange(rho.size):
        if kind[i] == FLUID:
            r = rho_from[i]
            vx = v_from[i, 0] + kick * acc[i, 0]
            vy = v_from[i, 1] + kick * acc[i, 1]
            v[i, 0] = vx
            v[i, 1] = vy
            if variable_h:
                h[i] = h_from[i] * (1.0 - kick * drho[i] / (2.0 * r))
            rho[i] = r + kick * drho[i]
            if xsph:
                vx += dx_xsph[i, 0]
                vy += dx_xsph[i, 1]
            x[i, 0] += dt * vx
            x[i, 1] += dt * vy
        elif dynamic_walls:
            rho[i] = max(rho_from[i] + kick * drho[i], rho0)


class Leapfrog:
    """Leap-frog of Liu & Liu (2003); see the module docstring."""

    def __init__(self, engine):
        self.engine = engine
        n = engine.state.n
        self.v_half = np.zeros((n, 2))
        self.rho_half = np.zeros(n)
        # h at the half step only when h varies (otherwise h itself, never written)
        self.variable_h = engine.case.sph.variable_h
        self.per_particle = ("v_half", "rho_half", "h_half") if self.variable_h else ("v_half", "rho_half")
        self.h_half = np.zeros(n) if self.variable_h else engine.state.h
        self.dt_prev = 0.0
        self.started = False
        engine.integrator = self

    def step(self, t: float) -> float:
        e = self.engine
        s = e.state
        dyn, rho0, var_h = e.boundary.dynamic_density, e.rho0, e.case.sph.variable_h
        if self.started:
            # s.v, s.rho hold the half-step values: keep them, predict the values at t^n
            _leapfrog_predict(s.v, s.rho, s.h, self.v_half, self.rho_half, self.h_half, e.acc, e.drho,
                              0.5 * self.dt_prev, s.kind, dyn, rho0, var_h)
        e.place_walls(t)
        e.evaluate()
        s = e.state  # evaluate may have re-sorted the arrays
        dt = e.time_step()
        if self.started:
            kick = 0.5 * (self.dt_prev + dt)
            v_from, rho_from, h_from = self.v_half, self.rho_half, self.h_half
        else:
            kick = 0.5 * dt
            v_from, rho_from, h_from = s.v, s.rho, s.h
        _leapfrog_finish(s.x, s.v, s.rho, s.h, v_from, rho_from, h_from, e.acc, e.drho, e.dx_xsph,
                         kick, dt, s.kind, dyn, rho0, var_h)
        self.dt_prev = dt
        self.started = True
        return dt


class Symplectic:
    """Symplectic predictor–corrector (DualSPHysics form); see the module docstring."""

    per_particle = ("x_n", "v_n", "rho_n", "h_n")

    def __init__(self, engine):
        self.engine = engine
        n = engine.state.n
        self.x_n = np.zeros((n, 2))
        self.v_n = np.zeros((n, 2))
        self.rho_n = np.zeros(n)
        self.h_n = np.zeros(n)
        engine.integrator = self

    def step(self, t: float) -> float:
        e = self.engine
        dyn, rho0, var_h = e.boundary.dynamic_density, e.rho0, e.case.sph.variable_h
        e.place_walls(t)
        e.evaluate()
        dt = e.time_step()
        s = e.state
        self.x_n[:] = s.x
        self.v_n[:] = s.v
        self.rho_n[:] = s.rho
        self.h_n[:] = s.h
        _drift(s.x, self.x_n, s.v, e.dx_xsph, 0.5 * dt, s.kind)
        _kick(s.v, self.v_n, e.acc, 0.5 * dt, s.kind)
        _advance_density(s.rho, self.rho_n, e.drho, s.h, self.h_n, 0.5 * dt, s.kind, dyn, rho0, var_h)
        e.place_walls(t + 0.5 * dt)
        e.evaluate()
        s = e.state
        _kick(s.v, self.v_n, e.acc, dt, s.kind)
        _symplectic_density(s.rho, self.rho_n, e.drho, s.h, self.h_n, dt, s.kind, dyn, rho0, var_h)
        _drift(s.x, s.x, s.v, e.dx_xsph, 0.5 * dt, s.kind)
        return dt


INTEGRATORS = {"leapfrog": Leapfrog, "symplectic": Symplectic}
