"""Issue 21: 3D box tanks from the case file to the particles, the 3D pose, and bad 3D input.

The references are exact: a box's wall shell is a lattice (so its particle count and the
gaps are integers of the spacing), a rigid rotation keeps every distance (round-off), and
the 3D placement kernel must give what the rotation matrix gives with NumPy."""

import math

import numpy as np
import pytest

from sloshsph.engine import Engine
from sloshsph.errors import CaseError
from sloshsph.frames import Kinematics, axis_rotation, inverse_transform, place_rigid_3d, transform
from sloshsph.geometry3d import BoxTank, box_wall_particles
from sloshsph.setup import resolve_case
from sloshsph.state import WALL

from tests.unit.test_config import cli


def test_a_box_shell_is_the_lattice_outside_the_box():
    """Every shell point lies outside the inner box within the layers' depth, none inside, and
    the count is the outer lattice less the inner one: (n+2L)³-type products per axis."""
    tank = BoxTank(np.array([0.4, 0.2, 0.3]), roof=True)
    spacing, layers, offset = 0.02, 2, 0.01
    pts = box_wall_particles(tank, spacing, layers, offset)
    n = np.round(tank.size / spacing).astype(int)
    assert len(pts) == np.prod(n + 2 * layers) - np.prod(n)
    assert not np.any(tank.contains(pts, margin=0.0))
    depth = offset + (layers - 1) * spacing
    assert np.all(tank.contains(pts, margin=-(depth * math.sqrt(3) + 1e-12)))
    open_top = box_wall_particles(BoxTank(tank.size, roof=False), spacing, layers, offset)
    assert open_top[:, 2].max() < tank.size[2] and len(open_top) < len(pts)
    # the thesis' walls: the first layer on the wall plane itself
    on_plane = box_wall_particles(tank, spacing, layers, 0.0)
    assert len(on_plane) == len(pts) and np.any(on_plane[:, 0] == 0.0) and np.any(on_plane[:, 2] == tank.size[2])


def test_the_3d_case_builds_its_fluid_and_walls():
    case = resolve_case("hydrostatic-3d")
    assert case.derived.dim == 3 and case.derived.gravity == (0.0, 0.0, -9.81)
    engine = Engine(case)
    s = engine.particles
    fluid = s.kind == 0
    dx = case.particles.dx
    assert s.x.shape[1] == 3
    assert s.n_fluid == round(0.4 / dx) * round(0.2 / dx) * round(0.2 / dx)
    # the fluid's mass is the block's: ρ0·L·B·depth
    assert math.isclose(s.m[fluid].sum(), 1000.0 * 0.4 * 0.2 * 0.2, rel_tol=1e-12)
    # the initial density is hydrostatic: p = ρ0·g·(depth − z) to the Tait law's first order
    deepest = np.argmin(np.where(fluid, s.x[:, 2], np.inf))
    assert s.rho[deepest] > 1000.0 and np.all(s.rho[fluid] >= 1000.0)


@pytest.mark.parametrize("angles", [(0.3, 0.0, 0.0), (0.0, 0.3, 0.0), (0.0, 0.0, 0.3), (0.2, -0.15, 0.4)],
                         ids=["roll", "pitch", "yaw", "all three"])
def test_the_3d_placement_is_a_rigid_motion(angles):
    """place_rigid_3d = P + d + R(X − P) from the NumPy transform, the velocity ω × r + d',
    the acceleration dω/dt × r + ω × (ω × r) + d'', and the distances between wall points kept
    to round-off."""
    rng = np.random.default_rng(7)
    x_tank = rng.uniform(0, 1, (50, 3))
    kind = np.full(50, WALL, np.int8)
    pivot = np.array([0.5, 0.2, 0.1])
    k = Kinematics(np.array([0.01, -0.02, 0.03]), np.array([0.1, 0.2, -0.3]), np.array([1.0, -2.0, 0.5]))
    k.set_angles(angles, [-0.7, 0.4, 0.2], [2.0, -1.0, 0.5])
    x, v, acc = np.zeros((50, 3)), np.zeros((50, 3)), np.zeros((50, 3))
    place_rigid_3d(x, v, acc, x_tank, np.zeros((0, 3)), kind, False, pivot, k.d, k.dv, k.da, k.rotation(),
                   k.angular_velocity(), k.angular_acceleration())
    np.testing.assert_allclose(x, transform(x_tank, k, pivot), atol=1e-14)
    np.testing.assert_allclose(inverse_transform(x, k, pivot), x_tank, atol=1e-14)
    r = x - pivot - k.d
    w, a = k.angular_velocity(), k.angular_acceleration()
    np.testing.assert_allclose(v, k.dv + np.cross(w, r), atol=1e-13)
    np.testing.assert_allclose(acc, k.da + np.cross(a, r) + np.cross(w, np.cross(w, r)), atol=1e-13)
    d0 = np.linalg.norm(x_tank[:, None] - x_tank[None], axis=2)
    d1 = np.linalg.norm(x[:, None] - x[None], axis=2)
    assert np.max(np.abs(d1 - d0)) < 1e-14


