"""Wall panels against hydrostatics: in still water the pressure on a wall is ρ g (d − y), so a
vertical wall wetted to d carries ρ g d²/2 per metre, a floor ρ g d per unit area, and a panel
of length L whose middle is at depth z̄ carries ρ g z̄ L (Stevin's law; any fluid-mechanics
text, e.g. White 2011 §2.5).  Read at t = 0 from the fill's lattice (hydrostatic by
construction); the panels read one smoothing length in and extrapolate to the wall."""

import math

import numpy as np
import pytest

import sloshsph as ss
from sloshsph.engine import Engine
from sloshsph.errors import CaseError
from sloshsph.probes import ProbeSet
from sloshsph.setup import resolve_case

RHO, G = 1000.0, 9.81


def readings(case_dict: dict) -> dict[str, float]:
    probes = ProbeSet(Engine(resolve_case(case_dict)))
    return dict(zip(probes.names, probes.sample()))


def tank_2d(depth, panels=(), **tank):
    return {"case": {"name": "panels"}, "time": {"end": 0.1}, "particles": {"dx": 0.02},
            "tank": {"width": 1.0, "height": 0.5, **tank}, "fill": [{"depth": depth}],
            "panel": list(panels), "output": {"wall_panels": True}}


def test_2d_wall_panels_carry_the_hydrostatic_loads():
    """Rectangle 1.0 × 0.5 m, 0.2 m of water: floor ρ g d W to 1 %; the side walls ρ g d²/2 to
    4 % (the surface's few millimetres: the Shepard reading above the last particle row is the
    row's, about ρ g h²/2 = 3 N/m of 196 N/m)."""
    r = readings(tank_2d(0.2))
    assert r["wall0_force"] == pytest.approx(RHO * G * 0.2 * 1.0, rel=0.01)  # the floor
    assert r["wall0"] == pytest.approx(RHO * G * 0.2, rel=0.01)
    assert r["wall1_force"] == pytest.approx(RHO * G * 0.2 ** 2 / 2, rel=0.04)  # right wall
    assert r["wall3_force"] == pytest.approx(RHO * G * 0.2 ** 2 / 2, rel=0.04)  # left wall
    assert r["wall2_force"] == 0.0  # the dry roof


def test_a_panel_over_a_chamfer_and_a_submerged_piece_of_wall():
    """The newcomer's LNG section: the 45° bottom chamfer (0.212 m long, its middle 0.135 m
    deep) carries ρ g 0.135 · 0.212 to 2 %; the left wall from 0.15 to 0.20 m (its middle
    0.035 m deep) ρ g 0.035 · 0.05 to 3 % (its top is 10 mm under the surface, within the
    kernel's reach of it, which reads a little high there)."""
    chamfered = tank_2d(0.21, [{"name": "chamfer", "points": [[0.15, 0.0], [0.0, 0.15]]},
                               {"name": "strip", "points": [[0.0, 0.15], [0.0, 0.20]]}],
                        shape="chamfered", height=0.7, chamfer_bottom=[0.15, 0.15], chamfer_top=[0.2, 0.2])
    r = readings(chamfered)
    assert r["chamfer_force"] == pytest.approx(RHO * G * 0.135 * 0.15 * math.sqrt(2), rel=0.02)
    assert r["chamfer"] == pytest.approx(RHO * G * 0.135, rel=0.02)
    assert r["strip_force"] == pytest.approx(RHO * G * 0.035 * 0.05, rel=0.03)


