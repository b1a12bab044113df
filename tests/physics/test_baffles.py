"""Baffles: a baffle of the thesis' height takes load off the wall; no fluid inside solids."""

import numpy as np
import pytest
from matplotlib.path import Path

from sloshsph.setup import resolve_case
from sloshsph.engine import Engine
from sloshsph.geometry import Tank, baffle_polygon
from sloshsph.api import run


def peak_left_wall(name):
    case = resolve_case(name, ["output.snapshots=false"], dx=0.01, end_time=3.7)
    result = run(case, None, progress=False)
    t = result.series["time"]
    assert result.summary["leaked_particles"] == 0
    return result.series["left_20mm"][t > 1.0].max(), result


def test_vertical_baffle_reduces_kishev_peak_wall_pressure():
    """The thesis (Table 5) found the 0.1 m baffle cuts the Kishev peak pressure by ~65 %.
    Same resolution (dx = 1 cm), same probe (left wall, 20 mm), after the first second (the
    start-up): the baffled tank's peak must be at least 30 % lower."""
    bare, _ = peak_left_wall("kishev-2006")
    baffled, result = peak_left_wall("kishev-2006-baffle-0.1")
    assert baffled < 0.7 * bare, (baffled, bare)
    # the fluid pushes on the baffle: a horizontal force time series is recorded
    assert np.max(np.abs(result.forces["baffle0_fx"])) > 1.0


@pytest.mark.parametrize("name", ["kishev-2006-baffle-0.05", "kishev-2006-arrow-0.1",
                                  "bredmose-h10-baffle-0.125", "bredmose-h10-arrow-0.1"])
def test_no_fluid_generated_inside_solids_and_fill_level_kept(name):
    case = resolve_case(name)
    engine = Engine(case)
    s = engine.particles
    fluid = s.kind == 0
    for baffle in case.baffle:
        polygon = baffle_polygon(baffle, engine.tank)
        inside = Path(polygon).contains_points(s.x_tank[fluid])
        assert not inside.any()
        # the baffle's wall particles lie inside its outline (within round-off)
        walls = (s.kind == 1) & (s.body == 1)
        solid = Tank(polygon, True)
        assert walls.sum() > 0 and np.all(solid.contains(s.x_tank[walls], margin=-1e-9))
    top = np.percentile(s.x_tank[fluid, 1], 99.9)
    depth = case.fill[0].depth
    assert depth - case.particles.dx <= top <= depth  # lattice points up to dx/2 below the level
    # the fluid volume (mass / ρ0) is the fill minus the baffle, within 3 % (lattice edges)
    volume = s.m[fluid].sum() / case.fluid.density
    area = case.tank.width * depth - sum(_area_below(baffle_polygon(b, engine.tank), depth) for b in case.baffle)
    assert abs(volume / area - 1.0) < 0.03, (volume, area)


def _area_below(polygon, level):
    """Area of a polygon below y = level (sampled)."""
    lo, hi = polygon.min(axis=0), polygon.max(axis=0)
    xs = np.linspace(lo[0], hi[0], 400)
    ys = np.linspace(lo[1], min(hi[1], level), 400)
    xx, yy = np.meshgrid(xs, ys)
    inside = Path(polygon).contains_points(np.column_stack([xx.ravel(), yy.ravel()]))
    return inside.mean() * (hi[0] - lo[0]) * (min(hi[1], level) - lo[1])