def test_the_euler_angular_velocity_and_acceleration_are_the_rotations_derivatives():
    """ω× = Ṙ·Rᵀ and dω/dt by central differences along a smooth angle history (1e-6 of the
    values, the differences' truncation), and the right-hand rule of each axis."""
    from sloshsph.frames import euler_pose

    def history(t):
        a = np.array([0.2 * np.sin(1.3 * t), -0.15 * np.sin(0.7 * t + 0.4), 0.4 * np.sin(0.9 * t + 1.0)])
        da = np.array([0.26 * np.cos(1.3 * t), -0.105 * np.cos(0.7 * t + 0.4), 0.36 * np.cos(0.9 * t + 1.0)])
        dda = np.array([-0.338 * np.sin(1.3 * t), 0.0735 * np.sin(0.7 * t + 0.4), -0.324 * np.sin(0.9 * t + 1.0)])
        return a, da, dda

    t, e = 0.8, 1e-5
    rot, w, wdot = euler_pose(*history(t))
    rdot = (euler_pose(*history(t + e))[0] - euler_pose(*history(t - e))[0]) / (2 * e)
    skew = rdot @ rot.T
    np.testing.assert_allclose([skew[2, 1], skew[0, 2], skew[1, 0]], w, atol=1e-8)
    wdot_fd = (euler_pose(*history(t + e))[1] - euler_pose(*history(t - e))[1]) / (2 * e)
    np.testing.assert_allclose(wdot, wdot_fd, atol=1e-8)
    for axis in range(3):
        a, b = (axis + 1) % 3, (axis + 2) % 3
        assert axis_rotation(axis, 0.0, 1.0) @ np.eye(3)[a] == pytest.approx(np.eye(3)[b])


def test_a_pitching_tank_carries_its_walls_and_probes():
    """A 3D tank pitched about y: at every time the wall particles are where the pose puts
    their tank-frame positions (round-off), and a probe's lab point maps back to its tank point."""
    case = resolve_case("hydrostatic-3d", ["motion.type='pitch'", "motion.amplitude=4.0", "motion.period=1.5",
                                          "time.end=0.3"])
    engine = Engine(case)
    s = engine.particles
    walls = s.kind == WALL
    x0 = s.x_tank[walls].copy()
    for t in (0.1, 0.37, 0.8):
        engine.place_walls(t)
        k = engine.motion.at(t)
        assert k.angles[0] == k.angles[2] == 0.0
        assert k.angles[1] == pytest.approx(math.radians(4.0) * math.sin(2 * math.pi * t / 1.5))
        np.testing.assert_allclose(s.x[walls], transform(x0, k, engine.pivot), atol=1e-14)
        np.testing.assert_allclose(engine.to_tank_frame(s.x[walls]), x0, atol=1e-14)
    # a positive pitch lowers the +x end (right-hand rule about y)
    engine.place_walls(0.375)  # a quarter period: θ = +4°
    corner = engine.to_lab_frame(np.array([[0.4, 0.1, 0.0]]))[0]
    assert corner[2] < 0.0


@pytest.mark.parametrize("override,key", [
    ("fill.0.depth=0.35", "fill.0.depth"),
    ("probe.0.position=[0.2, 0.1, -0.1]", "probe.0.position"),
    ("probe.0.position=[0.2, 0.1]", "probe.0.position"),
    ("probe.2.y=0.5", "probe.2"),
    ("fluid.gravity=[0.0, -9.81]", "fluid.gravity"),
    ("motion.pivot=[0.1, 0.0]", "motion.pivot"),
    ("tank.breadth=0.001", "particles.dx"),
])
def test_bad_3d_input_names_the_key(override, key):
    with pytest.raises(CaseError) as err:
        resolve_case("hydrostatic-3d", [override, "motion.type='pitch'"] if "pivot" in override else [override])
    message = str(err.value)
    assert message.startswith(key) and "\n" not in message, message


