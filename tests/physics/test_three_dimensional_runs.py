"""3D runs end to end (issue 21): the load on an accelerated 3D tank against the liquid's
inertia and weight, and a 3D run resumed from its checkpoint against one straight through."""

import json
import math

import numpy as np
import pytest

import sloshsph as ss
from sloshsph.analytic import box_natural_frequency

from tests.resume import split_and_straight
from tests.tables import accelerating_table

G, RHO = 9.81, 1000.0
L, B, H, DEPTH = 0.3, 0.1, 0.2, 0.08


def test_an_accelerated_3d_tank_feels_its_liquids_inertia(tmp_path):
    """A box tank accelerated along x, smoothly to a = 0.1 g over one first-mode period and
    then held: over the next period the liquid at rest in the tank's frame pushes with
    F_x = −M·a, F_z = −M·g (its weight), F_y = 0, and the moment about the pivot (the bottom's
    centre) about y is that of the apparent weight M·(−a, 0, −g) at the tilted liquid's
    centroid: M_y = M·(g·x_c − a·z_c), x_c = −(a/g)·L²/(12·h), z_c = h/2 + (a/g)²·L²/(24·h)
    (the 2D test's law with the y-moment's sign, r × F).  The mean over one period of the
    first mode cancels the slosh the ramp leaves.  Within 3 % for F_x and M_y at dx = 12.5 mm
    (6 particles in the depth), 1 % for F_z; F_y within 1 % of M·g."""
    period = 2.0 * math.pi / box_natural_frequency(L, B, DEPTH, 1, 0)
    a, ramp, end = 0.1 * G, period, 2.0 * period
    table = accelerating_table(tmp_path / "accelerate.csv", a, ramp, end)
    case = ss.load_case({"case": {"name": "accelerated-3d"}, "time": {"end": end}, "particles": {"dx": 0.0125},
                         "tank": {"shape": "box", "width": L, "breadth": B, "height": H}, "fill": [{"depth": DEPTH}],
                         "fluid": {"density": RHO, "viscosity": 1e-6},
                         "motion": {"type": "table", "file": str(table), "columns": ["t", "x"], "skip_rows": 1},
                         "output": {"snapshots": False, "plots": False, "probe_interval": 0.002}})
    forces = ss.run(case, progress=False).forces
    late = forces["time"] >= ramp
    mean = {k: float(forces[k][late].mean()) for k in forces.columns if k != "time"}
    mass, slope = RHO * L * B * DEPTH, a / G
    x_c = -slope * L ** 2 / (12.0 * DEPTH)
    z_c = 0.5 * DEPTH + slope ** 2 * L ** 2 / (24.0 * DEPTH)
    assert mean["tank_fx"] == pytest.approx(-mass * a, rel=0.03), mean
    assert mean["tank_fz"] == pytest.approx(-mass * G, rel=0.01), mean
    assert abs(mean["tank_fy"]) < 0.01 * mass * G, mean
    assert mean["tank_my"] == pytest.approx(mass * (G * x_c - a * z_c), rel=0.03), mean


def test_a_3d_run_resumed_ends_as_a_run_straight_through(tmp_path):
    """hydrostatic-3d pitching, coarse: 0.05 s, then --resume to 0.1 s, against 0.1 s at once:
    the same probes.csv and motion.csv to the last bit, forces.csv to 1e-9 of its largest value
    (the two first runs size their grids for the box the tank sweeps until their own end, so
    their cells — and the order of each force's sum — differ: round-off, seen in the components
    that are physically zero, 1e-14 N against 150 N)."""
    base = ["hydrostatic-3d", "--dx", "0.04", "-q", "--set", "output.snapshots=false", "--set", "output.plots=false",
            "--set", "output.report=false", "--set", "motion.type='pitch'", "--set", "motion.amplitude=3.0",
            "--set", "motion.period=0.8"]
    ext, straight = split_and_straight(tmp_path, base, 0.05, 0.1)
    for name in ("motion.csv", "probes.csv"):
        assert (ext / name).read_text() == (straight / name).read_text(), name
    a = np.loadtxt(ext / "forces.csv", delimiter=",", skiprows=1)
    b = np.loadtxt(straight / "forces.csv", delimiter=",", skiprows=1)
    assert a.shape == b.shape and np.max(np.abs(a - b)) <= 1e-9 * np.max(np.abs(b))
    assert json.loads((ext / "summary.json").read_text())["steps"] == json.loads(
        (straight / "summary.json").read_text())["steps"]
