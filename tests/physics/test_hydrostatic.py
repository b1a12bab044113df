"""A tank at rest: the bottom pressure settles to ρ·g·(H − y) with every wall treatment.

Reference: hydrostatics.  The probe samples one smoothing length h above the bottom (see
``sloshsph.probes``), so the reference is ρ0·g·(H − h).  Tolerance 3 % (the issue's bar);
the settled value is the mean over the last 0.5 s, which averages out the residual acoustic
and sloshing oscillations started by the release of the lattice.
"""

import numpy as np
import pytest

from sloshsph.boundaries import BOUNDARIES
from sloshsph.setup import resolve_case
from sloshsph.api import run


@pytest.mark.parametrize("boundary", list(BOUNDARIES))
def test_hydrostatic_pressure_at_bottom_probe(boundary):
    case = resolve_case("hydrostatic", [f"sph.boundary={boundary}"])
    result = run(case, None, progress=False)
    t = result.series["time"]
    p = result.series["p_bottom"]
    settled = p[t >= case.time.end - 0.5].mean()
    depth = case.fill[0].depth - case.derived.h
    expected = case.fluid.density * 9.81 * depth
    assert abs(settled / expected - 1.0) < 0.03, (settled, expected)
    assert result.summary["leaked_particles"] == 0
    # the free surface stays where it was (within one particle spacing)
    surface = result.series["surface"][t >= case.time.end - 0.5].mean()
    assert abs(surface - case.fill[0].depth) < case.particles.dx


def test_repulsive_wall_alone_holds_the_column():
    """With the thesis' zero-pressure virtual particles the Coulomb force alone holds the
    water up: no particle leaks, the column stays within a spacing of its height."""
    case = resolve_case("hydrostatic", ["sph.wall_pressure=zero", "time.end=1.0"])
    result = run(case, None, progress=False)
    assert result.summary["leaked_particles"] == 0
    s = result.engine.particles
    fluid = s.kind == 0
    assert s.x[fluid, 1].min() > 0.0  # nothing below the wall line
    top = np.percentile(s.x[fluid, 1], 99)
    assert abs(top - case.fill[0].depth) < 1.5 * case.particles.dx


@pytest.mark.parametrize("scheme", [
    ["sph.riemann.type='low_dissipation'", "sph.density_diffusion.type='none'"],
    ["sph.density_diffusion.type='antuono'"],
    ["sph.kernel_gradient_correction='conservative'"],
], ids=["riemann", "antuono", "kgc"])
def test_the_corrections_keep_the_hydrostatic_pressure(scheme):
    """The same 3 % bar for Riemann-solver SPH (with its hydrostatic flux removed: without it the
    bottom pressure drains by a third in 1.5 s), Antuono et al.'s diffusion and the kernel-gradient
    correction, at the default resolution, with no leaks."""
    case = resolve_case("hydrostatic", scheme)
    result = run(case, None, progress=False)
    t, p = result.series["time"], result.series["p_bottom"]
    settled = p[t >= case.time.end - 0.5].mean()
    expected = case.fluid.density * 9.81 * (case.fill[0].depth - case.derived.h)
    assert abs(settled / expected - 1.0) < 0.03, (settled, expected)
    assert result.summary["leaked_particles"] == 0