def test_3d_keys_in_a_2d_case_are_refused():
    with pytest.raises(CaseError, match=r"^tank\.breadth"):
        resolve_case("hydrostatic", ["tank.breadth=0.2"])
    with pytest.raises(CaseError, match=r"^fill\.0\.z"):
        resolve_case("dam-break-koshizuka", ["fill.0.z=[0.0, 0.1]"])
    with pytest.raises(CaseError, match=r"^motion\.type"):
        resolve_case("hydrostatic", ["motion.type='pitch'"])
    with pytest.raises(CaseError, match=r"^obstacle"):
        resolve_case("hydrostatic", ["obstacle=[{x = [0.1, 0.2], y = [0.0, 0.1], z = [0.0, 0.1]}]"])
    with pytest.raises(CaseError, match=r"^obstacle\.0"):
        resolve_case("hydrostatic-3d", ["obstacle=[{x = [0.1, 0.2], y = [0.0, 0.1], z = [0.0, 0.5]}]"])


def test_a_bad_3d_case_is_one_line_and_exit_2(tmp_path):
    result = cli("run", "hydrostatic-3d", "--set", "fill.0.depth=0.5", "-o", str(tmp_path / "o"))
    assert result.returncode == 2 and "Traceback" not in result.stderr + result.stdout
    lines = [line for line in result.stderr.strip().splitlines() if line.strip()]
    assert len(lines) == 1 and "fill.0.depth" in lines[0]


def test_an_obstacle_is_a_shell_of_wall_particles_and_its_faces_face_the_fluid():
    from sloshsph.geometry import BoxSolid
    from sloshsph.geometry3d import solid_box_particles, wall_normal

    lo, hi = np.array([0.2, 0.1, 0.0]), np.array([0.3, 0.3, 0.1])
    pts = solid_box_particles(lo, hi, 0.01, 3, 0.005)
    assert np.all((pts > lo) & (pts < hi))
    depth = np.min(np.minimum(pts - lo, hi - pts), axis=1)
    assert depth.min() >= 0.005 - 1e-12 and depth.max() <= 0.005 + 2 * 0.01 + 1e-9
    # a plate thinner than its layers is one sheet on its mid-plane
    plate = solid_box_particles(np.array([0.2, 0.0, 0.0]), np.array([0.204, 0.2, 0.1]), 0.01, 3, 0.005)
    assert np.allclose(plate[:, 0], 0.202)
    tank = BoxTank(np.array([1.0, 0.4, 0.5]), roof=False)
    box = [BoxSolid(lo, hi)]
    assert wall_normal(tank, box, [0.2, 0.2, 0.05]) == pytest.approx([-1.0, 0.0, 0.0])  # the face towards −x
    assert wall_normal(tank, box, [0.25, 0.2, 0.1]) == pytest.approx([0.0, 0.0, 1.0])  # its top
    assert wall_normal(tank, box, [1.0, 0.2, 0.05]) == pytest.approx([-1.0, 0.0, 0.0])  # the tank's end


def test_a_case_with_an_obstacle_reports_its_load_as_a_body():
    case = resolve_case("kleefsman-2005", ["particles.dx=0.05"])
    engine = Engine(case)
    s = engine.particles
    assert set(np.unique(s.body[s.kind == WALL])) == {0, 1}
    lo, hi = np.array([2.3955, 0.2985, 0.0]), np.array([2.5565, 0.7015, 0.161])
    fluid = s.x[s.kind == 0]
    assert not np.any(np.all((fluid > lo) & (fluid < hi), axis=1))
    from sloshsph.probes import ForceSet, ProbeSet

    assert ForceSet(engine).names[6:] == ["obstacle0_fx", "obstacle0_fy", "obstacle0_fz", "obstacle0_mx",
                                          "obstacle0_my", "obstacle0_mz"]
    probes = ProbeSet(engine)
    # P1's sampling point lies one h in front of the box face, towards the water (−x)
    assert probes.pressure_points_tank[0] == pytest.approx([2.3955 - case.derived.h, 0.5, 0.021])


