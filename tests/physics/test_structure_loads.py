"""The liquid's load on a structure: statics of a tilted tank against the analytical moment of
the water's weight, and a coupled run resumed to the last bit."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

import sloshsph as ss
from tests.resume import split_and_straight
from tests.tables import accelerating_table
from sloshsph.analytic import natural_frequency

L, H, DEPTH, RHO, G = 0.3, 0.2, 0.06, 1000.0, 9.81


def _clip_below(polygon: np.ndarray, level: float) -> np.ndarray:
    """The part of a convex polygon below y = level (Sutherland–Hodgman against one edge)."""
    out = []
    for k in range(len(polygon)):
        a, b = polygon[k], polygon[(k + 1) % len(polygon)]
        inside_a, inside_b = a[1] <= level, b[1] <= level
        if inside_a:
            out.append(a)
        if inside_a != inside_b:
            s = (level - a[1]) / (b[1] - a[1])
            out.append(a + s * (b - a))
    return np.array(out)


def _area_centroid(p: np.ndarray) -> tuple[float, np.ndarray]:
    x, y = p[:, 0], p[:, 1]
    cross = x * np.roll(y, -1) - np.roll(x, -1) * y
    area = 0.5 * np.sum(cross)
    cx = np.sum((x + np.roll(x, -1)) * cross) / (6 * area)
    cy = np.sum((y + np.roll(y, -1)) * cross) / (6 * area)
    return area, np.array([cx, cy])


def tilted_water_moment(theta: float) -> float:
    """Moment [N·m per metre of depth] about the bottom's centre of the weight of the water at
    rest in the tank tilted by θ (counter-clockwise): its surface level, its area L·DEPTH."""
    c, s = math.cos(theta), math.sin(theta)
    corners = np.array([[-L / 2, 0.0], [L / 2, 0.0], [L / 2, H], [-L / 2, H]]) @ np.array([[c, s], [-s, c]])
    lo, hi = corners[:, 1].min(), corners[:, 1].max()
    for _ in range(100):  # the level that holds the water's area
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _area_centroid(_clip_below(corners, mid))[0] < L * DEPTH else (lo, mid)
    area, centroid = _area_centroid(_clip_below(corners, 0.5 * (lo + hi)))
    return -RHO * G * area * centroid[0]  # r × (0, −ρgA)


@pytest.mark.parametrize("angle", [2.0, 5.0, 10.0])
def test_the_liquid_moment_on_a_tilted_tank_is_its_weights(angle):
    """The tank on a roll DOF held at the angle, turned there at a constant rate over two
    first-mode periods T1 (a ramp of whole periods leaves little sloshing), then held: the
    moment of the liquid's load about the pivot, averaged over the next two periods, within 2 %
    of the tilted water's weight moment (measured at 5 mm: −1.7 % at 2°, −0.05 % at 10°; the
    residual sloshing's standard deviation is 9 % of the moment at 2°)."""
    period = 2.0 * math.pi / natural_frequency(L, DEPTH)
    case = ss.load_case({"case": {"name": "tilted"}, "time": {"end": 4.0 * period}, "particles": {"dx": 0.005},
                         "tank": {"width": L, "height": H}, "fill": [{"depth": DEPTH}],
                         "fluid": {"density": RHO, "viscosity": 1e-6},
                         "motion": {"type": "structure", "structure": {"roll": {
                             "inertia": 1.0, "initial": angle, "approach": 2.0 * period, "release": 10.0}}},
                         "output": {"snapshots": False, "plots": False, "probe_interval": 0.002}})
    res = ss.run(case, progress=False)
    forces = res.forces
    late = forces["time"] >= 2.0 * period
    moment = float(sum(forces[c][late].mean() for c in forces.columns if c.endswith("_mz")))
    expected = tilted_water_moment(math.radians(angle))
    assert moment == pytest.approx(expected, rel=0.02), f"{moment:.4g} against {expected:.4g} N·m/m"
    assert res.motion["theta"].iloc[-1] == pytest.approx(angle)


