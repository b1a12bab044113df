"""A 3D structure turning about two or three axes (sloshsph.structure, "Turning about two or
three axes"): one rigid body whose Euler angles obey Lagrange's equations.

The reference here is built from nothing but SciPy's rotation (``Rotation.from_euler("ZYX")``,
the z-y'-x'' Tait–Bryan composition R = Rz(ψ)·Ry(θ)·Rx(φ) that sloshsph.frames states) and
the body's inertia: ω from Ṙ·Rᵀ by central differences, the mass matrix M(q) = Jᵀ·I·J, its
derivatives by central differences again, and Lagrange's equations
M·q'' = Q − Ṁ·q' + ½·∂(q'ᵀ·M·q')/∂q with the held angles fixed (Goldstein, Classical
Mechanics, ch. 1–2).  The product's form is the Newton–Euler one projected on the free axes —
another route to the same equations.  Tolerance: the finite differences (steps 1e-6 and 1e-4
rad) are accurate to ~1e-8 of q''; 1e-6 relative.

Through the product's own integrator (leap-frog, no liquid), a free body turning about three
axes keeps its angular momentum I·ω and its kinetic energy (Euler's torque-free top), and a
Cardan pendulum (roll and pitch, yaw held) its energy, to the scheme's second-order error."""

import math
import re

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import sloshsph as ss
from sloshsph.errors import CaseError
from sloshsph.frames import euler_axes
from sloshsph.structure import Structure, StructureOptions

from .test_structure import step_alone

G = 9.81
INERTIA = np.array([2.0, 3.5, 5.0])  # I_x, I_y, I_z about the pivot [kg·m²]
NAMES = ("roll", "pitch", "yaw")


def _rotation(q):
    phi, theta, psi = q
    return Rotation.from_euler("ZYX", [psi, theta, phi]).as_matrix()


def _axes(q, step=1e-6):
    """J: column i is the angular velocity per unit rate of angle i, vee(∂R/∂q_i·Rᵀ)."""
    r = _rotation(q)
    j = np.zeros((3, 3))
    for i in range(3):
        dq = np.zeros(3)
        dq[i] = step
        w = (_rotation(q + dq) - _rotation(q - dq)) / (2 * step) @ r.T
        j[:, i] = (w[2, 1], w[0, 2], w[1, 0])
    return j


def _mass(q, inertia):
    r, j = _rotation(q), _axes(q)
    return j.T @ (r @ np.diag(inertia) @ r.T) @ j


def lagrange(q, qd, free, inertia, generalised):
    """q'' of the free angles by Lagrange's equations (module docstring)."""
    step = 1e-4
    dm = []
    for k in range(3):
        dq = np.zeros(3)
        dq[k] = step
        dm.append((_mass(q + dq, inertia) - _mass(q - dq, inertia)) / (2 * step))
    m = _mass(q, inertia)
    mdot = sum(dm[k] * qd[k] for k in range(3))
    dt_dq = np.array([0.5 * qd @ dm[k] @ qd for k in range(3)])
    rhs = generalised - mdot @ qd + dt_dq
    return np.linalg.solve(m[np.ix_(free, free)], rhs[free])


def _structure(turning, s_g=0.0, stiffness=(0.0, 0.0, 0.0)):
    dofs = {NAMES[i]: dict(inertia=float(INERTIA[i]), stiffness=stiffness[i], **({} if i == 2 else
                                                                                  {"static_moment": s_g}))
            for i in turning}
    held = [i for i in range(3) if i not in turning]
    if len(turning) == 2:
        dofs["held_inertia"] = float(INERTIA[held[0]])
    return Structure(StructureOptions(**dofs), "", G, dim=3)