def _built_apart(overrides):
    """(case, engine, fluid positions) of hydrostatic-3d with ``overrides``, after checking that
    no two wall particles are closer than half their spacing (baffles meeting walls, crossing)."""
    from scipy.spatial import cKDTree

    case = resolve_case("hydrostatic-3d", overrides)
    engine = Engine(case)
    s = engine.particles
    walls_x = s.x[s.kind == WALL]
    assert cKDTree(walls_x).query(walls_x, k=2)[0][:, 1].min() >= 0.5 * case.derived.walls.spacing - 1e-12
    return case, engine, s.x[s.kind == 0]


PLATES = ['baffle=[{shape = "perforated", x = 0.2, height = 0.25, thickness = 0.01, openings = 2, porosity = 0.4}, '
          '{shape = "vertical", orientation = "longitudinal", y = 0.1, height = 0.1, thickness = 0.01, mount = "roof"}]']


@pytest.mark.parametrize("walls", [["sph.boundary='dynamic'"], ["sph.wall_pressure='zero'"]])
# probe=[]: the case's gauge at (0.2, 0.1) would stand inside both plates (a case error)
@pytest.mark.parametrize("shape", [["probe=[]"], ["tank.shape='cylinder'", "tank.breadth=0.3", "probe=[]"]])
def test_3d_plate_baffles_are_wall_particles_in_their_boxes_with_fluid_in_the_openings(walls, shape):
    """A transverse perforated plate (two 0.05 m slots in 0.25 m) and a roof-mounted
    longitudinal plate crossing it, in the box and in a cylinder: every plate particle lies in
    its plate's boxes and inside the tank, none is closer than half a spacing to another wall
    particle (the tank's walls and the crossing plate), no fluid lies in a plate, and the
    lower slot holds fluid on both sides of the plate's plane."""
    from sloshsph.geometry import baffle_boxes_3d

    case, engine, fluid = _built_apart(PLATES + walls + shape)
    s = engine.particles
    for k, baffle in enumerate(case.baffle):
        boxes = baffle_boxes_3d(baffle, engine.tank)
        mine = s.x[(s.kind == WALL) & (s.body == k + 1)]
        assert len(mine) > 0 and np.all(engine.tank.contains(mine, margin=0.0))
        within = np.zeros(len(mine), bool)
        for lo, hi in boxes:
            within |= np.all((mine >= lo - 1e-12) & (mine <= hi + 1e-12), axis=1)
            assert not np.any(np.all((fluid > lo) & (fluid < hi), axis=1))
        assert within.all()
    (_, top0), (bottom1, _) = [(lo[2], hi[2]) for lo, hi in baffle_boxes_3d(case.baffle[0], engine.tank)][:2]
    assert top0 == pytest.approx(0.05) and bottom1 == pytest.approx(0.1)  # solid 0.05, slot 0.05, ...
    dx = case.particles.dx  # the lattice's columns nearest the plate, on both sides, in the slot
    for side in (-1.0, 1.0):
        slot = (np.abs(fluid[:, 0] - (0.2 + side * 0.5 * dx)) < 0.5 * dx + 1e-9) & (fluid[:, 2] > top0) & \
            (fluid[:, 2] < bottom1)
        assert slot.sum() > 0
    from sloshsph.probes import ForceSet

    assert "baffle1_fz" in ForceSet(engine).names


SHAPED = ['baffle=[{shape = "arrow", x = 0.2, height = 0.15, thickness = 0.01, head_width = 0.08, head_angle = 90}, '
          '{shape = "polyline", orientation = "longitudinal", points = [[0.05, 0.28], [0.1, 0.2]], thickness = 0.01}]']


