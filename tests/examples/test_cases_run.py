"""Every built-in case runs a few steps with each registry entry, and writes its outputs."""

import json
import os
import re
import subprocess
import sys

import numba
import numpy as np
import pytest

from sloshsph.boundaries import BOUNDARIES
from sloshsph.config import builtin_case_names
from sloshsph.setup import estimate, resolve_case
from sloshsph.integrators import INTEGRATORS
from sloshsph.io import read_probes_csv, read_snapshots
from sloshsph.kernels import KERNELS
from sloshsph.api import run

# summary keys that vary: timings, and each run's own id (run-id.json)
TIMING = {"threads", "thread_steps", "wall_seconds", "compile_seconds", "particle_steps_per_second", "run_id"}


@pytest.mark.parametrize("name", builtin_case_names())
def test_builtin_case_runs_a_few_steps(name, tmp_path):
    case = resolve_case(name)
    # a five-hundredth of the run, at most a dozen steps (spheric-10-3d: 300 000 particles)
    end = case.time.end * min(1 / 500, 12 / max(estimate(case, 2).steps, 1))
    case = resolve_case(name, [f"time.output_interval={end / 2}", f"time.end={end}"])
    result = run(case, tmp_path, progress=False)
    assert result.summary["steps"] > 0 and result.summary["status"] == "completed"
    for file in ["config.toml", "probes.csv", "summary.json", "snapshots.h5", "particles.png"]:
        assert (tmp_path / file).is_file(), file
    summary = json.loads((tmp_path / "summary.json").read_text())
    for key in ["particles_fluid", "particles_boundary", "steps", "wall_seconds", "compile_seconds",
                "particle_steps_per_second", "leaked_particles", "probe_max"]:
        assert key in summary
    probes = read_probes_csv(tmp_path / "probes.csv")
    assert list(probes) == ["time", *[p.name for p in case.probe]]
    assert len(read_snapshots(tmp_path / "snapshots.h5")) >= 2


@pytest.mark.parametrize("option", [f"sph.kernel={k}" for k in KERNELS]
                         + [f"sph.boundary={b}" for b in BOUNDARIES]
                         + [f"time.integrator={i}" for i in INTEGRATORS]
                         + ["sph.symmetrization=max", "sph.density=summation", "sph.variable_h=true",
                            "sph.neighbors=all_pairs", "sph.xsph=0.5", "sph.wall_pressure=zero",
                            "sph.density_diffusion.type=molteni", "sph.density_diffusion.type=none",
                            "time.dt=5e-5", "sph.artificial_viscosity.beta=1.0"])
def test_every_option_runs_and_stays_finite(option):
    case = resolve_case("hydrostatic", [option, "time.end=0.02", "output.snapshots=false"], dx=0.02)
    result = run(case, None, progress=False)
    s = result.engine.particles
    assert result.summary["steps"] > 5
    assert np.all(np.isfinite(s.x)) and np.all(np.isfinite(s.rho))
    assert result.summary["leaked_particles"] == 0


def test_cell_list_and_all_pairs_give_the_same_run():
    runs = []
    for search in ["cell_list", "all_pairs"]:
        case = resolve_case("hydrostatic", [f"sph.neighbors={search}", "time.end=0.01",
                                            "output.snapshots=false", "sph.sort_interval=0"], dx=0.02)
        runs.append(run(case, None, progress=False).engine.particles)
    a, b = runs
    assert np.allclose(a.x, b.x, rtol=0, atol=1e-12) and np.allclose(a.rho, b.rho, rtol=1e-12)


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs two cores")
def test_threads_option_sets_the_count_and_not_the_result(tmp_path):
    # the pair loop's sums run in a fixed order whatever the thread count (README, "Parameter
    # studies"), so one and two threads must give the same run to the last bit: summary.json
    # holds doubles at full precision — the end time is the sum of ~300 steps, each from the
    # pair loop's maxima, and the probe maxima — where a different summation order would show
    runs = []
    for threads in (1, 2):
        out = tmp_path / f"t{threads}"
        result = subprocess.run([sys.executable, "-m", "sloshsph", "run", "benchmark-dam-break", "--dx", "0.05",
                                 "--end-time", "0.05", "--set", "output.snapshots=false",
                                 "--set", "output.loads_from=0", "--threads", str(threads), "-q", "-o", str(out)],
                                capture_output=True, text=True, timeout=300)
        assert result.returncode == 0, result.stderr
        # the printed summary gives the probe maxima with their units (the case has a
        # pressure transducer [Pa] and a surge-front probe [m])
        assert re.search(r"max \S+\s+[-\d.e+]+ Pa at t = ", result.stderr), result.stderr
        assert re.search(r"max \S+\s+[-\d.e+]+ m at t = ", result.stderr), result.stderr
        summary = json.loads((out / "summary.json").read_text())
        assert summary["threads"] == threads and summary["steps"] > 100
        runs.append(({k: v for k, v in summary.items() if k not in TIMING}, (out / "probes.csv").read_text()))
    assert runs[0] == runs[1]


def test_first_run_into_an_empty_cache_equals_its_rerun(tmp_path):
    # a process that has just compiled the parallel kernels computes differently in the last
    # bits from one that loads them from the cache (before the fix this pair of runs ended with
    # dt_max and the tank's force maxima apart in the 15th-16th digit), so the first run
    # compiles them in a child process and loads them like every later run
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba")}
    runs = []
    for k in range(2):
        out = tmp_path / f"run{k}"
        result = subprocess.run([sys.executable, "-m", "sloshsph", "run", "benchmark-dam-break", "--dx", "0.05",
                                 "--end-time", "0.05", "--set", "output.snapshots=false", "--set", "output.plots=false",
                                 "-q", "-o", str(out)], capture_output=True, text=True, timeout=600, env=env)
        assert result.returncode == 0, result.stderr
        assert ("compiling the kernels" in result.stderr) == (k == 0), result.stderr
        assert "compiles the kernels itself" not in result.stderr, result.stderr
        summary = json.loads((out / "summary.json").read_text())
        runs.append(({k: v for k, v in summary.items() if k not in TIMING}, (out / "probes.csv").read_text(),
                     (out / "forces.csv").read_text()))
    assert runs[0] == runs[1]