def test_the_liquid_load_on_an_accelerated_tank_is_its_shifted_weights(tmp_path):
    """The tank accelerated along x at a = 0.1 g (a table motion: the acceleration ramped in
    smoothly over two first-mode periods T1, then constant): over the next two periods, the
    liquid at rest in the tank's frame pushes on it with F_x = −M·a, and its moment about the
    bottom's centre is that of the apparent weight M·(−a, −g) at the centroid of the liquid
    under its tilted surface (slope −a/g): the sway offset of the centre of mass,
    x_c = −(a/g)·L²/(12·h), gives most of it (Mz = −M g x_c + M a y_c, y_c = h/2 + (a/g)²L²/(24h)).
    Within 2 % (measured at 5 mm: F_x 0.0 %, Mz +0.2 %; before the walls were put where the
    tank is when forces.csv is sampled, they lagged the fluid by one step and F_x fell short by
    ~1.1 N/m per m/s of the tank's speed: −8 % at 2 m/s)."""
    period = 2.0 * math.pi / natural_frequency(L, DEPTH)
    a, ramp, end = 0.1 * G, 2.0 * period, 4.0 * period
    table = accelerating_table(tmp_path / "accelerate.csv", a, ramp, end)
    case = ss.load_case({"case": {"name": "accelerated"}, "time": {"end": end}, "particles": {"dx": 0.005},
                         "tank": {"width": L, "height": H}, "fill": [{"depth": DEPTH}],
                         "fluid": {"density": RHO, "viscosity": 1e-6},
                         "motion": {"type": "table", "file": str(table), "columns": ["t", "x"], "skip_rows": 1},
                         "output": {"snapshots": False, "plots": False, "probe_interval": 0.002}})
    res = ss.run(case, progress=False)
    forces = res.forces
    late = forces["time"] >= ramp
    fx = float(sum(forces[c][late].mean() for c in forces.columns if c.endswith("_fx")))
    mz = float(sum(forces[c][late].mean() for c in forces.columns if c.endswith("_mz")))
    mass, slope = RHO * L * DEPTH, a / G
    x_c = -slope * L ** 2 / (12.0 * DEPTH)
    y_c = 0.5 * DEPTH + slope ** 2 * L ** 2 / (24.0 * DEPTH)
    assert fx == pytest.approx(-mass * a, rel=0.02), f"{fx:.4g} against {-mass * a:.4g} N/m"
    expected = -mass * G * x_c + mass * a * y_c
    assert mz == pytest.approx(expected, rel=0.02), f"{mz:.4g} against {expected:.4g} N·m/m"


RESUMED = {  # case, its coarse set-up, split and end [s], the released start (x[, y]) [m]
    "tld-sway": (["--dx", "0.005", "--set", "motion.structure.sway.initial=0.04"], 0.15, 0.3, [0.04]),
    "tld-sway-3d": (["--dx", "0.01", "--set", "output.vtk=false"], 0.1, 0.2, [0.01, 0.005]),
}


@pytest.mark.parametrize("name", list(RESUMED))
def test_a_coupled_run_resumed_ends_as_a_run_straight_through(tmp_path, name):
    """tld-sway (2D) and tld-sway-3d (surge and sway), coarse: stopped half way, then --resume
    to the end, against the end at once — the structure's state and the grid that follows the
    tank are in the checkpoint: the same motion.csv, probes.csv, forces.csv and summary to the
    last bit, and the structure released from its start and moving."""
    options, split, end, start = RESUMED[name]
    base = [name, *options, "-q", "--set", "output.snapshots=false", "--set", "output.plots=false",
            "--set", "output.report=false"]
    ext, straight = split_and_straight(tmp_path, base, split, end)
    for file in ("motion.csv", "probes.csv", "forces.csv"):
        assert (ext / file).read_text() == (straight / file).read_text(), file
    resumed = json.loads((ext / "summary.json").read_text())
    ref = json.loads((straight / "summary.json").read_text())
    assert resumed["steps"] == ref["steps"] and resumed["max_abs_x"] == ref["max_abs_x"]
    motion = np.loadtxt(straight / "motion.csv", delimiter=",", skiprows=1)
    assert motion[0, 1:1 + len(start)].tolist() == start
    assert motion[:, 1].min() < 0.0 if name == "tld-sway" else motion[-1, 1] < 0.9 * start[0]  # it moved


