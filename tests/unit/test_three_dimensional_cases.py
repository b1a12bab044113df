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


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_the_3d_placement_is_a_rigid_rotation(axis):
    """place_rigid_3d = P + d + R(X − P) from the NumPy transform, the velocity ω × r + d',
    the acceleration α × r + ω × (ω × r) + d'', and the distances between wall points kept
    to round-off."""
    rng = np.random.default_rng(axis)
    x_tank = rng.uniform(0, 1, (50, 3))
    kind = np.full(50, WALL, np.int8)
    pivot = np.array([0.5, 0.2, 0.1])
    k = Kinematics(np.array([0.01, -0.02, 0.03]), np.array([0.1, 0.2, -0.3]), np.array([1.0, -2.0, 0.5]),
                   theta=0.3, omega=-0.7, alpha=2.0, axis=axis)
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
    # the right-hand rule: about x, y turns towards z; about y, z towards x; about z, x towards y
    a, b = (axis + 1) % 3, (axis + 2) % 3
    e = np.zeros(3)
    e[a] = 1.0
    assert axis_rotation(axis, 0.0, 1.0) @ e == pytest.approx(np.eye(3)[b])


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
        assert k.axis == 1 and k.theta == pytest.approx(math.radians(4.0) * math.sin(2 * math.pi * t / 1.5))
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
    ("sph.shifting.type='delta_plus'", "sph.shifting.type"),
    ("sph.density_diffusion.type='antuono'", "sph.density_diffusion.type"),
    ("sph.kernel_gradient_correction='consistent'", "sph.kernel_gradient_correction"),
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


def test_a_bad_3d_case_is_one_line_and_exit_2(tmp_path):
    result = cli("run", "hydrostatic-3d", "--set", "fill.0.depth=0.5", "-o", str(tmp_path / "o"))
    assert result.returncode == 2 and "Traceback" not in result.stderr + result.stdout
    lines = [line for line in result.stderr.strip().splitlines() if line.strip()]
    assert len(lines) == 1 and "fill.0.depth" in lines[0]
