"""Baffles: a baffle of the thesis' height takes load off the wall; no fluid inside solids."""

import numpy as np
import pytest
from matplotlib.path import Path

from sloshsph.setup import resolve_case
from sloshsph.engine import Engine
from sloshsph.errors import CaseError
from sloshsph.geometry import Tank, baffle_polygons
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


PERFORATED = ['baffle=[{shape = "perforated", x = 0.3, height = 0.18, thickness = 0.006, openings = 2, '
              'porosity = 0.3}]']


@pytest.mark.parametrize("name, overrides", [("kishev-2006-baffle-0.05", []), ("kishev-2006-arrow-0.1", []),
                                             ("bredmose-h10-baffle-0.125", []), ("bredmose-h10-arrow-0.1", []),
                                             ("kishev-2006", PERFORATED)])
def test_no_fluid_generated_inside_solids_and_fill_level_kept(name, overrides):
    case = resolve_case(name, overrides)
    engine = Engine(case)
    s = engine.particles
    fluid = s.kind == 0
    walls = (s.kind == 1) & (s.body == 1)
    assert walls.sum() > 0
    for baffle in case.baffle:
        polygons = baffle_polygons(baffle, engine.tank)
        inside = np.zeros(walls.size, bool)
        for polygon in polygons:
            assert not Path(polygon).contains_points(s.x_tank[fluid]).any()
            inside |= Tank(polygon, True).contains(s.x_tank, margin=-1e-9)
        # the baffle's wall particles lie inside its outlines (within round-off)
        assert np.all(inside[walls])
    top = np.percentile(s.x_tank[fluid, 1], 99.9)
    depth = case.fill[0].depth
    assert depth - case.particles.dx <= top <= depth  # lattice points up to dx/2 below the level
    # the fluid volume (mass / ρ0) is the fill minus the baffle, within 3 % (lattice edges)
    volume = s.m[fluid].sum() / case.fluid.density
    area = case.tank.width * depth - sum(_area_below(polygon, depth) for b in case.baffle
                                         for polygon in baffle_polygons(b, engine.tank))
    assert abs(volume / area - 1.0) < 0.03, (volume, area)


def test_perforated_plate_has_fluid_in_its_openings_and_none_without_them():
    """Two 0.027 m slots (30 % of 0.18 m) at dx = 6 mm, the lower one (0.042–0.069 m) under the
    0.12 m fill: the lattice's two columns through the 6 mm plate hold fluid across the slot
    (4 rows of 6 mm, the clearance to the solid pieces left); with zero openings the plate is
    the vertical baffle, particle for particle (issue 22's check)."""
    case = resolve_case("kishev-2006", PERFORATED)
    engine = Engine(case)
    fluid = engine.particles.x_tank[engine.particles.kind == 0]
    pieces = baffle_polygons(case.baffle[0], engine.tank)
    assert len(pieces) == 3
    assert np.allclose([p[:, 1].max() for p in pieces[:2]], [0.042, 0.111])
    through = np.abs(fluid[:, 0] - 0.3) <= 0.5 * 0.006 + 1e-9
    slot = through & (fluid[:, 1] > pieces[0][:, 1].max()) & (fluid[:, 1] < pieces[1][:, 1].min())
    assert slot.sum() == 2 * 4
    assert not np.any(through & (fluid[:, 1] < pieces[0][:, 1].max()))  # none through the solid foot

    plain = 'baffle=[{shape = "vertical", x = 0.3, height = 0.1, thickness = 0.006}]'
    closed = 'baffle=[{shape = "perforated", x = 0.3, height = 0.1, thickness = 0.006, openings = 0}]'
    a, b = (Engine(resolve_case("kishev-2006", [o])).particles for o in (plain, closed))
    for name in ("x", "m", "rho", "kind", "body"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name


@pytest.mark.parametrize("baffle, message", [
    ('{shape = "perforated", x = 0.3, height = 0.1, thickness = 0.006, openings = 4, porosity = 0.2}',
     "baffle.0.openings: each opening is 0.005 m high, less than two particle spacings"),
    ('{shape = "perforated", x = 0.3, height = 0.1, thickness = 0.006, openings = 2, opening_height = 0.06}',
     "baffle.0.openings: 2 openings of 0.06 m leave no plate"),
])
def test_unresolved_or_impossible_openings_are_refused_by_name(baffle, message):
    with pytest.raises(CaseError, match=message):
        resolve_case("kishev-2006", [f"baffle=[{baffle}]"])


def _area_below(polygon, level):
    """Area of a polygon below y = level (sampled)."""
    lo, hi = polygon.min(axis=0), polygon.max(axis=0)
    xs = np.linspace(lo[0], hi[0], 400)
    ys = np.linspace(lo[1], min(hi[1], level), 400)
    xx, yy = np.meshgrid(xs, ys)
    inside = Path(polygon).contains_points(np.column_stack([xx.ravel(), yy.ravel()]))
    return inside.mean() * (hi[0] - lo[0]) * (min(hi[1], level) - lo[1])
