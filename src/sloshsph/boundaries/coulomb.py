"""SPH-Coulomb wall (the thesis' contribution).

Wall = layers of virtual particles that take part in the SPH sums (density rate, pressure
gradient with their own pressure, viscosity and XSPH with the wall velocity; Liu & Liu 2003)
and push each fluid particle within a cut-off ``r0`` back with an inverse-square repulsion

    a_i += K·q_f·q_w · x_ij / r³      (magnitude K·q_f·q_w / r², r < r0).

Units: ``K·q_f·q_w`` is an acceleration × length² [m³/s²].  The thesis quotes K with
charges q = 5 and r0 = 5 mm but its units are loose; to make one set of constants hold at
every scale and resolution we write ``K·q_f·q_w = k_c·U²·(1 + 1/Re_dx)·r0`` with the
velocity scale ``U = c0/10`` (the maximum flow speed the sound speed was chosen for,
Monaghan 1994), the cell Reynolds number ``Re_dx = U·dx/ν`` (see
:func:`sloshsph.boundaries.load_scale`; it matters only for creeping flows) and
``r0`` from :func:`default_cutoff` (dx/2 for the thesis' virtual particles).
``k_c`` (``sph.coulomb.strength``) is then dimensionless, and the gap at which one wall
particle holds a given pressure is the same fraction of dx at every resolution and scale.
"""

from numba import njit


def default_cutoff(case) -> float:
    """r0 [m] when ``cutoff = "auto"``.

    Zero-pressure virtual particles (the thesis): r0 = dx/2, the initial fluid–wall distance
    (the thesis used 5 mm at dx ≈ 10 mm).  Walls with a pressure: r0 = 0.75·Δx_vp — the fluid
    starts Δx_vp from the first layer (no force at rest), while a particle squeezed between
    two wall particles (Δx_vp/2 from each) still meets the repulsion: with r0 = Δx_vp/2 that
    gap had no barrier and a Kishev impact pushed one particle through.
    """
    if case.walls_have_pressure():
        return 0.75 * case.boundary_spacing()
    return 0.5 * case.particles.dx

MODE = 0


def resolve(case):
    """Return ``(kqq [m³/s²], r0 [m])`` of a case."""
    cfg = case.sph.coulomb
    r0 = default_cutoff(case) if cfg.cutoff == "auto" else float(cfg.cutoff)
    if cfg.constant == "auto":
        from . import load_scale

        kqq = cfg.strength * load_scale(case) * r0
    else:
        kqq = float(cfg.constant) * cfg.charge_fluid * cfg.charge_wall
    return kqq, r0


@njit(cache=True, error_model="numpy", fastmath=True, inline="always")
def coulomb_factor(r, r0, kqq):
    """Scalar s with a_i += s·x_ij: ``K·q_f·q_w / r³`` for r < r0, else 0."""
    if r >= r0 or r <= 0.0:
        return 0.0
    return kqq / (r * r * r)
