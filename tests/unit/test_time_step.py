"""The adaptive time step from the pair loop's two maxima (uniform h) against the per-particle
formula of Monaghan (1992), CFL·min(sqrt(h/|a|), h/(c + μ_max)), evaluated by ``adaptive_dt``
from a full μ_max array on the same state.  Exact: min of h/x over particles equals h/max x in
floating point (rounding is monotone); tolerance 1e-15 relative covers the one rounding of
|a| that fused multiply-adds may change."""

import numpy as np
import pytest

from sloshsph.engine import Engine, adaptive_dt
from sloshsph.physics.rates import compute_rates
from sloshsph.setup import resolve_case
from sloshsph.simulation import build_parts


@pytest.mark.parametrize("name, overrides", [
    ("benchmark-dam-break", ["particles.dx=0.04"]),
    ("kishev-2006", []),                         # moving tank, Coulomb walls, laminar viscosity
    ("dam-break-koshizuka", ["sph.boundary='lennard_jones'"]),
])
def test_folded_time_step_equals_the_per_particle_minimum(name, overrides):
    case = resolve_case(name, ["output.snapshots=false", "output.plots=false", *overrides])
    parts = build_parts(case)
    e = parts.engine
    assert e._fold_dt and e.rates_now.mu_max.size == 0  # uniform h: no μ_max array
    t = 0.0
    for _ in range(40):  # a moving state with approaching pairs
        t += parts.integrator.step(parts.state, e.particles, e, t)
    e.evaluate()
    folded = e.time_step()
    s, r = e.particles, e.rates_now
    mu = np.zeros(s.n)
    acc, drho = np.zeros_like(r.acc), np.zeros_like(r.drho)
    compute_rates(s.x, s.v, e.viscous_velocity(), s.rho, s.p, r.c, s.m, s.h, s.kind, e.grid, e.constants,
                  e.gravity, case.derived.law, acc, drho, r.dx_xsph.copy(), mu, work=np.zeros((s.n, 2)))
    assert np.max(mu) > 0  # pairs approach: the viscous limit is not trivial
    reference = adaptive_dt(acc, s.h, r.c, mu, s.kind, case.time.cfl, case.derived.nu)
    assert folded == pytest.approx(reference, rel=1e-15)


def test_variable_h_keeps_the_per_particle_array():
    e = Engine(resolve_case("dam-break-koshizuka", ["sph.variable_h=true"]))
    assert not e._fold_dt and e.rates_now.mu_max.size == e.particles.n