def test_3d_box_panels_carry_the_weight_and_the_side_thrust():
    """Box 0.4 × 0.2 × 0.3 m, 0.2 m of water, dx 0.025: the floor carries the water's weight
    ρ g d L B to 1.5 %, an end wall ρ g d² B / 2 to 5 %; a rectangle on the floor's middle reads
    ρ g d."""
    case = {"case": {"name": "box"}, "time": {"end": 0.1}, "particles": {"dx": 0.025},
            "tank": {"shape": "box", "width": 0.4, "breadth": 0.2, "height": 0.3}, "fill": [{"depth": 0.2}],
            "output": {"wall_panels": True},
            "panel": [{"name": "plate", "points": [[0.1, 0.05, 0.0], [0.3, 0.05, 0.0], [0.3, 0.15, 0.0],
                                                   [0.1, 0.15, 0.0]]}]}
    r = readings(case)
    assert r["floor_force"] == pytest.approx(RHO * G * 0.2 * 0.4 * 0.2, rel=0.015)
    assert r["wall_x0_force"] == pytest.approx(RHO * G * 0.2 ** 2 * 0.2 / 2, rel=0.05)
    assert r["plate"] == pytest.approx(RHO * G * 0.2, rel=0.01)
    assert r["plate_force"] == pytest.approx(RHO * G * 0.2 * 0.2 * 0.1, rel=0.01)
    assert r["roof_force"] == 0.0


def test_a_panel_off_the_wall_is_refused():
    with pytest.raises(CaseError, match=r"panel\.0\.points: the panel 'p' is not on a wall: \(0\.5, 0\.1\) is 100 mm"):
        resolve_case(tank_2d(0.2, [{"name": "p", "points": [[0.5, 0.1], [0.5, 0.3]]}]))
    with pytest.raises(CaseError, match=r"panel: the column 'wall0' is taken"):
        resolve_case(tank_2d(0.2, [{"name": "wall0", "points": [[0.0, 0.1], [0.0, 0.3]]}]))


def test_a_run_reports_its_panels_and_the_dynamic_force_without_the_weight(tmp_path):
    """0.3 s of a gently swaying 1 × 0.5 m tank, 0.2 m of water: probes.csv has each panel's
    mean pressure and force; the tank's mean force over the still start is the water's weight
    −ρ g V to 2 % (V = 0.2 m² per metre), and max_dynamic_force leaves it out: far below
    max_force, which is mostly weight; the study metrics peak_panel and max_dynamic_force
    read the same numbers."""
    from sloshsph.sweep import metrics_of

    case = ss.load_case({**tank_2d(0.2), "time": {"end": 0.3},
                         "motion": {"type": "sinusoid", "amplitude": 0.002, "period": 1.2},
                         "output": {"wall_panels": True, "snapshots": False, "plots": False, "report": False}})
    res = ss.run(case, tmp_path / "r", progress=False)
    header = (tmp_path / "r" / "probes.csv").read_text().splitlines()[0].split(",")
    assert {"wall0", "wall0_force", "wall3_force"} <= set(header)
    f = res.forces
    still = f["time"] < res.summary["loads_from"]
    assert np.mean(f["tank_fy"][still]) == pytest.approx(-RHO * G * 0.2, rel=0.02)
    dynamic = res.summary["max_dynamic_force"]["tank"]
    assert dynamic < 0.2 * RHO * G * 0.2
    start = res.summary["loads_from"]  # the summary's window
    m = metrics_of(res, ["max_dynamic_force.tank", "max_force.tank", "peak_panel.wall3"], start=start)
    assert m["max_dynamic_force.tank"] == pytest.approx(dynamic, rel=1e-12)
    assert m["max_force.tank"] > 4 * m["max_dynamic_force.tank"]
    assert m["peak_panel.wall3"] == pytest.approx(float(np.max(res.series["wall3"][res.series["time"] >= start - 1e-12])))


def test_a_study_expands_the_panel_and_dynamic_force_metrics():
    from sloshsph.sweep import StudyError, expand_metrics

    case = resolve_case(tank_2d(0.2, [{"name": "strip", "points": [[0.0, 0.05], [0.0, 0.15]]}]))
    columns = expand_metrics(["peak_panel", "max_dynamic_force", "peak_panel.wall1"], [case])
    assert columns[:2] == ["peak_panel.strip", "peak_panel.wall0"] and "max_dynamic_force.tank" in columns
    with pytest.raises(StudyError, match=r"peak_panel\.nope.*have: strip, wall0"):
        expand_metrics(["peak_panel.nope"], [case])