@pytest.mark.parametrize("turning", [(0, 1), (0, 2), (1, 2), (0, 1, 2)])
def test_the_turning_equations_are_lagranges(turning):
    """At random poses, rates and liquid moments, with springs and a pendulum's static
    moment: the product's q'' against Lagrange's equations of the reference above."""
    rng = np.random.default_rng(7)
    stiffness = (40.0, 25.0, 10.0)
    s = _structure(turning, s_g=-3.0, stiffness=stiffness)
    for _ in range(5):
        q, qd, load = np.zeros(6), np.zeros(6), np.zeros(6)
        for i in turning:
            q[3 + i], qd[3 + i] = rng.uniform(-0.6, 0.6), rng.uniform(-2.0, 2.0)
        load[3:] = rng.uniform(-5.0, 5.0, 3)
        angles, rates = q[3:], qd[3:]
        # generalised forces: the moment's virtual work J_iᵀ·M, springs, and −∂V/∂q of
        # V = g·S_G·(z of the tank's z axis) = g·S_G·R₃₃
        height = lambda a: _rotation(a)[2, 2]
        grad_v = np.array([(height(angles + e) - height(angles - e)) / 2e-6 for e in np.eye(3) * 1e-6])
        generalised = _axes(angles).T @ load[3:] - np.array(stiffness) * angles + G * 3.0 * grad_v
        expected = lagrange(angles, rates, list(turning), INERTIA, generalised)
        got = s.accelerations(0.0, q, qd, load)
        assert got[3 + np.array(turning)] == pytest.approx(expected, rel=1e-6, abs=1e-6 * np.max(np.abs(expected)))
        held = [3 + i for i in range(3) if i not in turning]
        assert np.all(got[held] == 0.0) and np.all(got[:3] == 0.0)


def test_one_free_angle_is_its_own_axis_equation():
    """Roll and pitch with the pitch held (``release`` not reached): roll's q'' is the single
    axis equation (M_x − k·φ + g·S_G·sin φ)/I_x, since θ = ψ = 0 leaves the roll axis x̂."""
    s = Structure(StructureOptions(roll=dict(inertia=2.0, stiffness=40.0, static_moment=-3.0, initial=8.0),
                                   pitch=dict(inertia=3.5, static_moment=-3.0, release=1.0), held_inertia=5.0), "", G,
                  dim=3)
    load = np.array([0, 0, 0, 1.5, -2.0, 0.7])
    s.respond(0.5, load)
    phi = math.radians(8.0)
    assert s.qdd[3] == pytest.approx((1.5 - 40.0 * phi + G * -3.0 * math.sin(phi)) / 2.0, rel=1e-13)
    assert s.qdd[4] == 0.0 and s.qdd[5] == 0.0


def _integrate(structure, dt, steps):
    """(q, q') of ``structure`` stepped alone by the leap-frog (q' synchronised with q)."""
    _, q, qd = step_alone(structure, "leapfrog", dt, steps)
    return q, qd


def _momentum_energy(q, qd, inertia):
    r, j = euler_axes(q)
    i_lab = r @ np.diag(inertia) @ r.T
    w = j @ qd
    return i_lab @ w, 0.5 * w @ i_lab @ w


def test_a_free_top_keeps_its_angular_momentum_and_energy():
    """Three free rotations, no moment: Euler's torque-free asymmetric top tumbles (the rates
    start about all three axes) and keeps I·ω and ½ωᵀ·I·ω.  Leap-frog at Δt = 2·10⁻⁴ s over
    2 s (rates ~1 rad/s): second order, measured 3.5e-7, 8.8e-8 and 2.2e-8 of |L| (energy
    4.9e-8, 1.2e-8, 3.1e-9) at Δt = 4, 2 and 1·10⁻⁴ s; bar 1e-6 of both."""
    s = Structure(StructureOptions(roll=dict(inertia=2.0, initial_velocity=60.0),
                                   pitch=dict(inertia=3.5, initial_velocity=-40.0, initial=10.0),
                                   yaw=dict(inertia=5.0, initial_velocity=30.0)), "", G, dim=3)
    qs, qds = _integrate(s, 2e-4, 10000)
    l0, e0 = _momentum_energy(qs[0, 3:], qds[0, 3:], INERTIA)
    l1, e1 = _momentum_energy(qs[-1, 3:], qds[-1, 3:], INERTIA)
    assert np.max(np.abs(qs[-1, 3:] - qs[0, 3:])) > 0.5  # it did tumble
    assert np.linalg.norm(l1 - l0) < 1e-6 * np.linalg.norm(l0)
    assert abs(e1 - e0) < 1e-6 * e0


