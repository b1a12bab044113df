"""A wall pressure transducer must be on a wall; a pressure in the liquid is its own probe
type.  A new user's probe at mid-fluid [0.5, 0.1] and one 7 mm off a chamfer were accepted and
read a pressure one smoothing length further in, as if on a wall."""

import math

import numpy as np
import pytest

from sloshsph.engine import Engine
from sloshsph.errors import CaseError
from sloshsph.probes import ProbeSet
from sloshsph.setup import resolve_case


def section(*probes, **tank) -> dict:
    """The newcomer's LNG section, 0.21 m of water, dx 0.02 m."""
    return {"case": {"name": "lng"}, "time": {"end": 0.1}, "particles": {"dx": 0.02},
            "tank": {"shape": "chamfered", "width": 1.0, "height": 0.7, "chamfer_bottom": [0.15, 0.15],
                     "chamfer_top": [0.2, 0.2], **tank},
            "fill": [{"depth": 0.21}], "probe": list(probes)}


def probe(position, kind="pressure", name="p"):
    return {"name": name, "type": kind, "position": list(position)}


def test_a_wall_transducer_mid_fluid_is_refused_with_its_distance():
    with pytest.raises(CaseError, match=r"probe\.0\.position: the wall transducer 'p' is 100 mm from the nearest "
                                        r"wall .*point_pressure"):
        resolve_case(section(probe([0.5, 0.1])))


def test_a_transducer_7_mm_off_a_chamfer_is_refused_and_one_on_it_taken():
    on = np.array([0.075, 0.075])  # the 45° bottom chamfer from (0, 0.15) to (0.15, 0)
    inward = np.array([1.0, 1.0]) / math.sqrt(2.0)
    with pytest.raises(CaseError, match=r"is 7 mm from the nearest wall"):
        resolve_case(section(probe(on + 0.007 * inward)))
    resolve_case(section(probe(on), probe([1.0, 0.3], name="right"), probe([0.5, 0.0], name="floor")))


def test_a_transducer_on_a_baffle_face_and_on_a_3d_obstacle_is_taken():
    case = section(probe([0.48, 0.05]), shape="rectangle")  # the left face of a 0.04 m thick baffle at 0.5
    case["baffle"] = [{"shape": "vertical", "x": 0.5, "height": 0.1, "thickness": 0.04}]
    resolve_case(case)
    box = {"case": {"name": "box"}, "time": {"end": 0.1}, "particles": {"dx": 0.025},
           "tank": {"shape": "box", "width": 0.4, "breadth": 0.2, "height": 0.3}, "fill": [{"depth": 0.2}],
           "obstacle": [{"x": [0.15, 0.25], "y": [0.0, 0.2], "z": [0.0, 0.1]}],
           "probe": [probe([0.15, 0.1, 0.05])]}
    resolve_case(box)
    box["probe"] = [probe([0.1, 0.1, 0.1])]
    with pytest.raises(CaseError, match=r"probe\.0\.position: the wall transducer 'p' is 50 mm"):
        resolve_case(box)


def test_a_point_pressure_reads_the_hydrostatic_pressure_in_the_liquid():
    """At t = 0 the fill is hydrostatic: ρ g (0.21 − 0.1) at [0.5, 0.1], to 2 % (the Shepard
    interpolation of a linear field on a lattice, the top row dx/2 below the surface)."""
    case = resolve_case(section(probe([0.5, 0.1], kind="point_pressure")))
    value = ProbeSet(Engine(case)).sample()[0]
    rho, g = case.fluid.density, case.derived.g
    assert value == pytest.approx(rho * g * (0.21 - 0.1), rel=0.02)


def test_a_point_pressure_has_no_face_or_offset():
    with pytest.raises(CaseError, match="diameter and offset belong to a wall transducer"):
        resolve_case(section({**probe([0.5, 0.1], kind="point_pressure"), "diameter": 0.01}))
