"""Elevation gauges over sloped and curved floors, baffles and obstacles read the still-water
level (hydrostatics: a liquid at rest has a flat surface at its fill depth, whatever the floor
under it).

Each test builds a case at t = 0 (the fill's lattice, no step taken) and reads its gauges.  The
tolerance is a quarter of the particle spacing: the colour function's ½ contour of a lattice
whose top row lies dx/2 below the fill depth sits within about 0.1·dx of that depth (the
rectangle's gauges read 0.2099 m for 0.21 m at dx = 0.02 m); over a chamfer the wall cuts the
kernel on one side, which moves it by a few tenths of a millimetre more.
"""

from __future__ import annotations

import numpy as np
import pytest

from sloshsph.engine import Engine
from sloshsph.errors import CaseError
from sloshsph.probes import ProbeSet
from sloshsph.setup import resolve_case


def gauges(*plans) -> list[dict]:
    return [{"name": f"g{k}", "type": "elevation", "x": plan[0], **({"y": plan[1]} if len(plan) > 1 else {})}
            for k, plan in enumerate(plans)]


def readings(case_dict: dict) -> np.ndarray:
    probes = ProbeSet(Engine(resolve_case(case_dict)))
    return np.asarray(probes.sample())


def lng_2d(depth: float, *plans, **tank) -> dict:
    """The newcomer's 2D LNG section: 1.0 × 0.7 m, bottom chamfers 0.15 × 0.15, top 0.2 × 0.2."""
    return {"case": {"name": "lng"}, "time": {"end": 0.1}, "particles": {"dx": 0.02},
            "tank": {"shape": "chamfered", "width": 1.0, "height": 0.7, "chamfer_bottom": [0.15, 0.15],
                     "chamfer_top": [0.2, 0.2], **tank},
            "fill": [{"depth": depth}], "probe": gauges(*plans)}


def test_gauges_over_a_chamfer_read_the_still_water_level():
    """Before the fix the gauges at x = 0.05 and 0.10 (over the 45° chamfer, whose floor
    there is 0.10 and 0.05 m high) read 0: their search began one h above the flat floor,
    inside the wall."""
    values = readings(lng_2d(0.21, (0.05,), (0.10,), (0.2,), (0.5,), (0.95,)))
    assert values == pytest.approx([0.21] * 5, abs=0.25 * 0.02)


def test_a_gauge_over_dry_chamfer_reads_its_floor_and_no_warning():
    """Water 0.06 m deep; at x = 0.02 the chamfer's floor is 0.13 m high: a dry gauge reads
    the floor under it (not the tank's lowest point), and no fluid lies in its column."""
    probes = ProbeSet(Engine(resolve_case(lng_2d(0.06, (0.02,), (0.5,)))))
    values = np.asarray(probes.sample())
    assert values[0] == pytest.approx(0.13, abs=1e-6)
    assert values[1] == pytest.approx(0.06, abs=0.25 * 0.02)
    assert probes.dry_gauges(values[None, :]) == []


def test_a_gauge_reading_its_floor_with_water_below_is_reported():
    """A gauge that reads its floor at every sample while fluid lay in its column at the
    start is named by dry_gauges (the summary's warning); one that saw water is not."""
    probes = ProbeSet(Engine(resolve_case(lng_2d(0.21, (0.05,), (0.5,)))))
    floor = 0.10  # the chamfer under x = 0.05
    rows = np.array([[floor, 0.21], [floor, 0.20]])
    assert probes.dry_gauges(rows) == ["g0"]
    assert probes.dry_gauges(np.array([[floor, 0.21], [0.2, 0.2]])) == []