def test_a_cardan_pendulum_keeps_its_energy_and_its_small_swing_periods():
    """Roll and pitch (yaw held) under a pendulum's static moment S_G < 0 and springs.  Large
    swings (25° and 20°): T + V (springs and g·S_G·(cos θ·cos φ − 1)) kept to 1e-5 of the swing's
    energy over 4 s at Δt = 2·10⁻⁴ s.  Small swings (0.5°): each angle's period is
    2π·sqrt(I/(k − g·S_G)) (the linearised equations decouple), within 0.2 % (the coupling
    is of second order in the angles)."""
    k = (40.0, 25.0)
    opts = dict(roll=dict(inertia=2.0, stiffness=k[0], static_moment=-3.0, initial=25.0),
                pitch=dict(inertia=3.5, stiffness=k[1], static_moment=-3.0, initial=20.0), held_inertia=5.0)
    qs, qds = _integrate(Structure(StructureOptions(**opts), "", G, dim=3), 2e-4, 20000)

    def energy(q, qd):
        kinetic = _momentum_energy(q[3:], qd[3:], INERTIA)[1]
        return kinetic + 0.5 * (k[0] * q[3] ** 2 + k[1] * q[4] ** 2) + G * -3.0 * (math.cos(q[3]) * math.cos(q[4]) - 1)

    e = np.array([energy(q, qd) for q, qd in zip(qs, qds)])
    assert np.max(np.abs(e - e[0])) < 1e-5 * e[0]
    assert np.min(qs[:, 3]) < -0.3 and np.min(qs[:, 4]) < -0.2  # both swung through

    opts["roll"]["initial"], opts["pitch"]["initial"] = 0.5, 0.5
    qs, _ = _integrate(Structure(StructureOptions(**opts), "", G, dim=3), 2e-4, 20000)
    for axis, inertia, spring in ((3, 2.0, k[0]), (4, 3.5, k[1])):
        angle = qs[:, axis]
        ups = np.flatnonzero((angle[:-1] < 0.0) & (angle[1:] >= 0.0))
        crossings = ups - angle[ups] / (angle[ups + 1] - angle[ups])
        period = np.mean(np.diff(crossings)) * 2e-4
        assert period == pytest.approx(2 * math.pi * math.sqrt(inertia / (spring + G * 3.0)), rel=2e-3)


def test_an_empty_tank_turning_about_two_axes_runs_through_the_engine():
    """The engine path of the two-axis structure: walls placed at the pose to round-off, the
    other DOFs at rest, the angles those of the structure stepped alone by the same scheme at
    the case's Δt (an empty tank: no load; to 1e-9 rad, round-off over 2 500 steps), the
    summary's largest angles the initial ones."""
    structure = {"roll": {"inertia": 2.0, "stiffness": 40.0, "static_moment": -3.0, "initial": 12.0},
                 "pitch": {"inertia": 3.5, "stiffness": 25.0, "static_moment": -3.0, "initial": 8.0},
                 "held_inertia": 5.0}
    dt = 4e-4
    case = ss.load_case({"case": {"name": "cardan"}, "time": {"end": 1.0, "dt": dt},
                         "particles": {"dx": 0.02},
                         "tank": {"shape": "box", "width": 0.3, "breadth": 0.2, "height": 0.2},
                         "fluid": {"sound_speed": 10.0},
                         "motion": {"type": "structure", "pivot": [0.15, 0.1, 0.3], "structure": structure},
                         "output": {"snapshots": False, "plots": False}})
    res = ss.run(case, progress=False)
    assert res.summary["status"] == "completed" and res.summary["particles_fluid"] == 0
    m = res.motion
    assert np.all(m[["x", "y", "z", "yaw"]].to_numpy() == 0.0)
    wall = res.particles.kind != 0
    arm = res.engine.to_tank_frame(res.particles.x[wall]) - res.particles.x_tank[wall]
    assert np.max(np.abs(arm)) < 1e-12
    assert res.summary["max_abs_roll"] == pytest.approx(12.0, rel=1e-3)
    assert res.summary["max_abs_pitch"] == pytest.approx(8.0, rel=1e-3)
    qs, _ = _integrate(Structure(StructureOptions(**structure), "", G, dim=3), dt, 2500)
    # the motion rows are at multiples of the probe interval, interpolated linearly between the
    # steps either side: so is the structure stepped alone
    steps = dt * np.arange(len(qs))
    alone = np.degrees(np.column_stack([np.interp(m["time"].to_numpy(), steps, qs[:, k]) for k in (3, 4)]))
    assert np.ptp(alone[:, 0]) > 20.0 and np.ptp(alone[:, 1]) > 10.0  # both swung through
    assert np.max(np.abs(m[["roll", "pitch"]].to_numpy() - alone)) < 1e-7  # degrees


