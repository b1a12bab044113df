"""One set of Coulomb constants holds every built-in case at every tested resolution.

The thesis' claim (SPEC.md §1): the Coulomb wall needs no recalibration between problems or
resolutions.  With the dimensionless defaults (k_c = 0.2, r0 = dx/2, K·q_f·q_w =
k_c·(c0/10)²·r0) each built-in case runs through its wall impacts at two resolutions (dx and
dx/2), with the default extrapolated wall pressure and with the thesis' zero-pressure virtual
particles, where the Coulomb force alone holds the fluid — and no particle crosses a wall.
"""

import numpy as np
import pytest

from sloshsph.setup import resolve_case
from sloshsph.api import run

# case, coarse dx [m], end time [s] covering the first wall impact(s)
CASES = [
    ("hydrostatic", 0.02, 0.5),
    ("dam-break-koshizuka", 0.00973, 0.4),
    ("dam-break-lobovsky", 0.02, 0.6),
    ("dam-break-cruchaga", 0.0065, 0.45),
    ("dam-break-monaghan", 0.01, 0.7),
    ("cavity", 5.0e-5, 0.1),
]


@pytest.mark.parametrize("wall_pressure", ["auto", "zero"])
@pytest.mark.parametrize("refine", [1, 2])
@pytest.mark.parametrize("name,dx,end", CASES)
def test_default_coulomb_constants_hold_without_leaks(name, dx, end, refine, wall_pressure):
    case = resolve_case(name, [f"sph.wall_pressure={wall_pressure}", "output.snapshots=false"],
                        dx=dx / refine, end_time=end)
    assert case.sph.boundary == "coulomb" and case.sph.coulomb.strength == 0.2
    result = run(case, None, progress=False)
    assert result.summary["status"] == "completed"
    assert result.summary["leaked_particles"] == 0


L_KOSHIZUKA = 0.146  # the column's width [m]


def _koshizuka(dim: int):
    """Koshizuka & Oka's column at dx = L/20, in 2D or in a box 8 particles thin (as
    ``sloshsph validate quasi-2d``)."""
    dx = L_KOSHIZUKA / 20
    breadth = 8 * dx
    three = [("tank.shape", "box"), ("tank.breadth", breadth), ("fill.0.y", [0.0, breadth]),
             ("fill.0.z", [0.0, 0.292])] if dim == 3 else []
    return resolve_case("dam-break-koshizuka", ["output.snapshots=false", *three], dx=dx, end_time=0.25)


def _opening_barrier(case) -> tuple[float, float]:
    """(energy [m²/s²] per unit mass the left wall's repulsion takes from a particle that goes
    along the wall normal through the centre of the widest opening of the wall lattice —
    between two wall particles in 2D, four in 3D — from the fluid side up to the first
    layer's plane; the wall's load scale U²(1 + 1/Re_dx) [m²/s²])."""
    from sloshsph.boundaries import WallScales
    from sloshsph.geometry import wall_particles
    from sloshsph.physics.repulsion import repulsion

    d = case.derived
    walls_at = d.walls
    dim = d.dim
    if dim == 2:
        walls = wall_particles(d.tank, walls_at.spacing, walls_at.layers, walls_at.first_offset)
    else:
        walls = d.tank.wall_particles(walls_at.spacing, walls_at.layers, walls_at.first_offset)
    first = walls[np.abs(walls[:, 0] + walls_at.first_offset) < 1e-9]  # the left wall's first layer
    centre = [-walls_at.first_offset]
    for axis in range(1, dim):  # the middle of a lattice cell near mid-breadth and 0.15 m up
        target = 0.15 if axis == dim - 1 else 0.5 * float(d.tank.upper[1])
        coords = np.unique(np.round(first[:, axis], 12))
        k = int(np.searchsorted(coords, target))
        centre.append(0.5 * (coords[k - 1] + coords[k]))
    centre = np.array(centre)
    near = walls[np.linalg.norm(walls - centre, axis=1) < 3.0 * walls_at.spacing]
    xs = np.linspace(centre[0] + 1.5 * walls_at.spacing, centre[0], 1501)  # from the fluid side to the plane
    force = []
    for x in xs:
        point = centre.copy()
        point[0] = x
        x_fw = point - near
        r = np.linalg.norm(x_fw, axis=1)
        force.append(sum(repulsion(d.law, float(rk)) * x_fw[k, 0] for k, rk in enumerate(r)))
    energy = float(np.sum(0.5 * (np.array(force[1:]) + np.array(force[:-1])) * (xs[:-1] - xs[1:])))
    return energy, WallScales(d.dx, d.sound_speed, case.fluid.viscosity).load_scale()


def test_coulomb_wall_bars_the_3d_lattice_holes_as_the_2d_gaps():
    """The Coulomb wall's widest opening holds in 3D as in 2D.

    In 3D the end wall's square lattice opens, between four wall particles, a hole whose
    centre is Δx_vp/√2 from each: with the 2D cut-off r0 = 0.75·Δx_vp the repulsion barely
    reached it, and Koshizuka's column in a box 8 particles thin (the quasi-2d validation,
    dx = L/20, 0.25 s, 6 400 particles) leaked two particles through its centre at t = 0.2475 s
    — pushed by a ±4 kPa pressure noise at a creeping 0.2 m/s, 8·dx under the free surface.
    The barrier there, n·K·q_f·q_w·(1/a − 1/r0), was 0.048·U² per unit mass against the
    2D gap's k_c·U² = 0.2·U²; r0 = (1 + 2^(1−d))·a (0.884·Δx_vp in 3D) makes it k_c·U² in both.

    Checked here without a run (the 6 400-particle run takes 4 min on a core; no smaller thin
    tank tried, at dx = L/8 to L/14 up to 0.6 s, leaked with the old cut-off): the energy the
    wall's actual lattice and law take from a particle on its way through the opening's
    centre, from the fluid side to the first layer, in 2D and 3D.  Tolerance: the 3D barrier
    0.95–1.10 times the 2D one (measured 1.027: the wall lattice's z spacing in a 0.4 m high
    tank is 0.996·dx, not dx, and the second layer adds its share; the trapezoidal sum over
    1 500 steps is good to 1e-4); before the change it was 0.25 times.  The 2D barrier is
    k_c·U² to 3 % (measured −1.6 %, the same z spacing), and the 3D cut-off stays below the
    fluid's rest distance Δx_vp from the first layer, so a wall at rest pushes nothing."""
    barrier_2d, u2 = _opening_barrier(_koshizuka(2))
    case_3d = _koshizuka(3)
    barrier_3d, u2_3d = _opening_barrier(case_3d)
    strength = case_3d.sph.coulomb.strength
    assert barrier_2d == pytest.approx(strength * u2, rel=0.03)
    assert 0.95 <= barrier_3d / barrier_2d <= 1.10, barrier_3d / barrier_2d
    assert case_3d.derived.law.r0 < case_3d.derived.walls.spacing
