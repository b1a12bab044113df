"""Transducer realism: a pressure probe with a bandwidth (``low_pass`` [Hz]) reads the
first-order low-pass of the pressure, updated at every time step.

* in a still tank it reads the hydrostatic pressure as the point probe does (0.5 %: both
  settle to ρg(H − y) within the acoustic noise);
* on a dam-break impact it equals the same first-order filter applied afterwards to the
  instantaneous probe sampled at about every step (2 % of the peak: the offline filter holds
  each sample over its interval, the online one each step's value), and its peak is lower;
* the fluid evolves to the last bit as without the filtered probe, and a run stopped and
  resumed reads the same (the filter's state is in the checkpoint)."""

import json
import math
import numpy as np
import pytest

import sloshsph as ss
from sloshsph.setup import resolve_case
from tests.resume import split_and_straight

LOBOVSKY_SENSOR2 = [1.61, 0.015]


def _filtered_case(name, cut, extra=(), dx=0.01, end=0.5):
    case = resolve_case(name, ["output.snapshots=false", "output.plots=false", *extra], dx=dx, end_time=end)
    probes = [p.model_dump() for p in case.probe]
    raw = next(p for p in probes if p["type"] == "pressure")
    probes.append({**raw, "name": "filtered", "low_pass": cut})
    return case.replace({"probe": probes})


def test_a_filtered_transducer_reads_the_still_tank_as_the_point_probe():
    case = _filtered_case("hydrostatic", 50.0, end=1.5)
    res = ss.run(case, progress=False)
    t = res.series["time"]
    late = t > 1.0
    assert res.series["filtered"][late].mean() == pytest.approx(res.series["p_bottom"][late].mean(), rel=0.005)


def test_a_filtered_transducer_is_the_low_pass_of_the_pressure_and_changes_nothing_else():
    cut = 200.0
    plain = resolve_case("dam-break-lobovsky", ["output.snapshots=false", "output.plots=false",
                                                "output.probe_interval=2e-5"], dx=0.01, end_time=0.5)
    case = _filtered_case("dam-break-lobovsky", cut, ["output.probe_interval=2e-5"])
    a, b = ss.run(plain, progress=False), ss.run(case, progress=False)
    sa, sb = a.particles, b.particles
    assert np.array_equal(sa.x, sb.x) and np.array_equal(sa.v, sb.v) and np.array_equal(sa.rho, sb.rho)
    t, raw, online = b.series["time"], b.series["sensor1"], b.series["filtered"]
    tau = 1.0 / (2.0 * math.pi * cut)
    offline = np.empty_like(raw)
    offline[0] = raw[0]
    for k in range(1, len(t)):
        offline[k] = offline[k - 1] - math.expm1(-(t[k] - t[k - 1]) / tau) * (raw[k] - offline[k - 1])
    peak = raw.max()
    # the filter holds each step's end pressure over the step; the rows are interpolated at
    # 20 µs between steps: the two differ by about dt/(2τ) of one step's rise, 3.5 % of the peak
    # at the impact (2 % while the rows were the steps themselves)
    assert np.max(np.abs(online - offline)) < 0.04 * peak
    assert online.max() < 0.97 * peak  # the impact's spike is cut (measured 0.94 of the raw peak at 200 Hz)


def test_a_resumed_run_reads_its_filtered_transducer_as_a_run_straight_through(tmp_path):
    base = ["dam-break-lobovsky", "--dx", "0.01", "-q", "--set", "output.snapshots=false",
            "--set", "output.plots=false", "--set", "output.report=false", "--set", "probe.0.low_pass=300.0"]
    ext, straight = split_and_straight(tmp_path, base, 0.2, 0.45)
    assert (ext / "probes.csv").read_text() == (straight / "probes.csv").read_text()
    summary = json.loads((straight / "summary.json").read_text())
    assert summary["status"] == "completed"