@pytest.mark.parametrize("shape", [[], ["tank.shape='cylinder'", "tank.breadth=0.3", "probe=[]"]])
def test_3d_arrow_and_polyline_baffles_are_their_2d_outlines_extruded(shape):
    """The thesis' arrow (a stem with a 0.08 m head, tip 0.15 m above the floor) across the
    breadth at x = 0.2 m, and a roof-side slanted polyline along the length: every baffle
    particle lies inside its 2D outline (grown by the wall particles' half spacing) in its
    plane and inside the tank, none closer than half a spacing to another wall particle, no
    fluid inside either outline, fluid on both sides of the arrow's stem and above its head,
    and each baffle is a body of forces.csv."""
    from sloshsph.geometry import Tank, baffle_solids_3d
    from sloshsph.probes import ForceSet

    case, engine, fluid = _built_apart(SHAPED + ["particles.dx=0.01"] + shape)
    s = engine.particles
    planes = [(0, 2), (1, 2)]  # the arrow's outline in x–z, the polyline's in y–z
    for k, baffle in enumerate(case.baffle):
        (solid,) = baffle_solids_3d(baffle, engine.tank)
        outline = Tank(solid.outline, True)
        mine = s.x[(s.kind == WALL) & (s.body == k + 1)]
        assert len(mine) > 0 and np.all(engine.tank.contains(mine, margin=0.0))
        assert np.all(outline.contains(mine[:, planes[k]], margin=-1e-9))
        assert not np.any(outline.contains(fluid[:, planes[k]], margin=0.0))
    arrow = baffle_solids_3d(case.baffle[0], engine.tank)[0].outline
    assert arrow[:, 1].max() == pytest.approx(engine.tank.lower[2] + 0.15)  # the tip at the baffle's height
    low = (fluid[:, 2] < engine.tank.lower[2] + 0.05) & (np.abs(fluid[:, 1] - 0.1) < 0.05)
    assert np.any(low & (fluid[:, 0] < 0.2 - 0.01)) and np.any(low & (fluid[:, 0] > 0.2 + 0.01))
    assert np.any((np.abs(fluid[:, 0] - 0.2) < 0.01) & (fluid[:, 2] > engine.tank.lower[2] + 0.16))
    names = ForceSet(engine).names
    assert "baffle0_fx" in names and "baffle1_fy" in names
    # the run estimate counts the blocks' fluid less the baffles' volume: in the box within 3 %
    # (measured 15 457 against 15 120 built, which also leaves out the fluid within 0.4·dx of a
    # solid; without the baffles' volume it said 16 000, 5.8 % high); in the cylinder, whose
    # layer it takes as the tank's volume below the level, within 10 % (the lattice leaves out
    # more along the curved wall: measured 19 211 against 18 300, 5 %)
    from sloshsph.setup import estimate

    assert estimate(case, 2).fluid == pytest.approx(len(fluid), rel=0.10 if shape else 0.03)


@pytest.mark.parametrize("override,key", [
    ('baffle=[{shape = "arrow", x = 0.2, height = 0.1, thickness = 0.01, head_width = 0.005}]', "baffle.0.head_width"),
    ('baffle=[{shape = "arrow", x = 0.39, height = 0.1, thickness = 0.01, head_width = 0.04}]', "baffle.0.x"),
    ('baffle=[{shape = "polyline", points = [[0.1, 0.1], [0.5, 0.1]], thickness = 0.01}]', "baffle.0.points"),
    ('baffle=[{shape = "vertical", x = 0.45, height = 0.1, thickness = 0.01}]', "baffle.0.x"),
    ('baffle=[{shape = "vertical", orientation = "longitudinal", y = 0.2, height = 0.1, thickness = 0.01}]',
     "baffle.0.y"),
    ('baffle=[{shape = "vertical", x = 0.2, height = 0.4, thickness = 0.01}]', "baffle.0.height"),
    ('baffle=[{shape = "perforated", x = 0.2, height = 0.1, thickness = 0.01, openings = 3}]', "baffle.0.openings"),
])
def test_bad_3d_plates_name_the_key(override, key):
    with pytest.raises(CaseError) as err:
        resolve_case("hydrostatic-3d", [override])
    assert str(err.value).startswith(key) and "\n" not in str(err.value), str(err.value)


def test_a_2d_baffle_refuses_the_3d_plate_keys():
    with pytest.raises(CaseError, match=r"^baffle\.0\.orientation"):
        resolve_case("kishev-2006", ['baffle=[{shape = "vertical", x = 0.3, height = 0.1, thickness = 0.006, '
                                     'orientation = "longitudinal"}]'])