@pytest.mark.parametrize("structure, message", [
    ({"roll": {"inertia": 1.0}, "pitch": {"inertia": 1.0}}, "motion.structure.held_inertia: a structure turning "
                                                             "about roll and pitch needs its moment of inertia "
                                                             "about the yaw axis"),
    ({"roll": {"inertia": 1.0}, "held_inertia": 2.0}, "motion.structure.held_inertia: only a structure turning"),
    ({"roll": {"inertia": 1.0}, "pitch": {"inertia": 1.0}, "yaw": {"inertia": 1.0}, "held_inertia": 2.0},
     "motion.structure.held_inertia: only"),
    ({"roll": {"inertia": 1.0, "static_moment": -1.0}, "pitch": {"inertia": 1.0}, "held_inertia": 1.0},
     "motion.structure.pitch.static_moment: a structure turning about two axes has one centre of gravity; "
     "give pitch the static moment of roll (-1 kg·m, not 0)"),
])
def test_a_bad_turning_structure_is_one_error_naming_its_key(structure, message):
    with pytest.raises(CaseError, match=re.escape(message)):
        ss.load_case({"tank": {"shape": "box", "width": 0.3, "breadth": 0.1, "height": 0.2}, "particles": {"dx": 0.02},
                      "fill": [{"depth": 0.05}], "motion": {"type": "structure", "structure": structure}})


def test_a_3d_moving_mass_pitches_the_tank_as_spheric_9s_rolls_it():
    """SPHERIC 9's empty structure (Bulian et al. 2010) in 3D: the same tank pitching about y
    with the mass on a rail along x.  2D's positive roll raises the +x end and 3D's positive
    pitch lowers it, so the pitch is the 2D roll's mirror, θ_3D(t) = −θ_2D(t), for the same
    stroke ξ(t): against the 2D reference of test_structure (solve_ivp with dry friction's
    stick phases) at the same 8 000 steps a period, within its 1e-5."""
    from .test_structure import CASES, reference

    options, axis, force, mass, friction, y0, period, steps, tolerance = CASES["moving mass (SPHERIC 9 empty)"]
    pitch = dict(options["roll"])
    s = Structure(StructureOptions(pitch=pitch, moving_mass=options["moving_mass"]), "", G, dim=3)
    end = 20.0 * period
    qs, _ = _integrate(s, period / steps, int(round(end / (period / steps))))
    times = np.arange(qs.shape[0]) * (period / steps)
    ref = reference(force, mass, friction, y0, end)(times)
    assert np.max(np.abs(-qs[:, 4] - ref)) / np.max(np.abs(ref)) < tolerance
    assert np.all(qs[:, [0, 1, 2, 3, 5]] == 0.0)


def test_a_3d_rolling_rail_runs_along_y():
    """A 3D roll's rail is along y: a mass at ξ > 0 rises as φ > 0 turns y towards z, so its
    weight's moment is −m·g·ξ·cos φ (as 2D's roll); a yaw's rail is horizontal, no moment."""
    mass = [dict(mass=2.0, position=dict(type="sinusoid", amplitude=0.1, period=1.0, phase=90.0))]  # ξ(0) = 0.1 m
    for name, axis, expected in (("roll", 3, -2.0 * G * 0.1 * math.cos(0.2)), ("pitch", 4, 2.0 * G * 0.1 * math.cos(0.2)),
                                 ("yaw", 5, 0.0)):
        s = Structure(StructureOptions(**{name: dict(inertia=1.0, initial=math.degrees(0.2))}, moving_mass=mass),
                      "", G, dim=3)
        s.respond(0.0, np.zeros(6))
        assert s.qdd[axis] == pytest.approx(expected / (1.0 + 2.0 * 0.01), rel=1e-12, abs=1e-15)
