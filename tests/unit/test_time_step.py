"""The adaptive time step from the pair loop's two maxima (uniform h) against the per-particle
formula of Monaghan (1992), CFL·min(sqrt(h/|a|), h/(c + μ_max)), evaluated by ``adaptive_dt``
from a full μ_max array on the same state.  Exact: min of h/x over particles equals h/max x in
floating point (rounding is monotone); tolerance 1e-15 relative covers the one rounding of
|a| that fused multiply-adds may change."""

import numpy as np
import pytest

from sloshsph.config import resolve_case
from sloshsph.engine import Engine, adaptive_dt
from sloshsph.integrators import INTEGRATORS
from sloshsph.physics.rates import compute_rates


@pytest.mark.parametrize("name, overrides", [
    ("benchmark-dam-break", ["particles.dx=0.04"]),
    ("kishev-2006", []),                         # moving tank, Coulomb walls, laminar viscosity
    ("dam-break-koshizuka", ["sph.boundary='lennard_jones'"]),
])
def test_folded_time_step_equals_the_per_particle_minimum(name, overrides):
    case = resolve_case(name, ["output.snapshots=false", "output.plots=false", *overrides])
    e = Engine(case)
    assert e._fold_dt and e.mu_max.size == 0  # uniform h: no μ_max array
    integrator = INTEGRATORS[case.time.integrator](e)
    t = 0.0
    for _ in range(40):  # a moving state with approaching pairs
        t += integrator.step(t)
    e.evaluate()
    folded = e.time_step()
    s = e.state
    sph = case.sph
    mu = np.zeros(s.n)
    acc, drho = np.zeros_like(e.acc), np.zeros_like(e.drho)
    compute_rates(s.x, s.v, e.v_visc, s.rho, s.p, e.c, s.m, s.h, s.kind, *e.grid.arrays(),
                  e.kernel.kid, e.kernel.support, sph.symmetrization == "max",
                  sph.artificial_viscosity.alpha, sph.artificial_viscosity.beta, e.nu,
                  sph.xsph, e.diffusion, e.delta, e.c0, e.rho0, e.b, e.gamma, e.gx, e.gy,
                  e.boundary.mode, e.wall_strength, e.wall_r0, e.lj_p1, e.lj_p2,
                  acc, drho, e.dx_xsph.copy(), mu, work=np.zeros((s.n, 2)))
    assert np.max(mu) > 0  # pairs approach: the viscous limit is not trivial
    reference = adaptive_dt(acc, s.h, e.c, mu, s.kind, case.time.cfl, e.nu)
    assert folded == pytest.approx(reference, rel=1e-15)


def test_variable_h_keeps_the_per_particle_array():
    e = Engine(resolve_case("dam-break-koshizuka", ["sph.variable_h=true"]))
    assert not e._fold_dt and e.mu_max.size == e.state.n