@pytest.mark.parametrize("mode", [(1, 0), (0, 1), (1, 1)])
def test_the_3d_mode_start_is_the_linear_modes_velocity(mode):
    """Faltinsen & Timokha's potential: divergence-free (central differences, 1e-6 of its
    gradients) and the surface rising at a·ω·cos(kx x)·cos(ky y) with ω² = g·k·tanh(k·h)."""
    from types import SimpleNamespace

    from sloshsph.analytic import box_natural_frequency
    from sloshsph.geometry3d import mode_velocity_3d

    L, B, h, a = 0.4, 0.25, 0.1, 0.002
    block = SimpleNamespace(depth=h, wave_amplitude=a, wave_start="velocity", wave_mode=mode[0], wave_mode_y=mode[1])
    velocity = mode_velocity_3d(block, (0.0, L, 0.0, B, 0.0, h), 9.81)
    rng = np.random.default_rng(1)
    p = rng.uniform([0.02, 0.02, 0.01], [L - 0.02, B - 0.02, h - 0.01], (20, 3))
    e = 1e-6
    div = sum((np.array(velocity(*(p + e * np.eye(3)[k]).T))[k] - np.array(velocity(*(p - e * np.eye(3)[k]).T))[k])
              / (2 * e) for k in range(3))
    scale = np.max(np.abs(np.array(velocity(*p.T)))) / 0.1
    assert np.max(np.abs(div)) < 1e-6 * scale
    omega = box_natural_frequency(L, B, h, *mode)
    x, y = p[:, 0], p[:, 1]
    _, _, w = velocity(x, y, np.full(len(x), h))
    expected = a * omega * np.cos(mode[0] * np.pi * x / L) * np.cos(mode[1] * np.pi * y / B)
    np.testing.assert_allclose(w, expected, rtol=1e-12, atol=1e-15)


def test_the_prismatic_and_cylinder_tanks_distances_and_walls():
    """Signed distances against the closed forms, the inward normals, the floor, and the wall
    band: every wall particle between first_offset − Δx/2 and first_offset + (layers − ½)·Δx
    outside the surface."""
    from types import SimpleNamespace

    from sloshsph.geometry3d import cylinder_tank, prismatic_tank

    cfg = SimpleNamespace(breadth=0.4, height=0.3, width=0.6, roof=True, chamfer_bottom=[0.1, 0.05],
                          chamfer_top=[0.05, 0.05])
    prism = prismatic_tank(cfg)
    assert prism.signed_distance(np.array([[0.3, 0.2, 0.15]]))[0] == pytest.approx(-0.15)  # to the floor/roof
    assert prism.signed_distance(np.array([[0.3, 0.2, -0.1]]))[0] == pytest.approx(0.1)
    assert prism.floor_at(0.3, 0.2) == 0.0 and prism.floor_at(0.3, 0.05) == pytest.approx(0.025)
    # the chamfer's normal points in, at 45° between up and +y... for a 0.1 × 0.05 cut: along (0.05, 0.1)
    n = prism.inward_normal([0.3, 0.05, 0.025])
    assert n == pytest.approx(np.array([0.0, 0.05, 0.1]) / np.hypot(0.05, 0.1), abs=1e-6)
    cyl = cylinder_tank(SimpleNamespace(breadth=None, height=0.3, width=0.8, roof=True, head_depth=0.0))
    pts = np.array([[0.4, 0.15, 0.15], [0.4, 0.15, 0.0], [0.4, 0.15, -0.05], [-0.1, 0.15, 0.15]])
    assert cyl.signed_distance(pts) == pytest.approx([-0.15, 0.0, 0.05, 0.1], abs=1e-12)
    assert cyl.floor_at(0.4, 0.15) == 0.0 and cyl.inward_normal([0.4, 0.0, 0.15]) == pytest.approx([0, 1, 0], abs=1e-6)
    for tank in (prism, cyl):
        walls = tank.wall_particles(0.02, 3, 0.01)
        d = tank.signed_distance(walls)
        assert d.min() > 0.0 and d.max() <= 0.01 + 2.5 * 0.02 + 1e-12
        assert not np.any(tank.contains(walls))
    with pytest.raises(Exception, match="chamfer"):
        prismatic_tank(SimpleNamespace(**{**vars(cfg), "chamfer_bottom": [0.25, 0.05]}))


