"""The production pair loop (each pair once, coloured strips) against the gather form (each
particle sums over all its neighbours), on real states of several cases and options — and the
wall loads (the force of the fluid on each wall particle) that the pair loop, the gather form
and the force series of forces.csv (``Engine.wall_loads``) each compute from the same pair
functions.

They evaluate the same terms; only the order of the floating-point sums differs, so they
agree to round-off: tolerance 1e-9 of the largest magnitude of each quantity (sums of ~30
terms in float64, with fastmath reassociation)."""

import numpy as np
import pytest

from sloshsph.engine import Engine
from sloshsph.physics.rates import compute_rates, compute_rates_gather
from sloshsph.setup import resolve_case
from sloshsph.simulation import build_parts

CASES = [
    ("dam-break-koshizuka", []),
    ("dam-break-koshizuka", ["sph.boundary='dynamic'", "sph.xsph=0.5"]),
    ("dam-break-koshizuka", ["sph.boundary='lennard_jones'", "sph.wall_pressure='zero'",
                             "sph.density_diffusion.type='molteni'"]),
    ("dam-break-koshizuka", ["sph.boundary='adami'", "sph.kernel='cubic_spline'"]),
    ("dam-break-koshizuka", ["sph.kernel='gaussian'", "sph.variable_h=true", "sph.symmetrization='max'"]),
    ("dam-break-koshizuka", ["sph.riemann.type='low_dissipation'", "sph.density_diffusion.type='none'"]),
    ("kishev-2006", ["sph.riemann.type='full'", "sph.boundary='dynamic'"]),
    ("dam-break-koshizuka", ["sph.density_diffusion.type='antuono'", "sph.kernel_gradient_correction='consistent'"]),
    ("kishev-2006-baffle-0.1", ["sph.kernel_gradient_correction='conservative'", "sph.riemann.type='low_dissipation'"]),
    ("cavity", []),
    ("kishev-2006", []),
    ("kishev-2006-baffle-0.1", ["sph.boundary='dynamic'"]),
]


def _both(engine: Engine):
    s, r = engine.particles, engine.rates_now
    args = (s.x, s.v, engine.viscous_velocity(), s.rho, s.p, r.c, s.m, s.h, s.kind, engine.grid,
            engine.constants, engine.gravity, engine.params.law)
    n, dim = s.n, s.dim
    out = []
    for fn in (compute_rates, compute_rates_gather):
        # without XSPH the correction array is empty (the engine allocates none)
        xsph = np.full((n, dim) if engine.case.sph.xsph > 0 else (0, dim), np.nan)
        res = [np.full((n, dim), np.nan), np.full(n, np.nan), xsph, np.full(n, np.nan), np.full((n, dim), np.nan)]
        fn(*args, *res[:4], load=res[4])
        out.append(res)
    return out


def _close(a, b, label):
    assert np.all(np.isfinite(a)), label
    scale = max(np.max(np.abs(b)), 1e-30)
    assert np.max(np.abs(a - b)) <= 1e-9 * scale, label


@pytest.mark.parametrize("name,overrides", CASES)
def test_pair_loop_equals_gather(name, overrides):
    case = resolve_case(name, ["output.snapshots=false", "output.plots=false", *overrides], dx=None)
    parts = build_parts(case)
    engine = parts.engine
    t = 0.0
    for _ in range(30):  # a moving, disordered state (and one re-sort by cell)
        t += parts.integrator.step(parts.state, engine.particles, engine, t)
    engine.evaluate()
    pair, gather = _both(engine)
    for a, b, label in zip(pair, gather, ["acc", "drho", "xsph", "mu_max", "load"]):
        if label == "xsph" and case.sph.xsph == 0:
            assert a.size == 0
            continue
        _close(a, b, label)
    # the force series sampled for forces.csv: the same loads, from its own gather pass
    series = engine.wall_loads(np.full_like(pair[4], np.nan))
    _close(series, gather[4], "wall_loads")
    # and the rates and loads are not trivially zero
    walls = engine.particles.kind != 0
    assert np.max(np.abs(pair[1])) > 0 and np.max(np.abs(pair[4][walls])) > 0
    assert np.all(pair[4][~walls] == 0)


def test_loads_at_every_stage_sum_to_the_force_on_the_tank():
    """An engine made with ``loads=True`` leaves the wall loads of every evaluation in
    ``rates.load``; summed per body they equal the forces.csv series taken at the same state
    (round-off: 1e-9 of the largest component)."""
    case = resolve_case("kishev-2006-baffle-0.1", ["output.snapshots=false"])
    parts = build_parts(case)
    engine = parts.engine
    assert engine.rates_now.load.size == 0  # off by default: no cost
    loaded = Engine(case, loads=True)
    loaded.evaluate()
    per_body = loaded.body_loads(loaded.rates_now.load)
    series = loaded.body_loads(loaded.wall_loads(np.zeros_like(loaded.rates_now.load)))
    assert per_body.shape == (2, 3)  # the tank and the baffle: Fx, Fy, Mz
    assert np.max(np.abs(per_body - series)) <= 1e-9 * np.max(np.abs(series))
    # the still water's weight rests on the tank's floor: Fy ≈ −ρ·g·area (per metre of depth),
    # to 5 % (the wall's kernel deficiency and the baffle's share)
    d = case.derived
    area = case.tank.width * case.fill[0].depth
    assert abs(per_body[:, 1].sum() / (-d.rho0 * d.g * area) - 1) < 0.05
