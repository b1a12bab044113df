"""The run figures' layout and colour scales (particles.png, velocity.png): a grid near 4:3,
not a strip, and a speed scale that follows the run."""

import numpy as np
import pytest

from sloshsph.plots import colour_scale, panel_grid, reference_speed, speed_scale
from sloshsph.setup import resolve_case


@pytest.mark.parametrize("count, aspect, shape", [
    (4, 2.0, (2, 2)),   # a wide tank (Kishev's 0.6 x 0.3 m): 2 x 2, not a 1 x 4 strip
    (4, 6.0, (4, 1)),   # a very long, shallow one: one panel a row
    (4, 0.5, (1, 4)),   # a tall one: one row
    (1, 2.0, (1, 1)),
    (3, 0.8, (1, 3)),   # the 3D figure's two slices and view of a squarish tank
])
def test_panel_grid_is_near_four_by_three(count, aspect, shape):
    nrow, ncol = panel_grid(count, aspect)
    assert (nrow, ncol) == shape
    assert nrow * ncol >= count and (nrow - 1) * ncol < count  # no empty row


def _snapshots(rng, scale):
    """Two snapshots of 1000 fluid particles with speeds up to ``scale`` and 200 wall ones
    moving fast (a wall's speed must not enter the fluid's scale)."""
    snaps = []
    for _ in range(2):
        kind = np.r_[np.zeros(1000, np.int8), np.ones(200, np.int8)]
        v = rng.normal(size=(1200, 2)) * scale
        v[1000:] *= 100.0
        snaps.append({"kind": kind, "v": v})
    return snaps


def test_speed_scale_is_the_fluids_99th_percentile_not_a_fixed_top():
    case = resolve_case("kishev-2006", [])
    rng = np.random.default_rng(3)
    gentle, fast = _snapshots(rng, 0.02), _snapshots(rng, 0.5)
    for snaps in (gentle, fast):
        speeds = np.concatenate([np.linalg.norm(s["v"][s["kind"] == 0], axis=1) for s in snaps])
        assert speed_scale(case, snaps) == pytest.approx(np.percentile(speeds, 99.0), rel=1e-12)
        assert colour_scale(case, "speed", snaps)[:2] == (0.0, speed_scale(case, snaps))
    # a gentle roll gets its own scale, well under the 2 m/s of old and the free-fall speed
    assert speed_scale(case, gentle) < 0.1 < reference_speed(case) < 2.0
    assert speed_scale(case, fast) > 10 * speed_scale(case, gentle)
    # without snapshots (or with none) the reference speed sqrt(2 g H), as before
    assert speed_scale(case) == speed_scale(case, []) == pytest.approx(np.sqrt(2 * 9.81 * 0.12), rel=1e-3)
    # a still tank: at least 1 % of the reference, never a 0-0 scale
    still = [{"kind": np.zeros(10, np.int8), "v": np.zeros((10, 2))}]
    assert speed_scale(case, still) == pytest.approx(0.01 * reference_speed(case))


def test_study_axes_carry_units():
    """study.png's parameter axes: the key and its unit from the schema."""
    from sloshsph.plots import metric_unit, parameter_label

    assert parameter_label("motion.period") == "motion.period [s]"
    assert parameter_label("fill.0.depth") == "fill.0.depth [m]"
    assert parameter_label("baffle") == "baffle"
    assert parameter_label("motion.amplitude", resolve_case("akyildiz-2006-pitch", [])) == "motion.amplitude [deg]"
    assert [metric_unit(m) for m in ("peak.left_20mm", "max_pitch", "leaked_particles")] == ["Pa", "deg", ""]
