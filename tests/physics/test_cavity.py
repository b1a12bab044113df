"""Lid-driven cavity at Re = 1 (the thesis' micro-cavity) against Jurjević (1999).

Reference: Jurjević's finite-element u-profile along the vertical centre line (as digitised
by DuMux), at 40 × 40 particles.
"""

import numpy as np
import pytest

from sloshsph.setup import resolve_case
from sloshsph.reference import load
from sloshsph.api import run


@pytest.fixture(scope="module")
def profile():
    case = resolve_case("cavity", ["output.snapshots=false"], end_time=0.4)
    result = run(case, None, progress=False)
    s = result.engine.particles
    fluid = s.kind == 0
    x, v = s.x[fluid], s.v[fluid]
    L, U = case.tank.width, case.tank.lid_velocity
    band = np.abs(x[:, 0] - 0.5 * L) < 0.75 * case.particles.dx
    ys = np.linspace(0.1, 0.9, 17)
    u = np.array([v[band & (np.abs(x[:, 1] - y * L) < 0.05 * L), 0].mean() / U for y in ys])
    _, ref = load("cavity_Re1_Jurjevic1999_u_vertical_centerline_num_dumux")
    return ys, u, np.interp(ys, ref[:, 2], ref[:, 0]), result


def test_vortex_sense_and_reversal_point(profile):
    ys, u, ref, result = profile
    assert result.summary["leaked_particles"] == 0
    # the flow follows the lid near the top and returns below: same signs as the reference
    assert np.all(np.sign(u[ys >= 0.85]) > 0) and np.all(np.sign(u[ys <= 0.65]) < 0)
    crossing = np.interp(0.0, u[::-1], ys[::-1])  # u decreases... find where it changes sign
    ref_crossing = np.interp(0.0, ref[::-1], ys[::-1])
    assert abs(crossing - ref_crossing) < 0.05, (crossing, ref_crossing)  # 2 particle spacings
    assert abs(ys[np.argmin(u)] - ys[np.argmin(ref)]) <= 0.1


def test_velocity_profile_within_five_percent_of_lid_speed(profile):
    """|u − u_FE| < 0.05·U along the centre line: the no-slip image velocity of the walls
    (Adami et al. 2012) carries the lid's shear into the fluid; without it the return flow is
    ~25 % too weak at this resolution.  5 %: about the spread between Jurjević's experiment
    and his FE solution at mid-depth."""
    ys, u, ref, _ = profile
    assert np.max(np.abs(u - ref)) < 0.05, np.round(u - ref, 3)
