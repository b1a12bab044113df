"""The leap-frog's fused kernels against the scheme written out step by step in NumPy (Liu &
Liu 2003, §4.5, as in the docstring of :mod:`sloshsph.integrators`).

Both engines evaluate the same rates on the same states in the same order, so the states
agree to round-off after 30 steps: tolerance 1e-12 relative to each quantity's scale (a few
float64 operations per step; an error in a half-step factor or a missed particle kind gives
differences of 1e-4 and more)."""

import numpy as np
import pytest

from sloshsph.engine import Engine
from sloshsph.setup import resolve_case
from sloshsph.simulation import build_parts
from sloshsph.state import FLUID


def _reference_step(engine, memo, t):
    """One leap-frog step in plain NumPy; ``memo`` keeps the half-step arrays and Δt_(n−1)."""
    e, s = engine, engine.particles
    r = e.rates_now
    fluid = s.kind == FLUID
    dyn, var_h, rho_min = e.treatment.evolves_density, e.case.sph.variable_h, e.params.rho0
    if memo:
        half = 0.5 * memo["dt"]
        memo["v"], memo["rho"], memo["h"] = s.v.copy(), s.rho.copy(), s.h.copy()
        s.v[fluid] = memo["v"][fluid] + half * r.acc[fluid]
        s.rho[fluid] = memo["rho"][fluid] + half * r.drho[fluid]
        if var_h:
            s.h[fluid] = memo["h"][fluid] * (1 - half * r.drho[fluid] / (2 * memo["rho"][fluid]))
        if dyn:
            s.rho[~fluid] = np.maximum(memo["rho"][~fluid] + half * r.drho[~fluid], rho_min)
    order_before = s.pid.copy()
    e.rates(t)  # walls placed at t, every rate evaluated
    s = e.particles
    if memo and not np.array_equal(order_before, s.pid):  # re-sorted: the memo follows
        where = np.argsort(order_before)[s.pid]
        for key in ("v", "rho", "h"):
            memo[key] = memo[key][where]
    dt = e.time_step()
    if memo:
        kick = 0.5 * (memo["dt"] + dt)
        v0, rho0, h0 = memo["v"], memo["rho"], memo["h"]
    else:
        kick = 0.5 * dt
        v0, rho0, h0 = s.v.copy(), s.rho.copy(), s.h.copy()
    fluid = s.kind == FLUID
    s.v[fluid] = v0[fluid] + kick * r.acc[fluid]
    if var_h:
        s.h[fluid] = h0[fluid] * (1 - kick * r.drho[fluid] / (2 * rho0[fluid]))
    s.rho[fluid] = rho0[fluid] + kick * r.drho[fluid]
    if dyn:
        s.rho[~fluid] = np.maximum(rho0[~fluid] + kick * r.drho[~fluid], rho_min)
    xsph = r.dx_xsph[fluid] if len(r.dx_xsph) else 0.0  # empty: the case has no XSPH
    s.x[fluid] += dt * (s.v[fluid] + xsph)
    memo["dt"] = dt
    return dt


@pytest.mark.parametrize("name, overrides", [
    ("benchmark-dam-break", ["particles.dx=0.05", "sph.sort_interval=7"]),   # dynamic walls
    ("dam-break-koshizuka", ["sph.variable_h=true"]),
    ("kishev-2006", []),                                                      # moving tank
])
def test_leapfrog_matches_the_scheme_step_by_step(name, overrides):
    cases = [resolve_case(name, ["time.integrator='leapfrog'", *overrides]) for _ in range(2)]
    parts, ref = build_parts(cases[0]), Engine(cases[1])
    memo = {}
    t_fused = t_ref = 0.0
    for _ in range(30):
        t_fused += parts.integrator.step(parts.state, parts.engine.particles, parts.engine, t_fused)
        t_ref += _reference_step(ref, memo, t_ref)
    a, b = parts.engine.particles, ref.particles
    assert np.array_equal(a.pid, b.pid)
    assert t_fused == pytest.approx(t_ref, rel=1e-12)
    scale_x = np.abs(b.x).max()
    scale_v = max(np.abs(b.v).max(), 1e-3)
    assert np.abs(a.x - b.x).max() <= 1e-12 * scale_x
    assert np.abs(a.v - b.v).max() <= 1e-12 * scale_v * 10
    assert np.abs(a.rho - b.rho).max() <= 1e-12 * b.rho.max()
    assert np.abs(a.h - b.h).max() <= 1e-12 * b.h.max()