def test_a_six_dof_motion_sums_its_components():
    case = resolve_case("hydrostatic-3d", ["motion.type='six_dof'", "time.end=0.3", """motion.components=[
        {dof = "surge", amplitude = 0.01, period = 1.0}, {dof = "heave", amplitude = 0.005, period = 0.5},
        {dof = "roll", amplitude = 2.0, period = 1.2}, {dof = "yaw", amplitude = 3.0, period = 2.0, phase = 90.0}]"""])
    k = Engine(case).motion.at(0.2)
    assert k.d == pytest.approx([0.01 * math.sin(0.4 * math.pi), 0.0, 0.005 * math.sin(0.8 * math.pi)])
    assert np.degrees(k.angles) == pytest.approx([2.0 * math.sin(2 * math.pi * 0.2 / 1.2), 0.0,
                                                  3.0 * math.sin(math.pi * 0.2 + math.pi / 2)])
    with pytest.raises(CaseError, match=r"^motion\.type"):
        resolve_case("hydrostatic", ["motion.type='six_dof'"])


def test_a_mesh_tank_is_the_closed_surface_it_reads(tmp_path):
    """A box written as STL (trimesh) makes the same tank as the box shape: the same bounding
    box, signed distances to 1e-12, the same fluid lattice; a surface with a hole is refused
    with one line naming tank.file, as is a missing file."""
    trimesh = pytest.importorskip("trimesh")
    box = trimesh.creation.box(extents=[400.0, 200.0, 300.0])  # millimetres
    box.export(tmp_path / "tank.stl")
    case = resolve_case("hydrostatic-3d", ["tank.shape='mesh'", f"tank.file='{tmp_path / 'tank.stl'}'",
                                           "tank.scale=0.001"])
    tank = case.derived.tank
    assert tank.upper == pytest.approx([0.4, 0.2, 0.3])
    pts = np.array([[0.2, 0.1, 0.1], [0.2, 0.1, -0.05], [0.45, 0.1, 0.1]])
    assert tank.signed_distance(pts) == pytest.approx([-0.1, 0.05, 0.05], abs=1e-12)
    assert tank.floor_at(0.2, 0.1) == pytest.approx(0.0, abs=1e-12)
    assert tank.inward_normal([0.2, 0.1, 0.0]) == pytest.approx([0.0, 0.0, 1.0], abs=1e-6)
    mesh_engine, box_engine = Engine(case), Engine(resolve_case("hydrostatic-3d"))
    fluid = mesh_engine.particles.kind == 0
    np.testing.assert_allclose(mesh_engine.particles.x[fluid], box_engine.particles.x[box_engine.particles.kind == 0])
    open_box = trimesh.Trimesh(box.vertices, box.faces[:-2])  # one face's two triangles removed
    open_box.export(tmp_path / "open.stl")
    for name, match in (("open.stl", "not closed"), ("missing.stl", "not found")):
        with pytest.raises(CaseError, match=r"^tank\.file: .*" + match):
            resolve_case("hydrostatic-3d", ["tank.shape='mesh'", f"tank.file='{tmp_path / name}'"])


def test_spheric10_in_3d_is_the_2d_case_mirrored():
    """The 3D ETSIN tank takes the 2D record as its pitch: at every time its pitch is the 2D
    roll angle, and the wall it lowers (+x, the sensor's) goes down as far as the 2D case's
    left wall does (the mirror image)."""
    c2, c3 = resolve_case("spheric-10", dx=0.01), resolve_case("spheric-10-3d", dx=0.01)
    e2, e3 = Engine(c2), Engine(c3)
    for t in (0.4, 1.1, 2.7):
        k2, k3 = e2.motion.at(t), e3.motion.at(t)
        assert k3.angles[1] == pytest.approx(k2.theta, abs=1e-15)
        e2.place_walls(t)
        e3.place_walls(t)
        z2 = e2.to_lab_frame(np.array([[0.0, 0.093]]))[0, 1]
        z3 = e3.to_lab_frame(np.array([[0.9, 0.031, 0.093]]))[0, 2]
        assert z3 == pytest.approx(z2, abs=1e-12)


