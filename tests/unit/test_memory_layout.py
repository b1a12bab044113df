"""In-place re-sort, absent arrays, and the copy-free tank tests against plain NumPy.

``permute_in_place`` must give exactly ``a[order]`` (a permutation moves values, no
arithmetic: tolerance zero) for every dtype and shape the particle state uses, without
replacing any array; the point-in-polygon / wall-distance kernels that replaced matplotlib's
``contains_points`` and NumPy's distance arrays must classify lattice points as those do.
"""

import numpy as np
import pytest
from matplotlib.path import Path as MplPath

from sloshsph.setup import resolve_case
from sloshsph.engine import Engine
from sloshsph.geometry import Tank
from sloshsph.state import permute_in_place


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_permute_in_place_equals_fancy_indexing(seed):
    rng = np.random.default_rng(seed)
    n = 5000
    order = rng.permutation(n).astype(np.int32)
    if seed == 2:  # a near-identity permutation, as between two re-sorts: short cycles
        order = np.arange(n, dtype=np.int32)
        for k in rng.integers(0, n - 3, 400):
            order[k], order[k + 3] = order[k + 3], order[k]
    arrays = [rng.normal(size=(n, 2)), rng.normal(size=n), rng.integers(0, 2, n).astype(np.int8),
              np.arange(n, dtype=np.int32), rng.integers(-1, 3, n).astype(np.int16),
              rng.random(n) < 0.5, np.zeros((0, 2))]
    expected = [a[order] if len(a) else a.copy() for a in arrays]
    pointers = [a.ctypes.data for a in arrays]
    permute_in_place(arrays, order)
    for a, e, ptr in zip(arrays, expected, pointers):
        assert a.ctypes.data == ptr  # the same memory: nothing was copied
        assert np.array_equal(a, e)


def test_permute_in_place_refuses_what_is_not_a_permutation():
    with pytest.raises(ValueError):
        permute_in_place([np.zeros(4)], np.arange(5, dtype=np.int32))
    for bad in ([0, 1, 1, 3], [0, 1, 2, 7], [1, 2, 0, -1]):
        a = np.arange(4.0)
        with pytest.raises(ValueError, match="not a permutation"):
            permute_in_place([a], np.array(bad, np.int32))
        assert np.array_equal(a, np.arange(4.0))  # untouched


def test_sort_by_cell_keeps_every_particle_and_alias():
    """A re-sort permutes all per-particle arrays together (the pid column follows) and keeps
    the leap-frog's h_half an alias of h (constant h)."""
    case = resolve_case("kishev-2006-baffle-0.1", ["output.snapshots=false", "output.plots=false"])
    from sloshsph.simulation import build_parts

    parts = build_parts(case)
    e, lf = parts.engine, parts.state
    t = 0.0
    for _ in range(5):
        t += parts.integrator.step(lf, e.particles, e, t)
    s = e.particles
    r = e.rates_now
    by_pid = {name: getattr(s, name)[np.argsort(s.pid)].copy() for name in ("x", "v", "rho", "kind", "body")}
    acc = r.acc[np.argsort(s.pid)].copy()
    v_half = lf.v_half[np.argsort(s.pid)].copy()
    rng = np.random.default_rng(3)
    s.x += rng.normal(scale=case.particles.dx, size=s.x.shape) * (s.kind == 0)[:, None]  # stir
    by_pid["x"] = s.x[np.argsort(s.pid)].copy()
    e.grid.build(s.x)
    e.sort_by_cell(lf.per_particle(s))
    assert lf.h_half is s.h
    assert len(s.v_slide) == 0 and len(r.dx_xsph) == s.n  # no sliding wall; XSPH on
    assert len(r.wall_acc) == (s.n if e.extrapolate_walls else 0)
    back = np.argsort(s.pid)
    for name, before in by_pid.items():
        assert np.array_equal(getattr(s, name)[back], before), name
    assert np.array_equal(r.acc[back], acc)
    assert np.array_equal(lf.v_half[back], v_half)  # the integrator's state followed
    cells = e.grid.cell_of
    assert np.all(np.diff(cells) >= 0)  # in cell order now


def test_tank_contains_matches_matplotlib_and_distances():
    """Lattice points in a chamfered tank and an open one: the kernel's inside test equals
    matplotlib's away from the outline, and the margin test equals NumPy distances."""
    rng = np.random.default_rng(4)
    verts = np.array([[0, 0], [1.0, 0], [1.0, 0.6], [0.8, 0.8], [0.0, 0.8]])
    for roof in (True, False):
        tank = Tank(verts, roof)
        pts = rng.uniform([-0.2, -0.2], [1.2, 1.2], size=(20000, 2))
        outline = tank.outline()
        ref_inside = MplPath(outline).contains_points(pts)
        segs = tank.segments()
        d_ref = np.full(len(pts), np.inf)
        for a, b in segs:
            ab = b - a
            u = np.clip(((pts - a) @ ab) / (ab @ ab), 0.0, 1.0)
            d_ref = np.minimum(d_ref, np.hypot(*(pts - (a + u[:, None] * ab)).T))
        d = tank.distance_to_walls(pts)
        assert np.max(np.abs(d - d_ref)) <= 1e-15
        clear = d_ref > 1e-9  # on the outline itself either answer is right
        assert np.array_equal(tank.contains(pts)[clear], ref_inside[clear])
        for margin in (0.05, -0.05):
            expected = (ref_inside & (d_ref >= margin)) if margin > 0 else (ref_inside | (d_ref <= -margin))
            away = np.abs(d_ref - abs(margin)) > 1e-9
            assert np.array_equal(tank.contains(pts, margin)[clear & away], expected[clear & away])


def test_tank_frame_positions_only_for_a_moving_tank_and_its_pose():
    """A tank at rest is placed once, so its tank-frame positions are dropped (16 B per
    particle); a moving tank keeps them, and ``Engine.frame`` gives the pose the copy-free
    tank-frame passes use: the fluid they find outside the tank is what the NumPy transform
    followed by ``Tank.contains`` finds (exact: the same arithmetic)."""
    rest = Engine(resolve_case("hydrostatic", ["output.snapshots=false"], dx=0.02))
    assert rest.particles.x_tank.shape == (0, 2)
    assert rest.frame() == (False, float(rest.pivot[0]), float(rest.pivot[1]), 0.0, 0.0, 0.0)
    e = Engine(resolve_case("hydrostatic", ["motion.type='roll'", "motion.amplitude=5.0", "motion.period=1.5",
                                            "output.snapshots=false"], dx=0.02))
    s = e.particles
    assert s.x_tank.shape == (s.n, 2)
    e.place_walls(0.4)
    moves, px, py, dx, dy, theta = e.frame()
    assert moves and theta == e.motion.at(0.4).theta != 0.0
    rng = np.random.default_rng(5)
    x = s.x + rng.normal(scale=0.02, size=s.x.shape)  # some fluid pushed through the walls
    grow = 0.005
    outside = e.tank.fluid_outside(x, s.kind, grow, e.frame())
    fluid = s.kind == 0
    expected = fluid & ~e.tank.contains(e.to_tank_frame(x), margin=-grow)
    assert outside.any() and np.array_equal(outside, expected)
