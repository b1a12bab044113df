"""The production pair loop (each pair once, coloured strips) against the gather form (each
particle sums over all its neighbours), on real states of several cases and options.

Both evaluate the same terms; only the order of the floating-point sums differs, so the
rates agree to round-off: tolerance 1e-9 of the largest magnitude of each rate (sums of ~30
terms in float64, with fastmath reassociation)."""

import numpy as np
import pytest

from sloshsph.config import resolve_case
from sloshsph.engine import Engine
from sloshsph.integrators import INTEGRATORS
from sloshsph.physics.rates import compute_rates, compute_rates_gather

CASES = [
    ("dam-break-koshizuka", []),
    ("dam-break-koshizuka", ["sph.boundary='dynamic'", "sph.xsph=0.5"]),
    ("dam-break-koshizuka", ["sph.boundary='lennard_jones'", "sph.wall_pressure='zero'",
                             "sph.density_diffusion.type='molteni'"]),
    ("dam-break-koshizuka", ["sph.boundary='adami'", "sph.kernel='cubic_spline'"]),
    ("dam-break-koshizuka", ["sph.kernel='gaussian'", "sph.variable_h=true", "sph.symmetrization='max'"]),
    ("cavity", []),
    ("kishev-2006", []),
]


def _both(engine):
    s = engine.state
    e = engine
    sph = e.case.sph
    args = (s.x, s.v, e.v_visc, s.rho, s.p, e.c, s.m, s.h, s.kind, *e.grid.arrays(),
            e.kernel.kid, e.kernel.support, sph.symmetrization == "max",
            sph.artificial_viscosity.alpha, sph.artificial_viscosity.beta, e.nu,
            sph.xsph, e.diffusion, e.delta, e.c0, e.rho0, e.b, e.gamma,
            e.gx, e.gy, e.boundary.mode, e.wall_strength, e.wall_r0, e.lj_p1, e.lj_p2)
    n = s.n
    out = []
    for fn in (compute_rates, compute_rates_gather):
        # without XSPH the correction array is empty (the engine allocates none)
        xsph = np.full((n, 2) if sph.xsph > 0 else (0, 2), np.nan)
        res = [np.full((n, 2), np.nan), np.full(n, np.nan), xsph, np.full(n, np.nan)]
        fn(*args, *res)
        out.append(res)
    return out


@pytest.mark.parametrize("name,overrides", CASES)
def test_pair_loop_equals_gather(name, overrides):
    case = resolve_case(name, ["output.snapshots=false", "output.plots=false", *overrides], dx=None)
    engine = Engine(case)
    integrator = INTEGRATORS[case.time.integrator](engine)
    t = 0.0
    for _ in range(30):  # a moving, disordered state (and one re-sort by cell)
        t += integrator.step(t)
    engine.evaluate()
    pair, gather = _both(engine)
    for a, b, label in zip(pair, gather, ["acc", "drho", "xsph", "mu_max"]):
        if label == "xsph" and case.sph.xsph == 0:
            assert a.size == 0
            continue
        assert np.all(np.isfinite(a)), label
        scale = max(np.max(np.abs(b)), 1e-30)
        assert np.max(np.abs(a - b)) <= 1e-9 * scale, label
    # and the rates are not trivially zero
    assert np.max(np.abs(pair[1])) > 0
