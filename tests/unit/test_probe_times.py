"""Probe rows at exact multiples of output.probe_interval, linearly interpolated in time
between the samples either side (an FFT of probes.csv needs no resampling).  A quantity linear
in time is interpolated exactly: the check of the weights and of the row layout."""

import numpy as np
import pytest

import sloshsph as ss
from sloshsph.simulation import Loop, record_probe_times


def linear(t: float) -> list[float]:
    """[t, two probes, one force, one motion column], each linear in t."""
    return [t, 1.0 + 3.0 * t, -2.0 * t, 5.0 - t, 10.0 * t]


def test_rows_at_each_probe_time_a_step_passes_interpolated_exactly_for_a_linear_signal():
    loop = Loop(next_probe=0.001)
    loop.pre = linear(0.00043)
    record_probe_times(loop, linear(0.00317), 0.001, probes=2, forces=1)  # one step past 0.001, 0.002, 0.003
    assert loop.times == pytest.approx([0.001, 0.002, 0.003], abs=1e-15)
    expected = np.array([linear(t)[1:] for t in loop.times])
    assert np.array(loop.rows) == pytest.approx(expected[:, :2], abs=1e-12)
    assert np.array(loop.force_rows) == pytest.approx(expected[:, 2:3], abs=1e-12)
    assert np.array(loop.motion_rows) == pytest.approx(expected[:, 3:], abs=1e-12)
    assert loop.next_probe == pytest.approx(0.004)


def test_the_first_sample_is_taken_as_it_is():
    loop = Loop()
    record_probe_times(loop, linear(0.0), 0.001, probes=2, forces=0)
    assert loop.times == [0.0] and loop.rows == [[1.0, 0.0]] and loop.force_rows == []
    assert loop.motion_rows == [[5.0, 0.0]]


def test_a_run_writes_its_probes_at_multiples_of_the_interval(tmp_path):
    """kishev-2006 for 0.05 s at its 1 ms interval: 51 rows at k ms (the steps are ~0.1–0.9 ms
    long and not aligned with them); the still water's probes stay hydrostatic to 2 %."""
    case = ss.load_case("kishev-2006", set={"output.plots": False, "output.report": False,
                                            "output.snapshots": False}, end_time=0.05)
    res = ss.run(case, None, progress=False)
    t = res.series["time"]
    assert len(t) == 51 and np.allclose(t, 0.001 * np.arange(51), rtol=0, atol=1e-12)
    rho, g = case.fluid.density, case.derived.g
    assert np.all(np.abs(res.series["left_20mm"][5:] / (rho * g * (0.12 - 0.02)) - 1) < 0.02)
