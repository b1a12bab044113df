"""One set of Coulomb constants holds every built-in case at every tested resolution.

The thesis' claim (SPEC.md §1): the Coulomb wall needs no recalibration between problems or
resolutions.  With the dimensionless defaults (k_c = 0.2, r0 = dx/2, K·q_f·q_w =
k_c·(c0/10)²·r0) each built-in case runs through its wall impacts at two resolutions (dx and
dx/2), with the default extrapolated wall pressure and with the thesis' zero-pressure virtual
particles, where the Coulomb force alone holds the fluid — and no particle crosses a wall.
"""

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