def test_a_fill_by_volume_is_the_layer_that_holds_it(tmp_path):
    """``[[fill]] volume``: the layer's depth from the tank's shape, against closed forms — a
    box V/(L·B); a horizontal cylinder half full at its radius, a quarter of the way up where
    the circular segment r²(θ − sin θ·cos θ) holds the volume; the 2D chamfered tank's section;
    a mesh box the same as the box — and more than the tank holds is one line naming the key."""
    from scipy.optimize import brentq

    box = resolve_case("hydrostatic-3d", ["fill=[{volume = 0.012}]"])
    assert box.fill[0].depth == pytest.approx(0.012 / (0.4 * 0.2), rel=1e-12)
    r, length = 0.9, 2.0  # road-tanker: 1.8 m diameter, 2 m long
    half = resolve_case("road-tanker", [f"fill=[{{volume = {0.5 * math.pi * r * r * length}}}]"])
    assert half.fill[0].depth == pytest.approx(r, rel=1e-9)
    theta = brentq(lambda t: r * r * (t - math.sin(t) * math.cos(t)) - 0.25 * math.pi * r * r, 0.0, math.pi)
    quarter = resolve_case("road-tanker", [f"fill=[{{volume = {0.25 * math.pi * r * r * length}}}]"])
    assert quarter.fill[0].depth == pytest.approx(r - r * math.cos(theta), rel=1e-9)
    # delorme-prismatic: the 2D chamfered section; below its bottom chamfer's top the area is
    # the trapezoid (w − 2c + h·c/ch)·h for a depth h (c, ch: the chamfer's width and height)
    case = resolve_case("delorme-prismatic")
    w, (c, ch) = case.tank.width, case.tank.chamfer_bottom
    h = 0.5 * ch
    layer = resolve_case("delorme-prismatic", [f"fill=[{{volume = {(w - 2 * c + h * c / ch) * h}}}]"])
    assert layer.fill[0].depth == pytest.approx(h, rel=1e-9)
    trimesh = pytest.importorskip("trimesh")
    trimesh.creation.box(extents=[0.4, 0.2, 0.3]).export(tmp_path / "tank.stl")
    mesh = resolve_case("hydrostatic-3d", ["tank.shape='mesh'", f"tank.file='{tmp_path / 'tank.stl'}'",
                                           "fill=[{volume = 0.012}]"])
    assert mesh.fill[0].depth == pytest.approx(box.fill[0].depth, rel=1e-6)  # STL: single-precision vertices
    with pytest.raises(CaseError, match=r"^fill\.0\.volume: 0\.05 m³ is not less than the tank holds \(0\.024 m³\)$"):
        resolve_case("hydrostatic-3d", ["fill=[{volume = 0.05}]"])
    with pytest.raises(CaseError, match=r"^fill\.0"):
        resolve_case("hydrostatic-3d", ["fill=[{volume = 0.01, depth = 0.1}]"])


def test_a_cylinder_with_dished_heads():
    """Semi-ellipsoidal heads of depth a: the tank's volume is the shell's πr²(L − 2a) plus two
    half-ellipsoids (2/3)πr²a each, half of it below the axis; the signed distance is exact
    on the axis (to the poles) and along the shell, zero on a head's surface; the wall
    particles lie in their band outside it, every fluid particle inside, and a probe beyond
    the shorter reach of a head is refused naming the key."""
    from sloshsph.geometry3d import CylinderTank

    r, length, a = 0.5, 3.0, 0.25
    tank = CylinderTank(2 * r, length, a)
    full = math.pi * r * r * (length - 2 * a) + 2 * (2.0 / 3.0) * math.pi * r * r * a
    assert tank.volume_below(2 * r) == pytest.approx(full, rel=1e-12)
    assert tank.volume_below(r) == pytest.approx(0.5 * full, rel=1e-12)
    surface = [a - a * math.cos(0.7), r, r - r * math.sin(0.7)]  # on the left head, below the axis
    pts = np.array([[0.1, r, r], [-0.1, r, r], [1.5, r, 0.2], surface])
    assert tank.signed_distance(pts) == pytest.approx([-0.1, 0.1, -0.2, 0.0], abs=1e-12)
    case = resolve_case("road-tanker", ["tank.head_depth=0.45", "probe=[]"])
    engine = Engine(case)
    s = engine.particles
    walls, fluid = s.x[s.kind == WALL], s.x[s.kind == 0]
    d = engine.tank.signed_distance(walls)
    spacing = case.derived.walls.spacing
    assert d.min() > case.derived.walls.first_offset - 0.5 * spacing - 1e-9
    assert np.all(engine.tank.signed_distance(fluid) < 0)
    assert fluid[:, 0].min() > 0.0 and fluid[:, 0].max() < case.tank.width
    with pytest.raises(CaseError, match=r"^probe\.0\.position"):
        resolve_case("road-tanker", ["tank.head_depth=0.45"])
    with pytest.raises(CaseError, match=r"^tank\.head_depth"):
        resolve_case("hydrostatic-3d", ["tank.head_depth=0.05"])