def test_gauges_over_a_polygon_hull_and_a_baffle():
    """A polygon tank with a sloped (V) floor, and a gauge over a bottom-mounted baffle whose
    top (0.1 m) is under the water (0.21 m): each reads the still level."""
    vertices = [[0.0, 0.1], [0.5, 0.0], [1.0, 0.1], [1.0, 0.6], [0.0, 0.6]]
    values = readings({"case": {"name": "hull"}, "time": {"end": 0.1}, "particles": {"dx": 0.02},
                       "tank": {"shape": "polygon", "vertices": vertices}, "fill": [{"depth": 0.21}],
                       "probe": gauges((0.03,), (0.3,), (0.5,))})
    assert values == pytest.approx([0.21] * 3, abs=0.25 * 0.02)
    baffled = lng_2d(0.21, (0.5,), (0.3,), shape="rectangle")
    baffled["baffle"] = [{"shape": "vertical", "x": 0.5, "height": 0.1, "thickness": 0.04}]
    assert readings(baffled) == pytest.approx([0.21, 0.21], abs=0.25 * 0.02)


def test_a_gauge_inside_a_wall_is_refused():
    """A gauge whose column lies in a solid from floor to roof (inside a baffle reaching the
    roof) is a case error naming the probe, not a run that reads nothing."""
    case = lng_2d(0.21, (0.5,), shape="rectangle")
    case["baffle"] = [{"shape": "vertical", "x": 0.5, "height": 0.7, "thickness": 0.04}]
    with pytest.raises(CaseError, match=r"probe\.0\.x: the gauge 'g0'"):
        resolve_case(case)


def box_3d(depth: float, tank: dict, plans, dx: float = 0.025, **extra) -> dict:
    return {"case": {"name": "tank3d"}, "time": {"end": 0.1}, "particles": {"dx": dx}, "tank": tank,
            "fill": [{"depth": depth}], "probe": gauges(*plans), **extra}


def test_3d_gauges_over_a_prism_chamfer_a_dished_head_and_an_obstacle():
    """The prismatic tank's chamfer (across y), a cylinder's curved shell and dished head, a
    box obstacle on the floor: every gauge reads the still level."""
    dx = 0.025
    prism = {"shape": "prismatic", "width": 0.4, "breadth": 0.6, "height": 0.5, "chamfer_bottom": [0.15, 0.15],
             "chamfer_top": [0.1, 0.1]}
    assert readings(box_3d(0.2, prism, [(0.2, 0.05), (0.2, 0.3), (0.2, 0.55)])) == \
        pytest.approx([0.2] * 3, abs=0.25 * dx)
    cylinder = {"shape": "cylinder", "width": 1.0, "height": 0.4, "head_depth": 0.1}
    # (0.05, 0.2): inside the dished head; (0.5, 0.1): over the shell's side, floor 0.027 m high
    assert readings(box_3d(0.15, cylinder, [(0.05, 0.2), (0.5, 0.1), (0.5, 0.2)])) == \
        pytest.approx([0.15] * 3, abs=0.25 * dx)
    box = {"shape": "box", "width": 0.4, "breadth": 0.2, "height": 0.3}
    case = box_3d(0.2, box, [(0.2, 0.1), (0.05, 0.1)], obstacle=[{"x": [0.15, 0.25], "y": [0.0, 0.2],
                                                                  "z": [0.0, 0.1]}])
    assert readings(case) == pytest.approx([0.2, 0.2], abs=0.25 * dx)


def test_3d_gauges_in_a_mesh_tank_with_a_sloped_floor(tmp_path):
    """A closed surface (the convex hull of a chamfered prism, written as STL): a gauge over
    its sloped floor reads the still level."""
    trimesh = pytest.importorskip("trimesh")
    section = [(0.15, 0.0), (0.45, 0.0), (0.6, 0.15), (0.6, 0.5), (0.0, 0.5), (0.0, 0.15)]
    points = [(x, y, z) for x in (0.0, 0.4) for y, z in section]
    trimesh.convex.convex_hull(np.array(points)).export(tmp_path / "hull.stl")
    tank = {"shape": "mesh", "file": str(tmp_path / "hull.stl")}
    assert readings(box_3d(0.2, tank, [(0.2, 0.05), (0.2, 0.3)])) == pytest.approx([0.2, 0.2], abs=0.25 * 0.025)