def test_a_tld_study_reads_the_structure_response(tmp_path):
    """A small tld-tuning: forcing period × (no liquid, 30 mm), through `sloshsph sweep`: the
    motion metrics are columns of results.csv (max_sway the largest |x| of each run's
    motion.csv from metrics_from on) and study.png draws a curve per fill."""
    study = tmp_path / "tld.toml"
    study.write_text('''[study]
base = "tld-sway"
metrics = ["max_sway", "max_roll"]
metrics_from = 0.1
[study.grid]
"motion.structure.sway.load.period" = [0.7, 0.8]
fill = [[], [{ depth = 0.03 }]]
[study.set]
"particles.dx" = 0.01
"time.end" = 0.3
"fluid.sound_speed" = 7.7
"motion.structure.sway.initial" = 0.0
"motion.structure.sway.load" = { type = "sinusoid", amplitude = 20.0, period = 0.75 }
"output.snapshots" = false
"output.plots" = false
"output.report" = false
''')
    done = subprocess.run([sys.executable, "-m", "sloshsph", "sweep", str(study), "-o", str(tmp_path / "out"),
                           "--workers", "1"], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    import pandas as pd

    table = pd.read_csv(tmp_path / "out" / "results.csv")
    assert list(table["status"]) == ["completed"] * 4 and (table["max_roll"] == 0.0).all()
    for _, row in table.iterrows():
        motion = pd.read_csv(tmp_path / "out" / "runs" / row["run"] / "motion.csv")
        late = motion["time"] >= 0.1
        assert row["max_sway"] == pytest.approx(motion["x"][late].abs().max(), rel=1e-5)
    assert (table["max_sway"] > 0.0).all() and (tmp_path / "out" / "study.png").is_file()


def test_free_decay_energy_is_the_dampers_work_plus_what_the_liquid_took():
    """tld-sway released from 10 mm, 3 s (four periods), at 4 mm: the structure's mechanical
    energy ½mv² + ½kx² lost equals the work of its own damper ∫c·v²dt plus the work it did on
    the liquid, −∫W·Fx·v dt (Fx the liquid's force on the tank, forces.csv), within 5 % of the
    energy lost — the load the structure's equations were given is the load the liquid felt,
    and the coupling neither makes nor loses energy.  (The energy the liquid took is its
    kinetic and potential energy plus what its viscosity dissipated.)  Measured: 0.1048 J at
    release, 0.0821 J lost, 0.0149 J by the damper and 0.0666 J to the liquid: 0.992 of it."""
    case = ss.load_case("tld-sway", dx=0.004, end_time=3.0,
                        set={"output.snapshots": False, "output.plots": False, "output.probe_interval": 5e-4})
    res = ss.run(case, progress=False)
    s = case.motion.structure.sway
    t = res.motion["time"].to_numpy()
    x, v = res.motion["x"].to_numpy(), res.motion["vx"].to_numpy()
    fx = res.forces["tank_fx"].to_numpy()
    energy = 0.5 * s.mass * v ** 2 + 0.5 * s.stiffness * x ** 2
    lost = energy[0] - energy[-1]
    damper = np.trapezoid(s.damping * v ** 2, t)
    liquid = -np.trapezoid(case.motion.structure.width * fx * v, t)
    assert lost > 0.5 * energy[0]  # the TLD took most of it: a real test of the balance
    assert damper + liquid == pytest.approx(lost, rel=0.05), (lost, damper, liquid)


def test_a_full_closed_tank_sways_as_a_rigid_mass():
    """Frozen liquid: a closed tank filled to its roof has no free surface, and in sway the
    liquid moves with it as a rigid body; on a spring the structure then oscillates as the ODE
    with the liquid's mass added, m_total·x'' + k·x = 0 — x(t) = x0·cos(ωt), ω² = k/(m + m_l)
    (m_l = 2 kg here, the structure 5 kg).  Over four periods of 0.5 s, within 2 % of the
    amplitude (measured 1.2 %; the same run against the ODE without the liquid's mass: 198 %)."""
    width, mass, period, x0 = 0.1, 5.0, 0.5, 0.005
    liquid = 1000.0 * 0.2 * 0.1 * width
    stiffness = (mass + liquid) * (2 * math.pi / period) ** 2
    case = ss.load_case({"case": {"name": "full-tank"}, "time": {"end": 4 * period}, "particles": {"dx": 0.005},
                         "tank": {"width": 0.2, "height": 0.1, "roof": True}, "fill": [{"depth": 0.1}],
                         "fluid": {"density": 1000.0, "viscosity": 1e-6},
                         "motion": {"type": "structure", "structure": {"width": width, "sway": {
                             "mass": mass, "stiffness": stiffness, "initial": x0}}},
                         "output": {"snapshots": False, "plots": False}})
    res = ss.run(case, progress=False)
    assert res.particles.m[res.particles.kind == 0].sum() * width == pytest.approx(liquid)
    t, x = res.motion["time"].to_numpy(), res.motion["x"].to_numpy()
    expected = x0 * np.cos(2 * math.pi / period * t)
    assert np.max(np.abs(x - expected)) < 0.02 * x0, np.max(np.abs(x - expected)) / x0


def test_a_full_closed_3d_tank_surges_sways_and_heaves_as_a_rigid_mass():
    """The frozen liquid of the test above in 3D: a closed 0.2 × 0.1 × 0.1 m box filled to its
    roof (m_l = 2 kg) on three springs at once — surge x, sway y and heave z, each with 5 kg of
    structure and tuned to its own period (0.5, 0.4, 0.3 s) with the liquid's mass added —
    released from 5 mm on every axis.  Over 0.6 s (up to two periods; dx = 12.5 mm, 8 particles
    across: the liquid only has to move as one body), each within 2 % of the amplitude of
    x0·cos(ωt), ω² = k/(m + m_l), the heave's springs carrying the liquid's weight (measured
    0.5 %, 0.6 % and 1.1 %, the heave's the liquid's compressibility; the ODE without the
    liquid's mass: 123–166 %)."""
    mass, x0 = 5.0, 0.005
    liquid = 1000.0 * 0.2 * 0.1 * 0.1
    periods = {"surge": ("x", 0.5), "sway": ("y", 0.4), "heave": ("z", 0.3)}
    dofs = {name: {"mass": mass, "stiffness": (mass + liquid) * (2 * math.pi / period) ** 2, "initial": x0}
            for name, (_, period) in periods.items()}
    case = ss.load_case({"case": {"name": "full-tank-3d"}, "time": {"end": 0.6}, "particles": {"dx": 0.0125},
                         "tank": {"shape": "box", "width": 0.2, "breadth": 0.1, "height": 0.1, "roof": True},
                         "fill": [{"depth": 0.1}], "fluid": {"density": 1000.0, "viscosity": 1e-6},
                         "motion": {"type": "structure", "structure": dofs},
                         "output": {"snapshots": False, "plots": False}})
    res = ss.run(case, progress=False)
    assert res.particles.m[res.particles.kind == 0].sum() == pytest.approx(liquid)
    t = res.motion["time"].to_numpy()
    for name, (column, period) in periods.items():
        error = np.max(np.abs(res.motion[column].to_numpy() - x0 * np.cos(2 * math.pi / period * t))) / x0
        assert error < 0.02, f"{name}: {error:.3g} of the amplitude"
    assert np.all(res.motion[["roll", "pitch", "yaw"]].to_numpy() == 0.0)
    assert res.summary["max_abs_z"] == pytest.approx(x0, rel=0.02)  # from output.loads_from on
    from sloshsph.sweep import metrics_of  # a study's metrics read the 3D columns

    metrics = metrics_of(res, ["max_surge", "max_sway", "max_heave", "max_pitch", "max_roll"])
    assert [metrics[k] for k in ("max_surge", "max_sway", "max_heave")] == pytest.approx([x0] * 3, rel=0.02)
    assert metrics["max_pitch"] == 0.0 and metrics["max_roll"] == 0.0


def test_a_full_closed_3d_tank_on_a_cardan_suspension_swings_as_a_point_mass():
    """The frozen liquid of the tests above, turning about two axes at once: a closed
    0.1 m cube filled to its roof (m_l = 1 kg) hung 0.5 m below the pivot (its centre), on a
    roll and a pitch DOF (structure: I = 0.25 kg·m² about each, S_G = −0.5 kg·m, springs 40 and
    20 N·m/rad; yaw held).  The liquid follows the tank: its weight and inertia are a point mass
    at its centre, D = 0.5 m below the pivot (its own rotation's share, at most the rigid
    m_l·(a² + b²)/12, is 0.3 % of the inertia), so each angle swings as
    ω² = (k − g·S_G + m_l·g·D)/(I + m_l·D²) — 0.63 s and 0.81 s — from 1° (the coupling between
    the axes is of second order in the angles).  Over 1.3 s, each within 2 % of the amplitude of
    φ0·cos(ωt), the bar of the full-tank tests above (measured 1.27 % and 1.28 %; against the
    periods without the liquid, 0.47 and 0.63 s, 199 % and 196 %; with its weight but not its
    inertia 195 % and 194 %)."""
    inertia, s_g, depth, angle = 0.25, -0.5, 0.5, 1.0
    liquid = 1000.0 * 0.1 ** 3
    springs = {"roll": 40.0, "pitch": 20.0}
    dofs = {name: {"inertia": inertia, "static_moment": s_g, "stiffness": k, "initial": angle}
            for name, k in springs.items()}
    case = ss.load_case({"case": {"name": "cardan-full-tank"}, "time": {"end": 1.3}, "particles": {"dx": 0.0125},
                         "tank": {"shape": "box", "width": 0.1, "breadth": 0.1, "height": 0.1, "roof": True},
                         "fill": [{"depth": 0.1}], "fluid": {"density": 1000.0, "viscosity": 1e-6},
                         "motion": {"type": "structure", "pivot": [0.05, 0.05, 0.05 + depth],
                                    "structure": {**dofs, "held_inertia": inertia}},
                         "output": {"snapshots": False, "plots": False}})
    res = ss.run(case, progress=False)
    assert res.particles.m[res.particles.kind == 0].sum() == pytest.approx(liquid)
    t = res.motion["time"].to_numpy()
    errors = {}
    for name, k in springs.items():
        omega = math.sqrt((k - G * s_g + liquid * G * depth) / (inertia + liquid * depth ** 2))
        errors[name] = np.max(np.abs(res.motion[name].to_numpy() - angle * np.cos(omega * t))) / angle
    assert max(errors.values()) < 0.02, errors
    assert np.all(res.motion[["x", "y", "z", "yaw"]].to_numpy() == 0.0)
