"""A toy wall treatment registered from one file (tests/examples/toy_wall.py) takes its place in
every stage — placement, pressure rule, pair force — without an edit to sloshsph: the case
schema accepts its name, the pair loop compiles its force law, and a hydrostatic tank stays
in it."""

import json
import os
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent

SCRIPT = """
import json, sys
import numpy as np
import toy_wall
import sloshsph as ss
from sloshsph.physics.repulsion import repulsion

case = ss.load_case("hydrostatic", dx=0.02, set={"sph.boundary": "toy_spring", "time.end": 0.3,
                                                 "output.snapshots": False})
law = case.derived.law
res = ss.run(case, sys.argv[1], progress=False)
e = res.engine
fluid = e.particles.kind == 0
# the fluid's mean pressure at the floor probe against ρ·g·(depth − h): the springs hold it up
print(json.dumps({"law": type(law).__name__, "r0": law.r0, "stiffness": law.stiffness,
                  "s_half": repulsion(law, 0.5 * law.r0), "s_out": repulsion(law, 1.1 * law.r0),
                  "walls": case.derived.walls.spacing, "layers": case.derived.walls.layers,
                  "pressure_rule": case.derived.pressure_rule,
                  "leaked": res.summary["leaked_particles"], "status": res.summary["status"],
                  "min_y": float(e.particles.x[fluid, 1].min()),
                  "p_bottom": float(res.probes["p_bottom"][res.probes["time"] > 0.2].mean()),
                  "depth": case.fill[0].depth, "h": case.derived.h}))
"""


def test_a_wall_treatment_registers_from_one_file(tmp_path):
    # its own kernel cache: the toy is not part of the package whose sources name the cache
    env = {**os.environ, "PYTHONPATH": str(HERE) + os.pathsep + os.environ.get("PYTHONPATH", ""),
           "NUMBA_CACHE_DIR": str(tmp_path / "numba")}
    done = subprocess.run([sys.executable, "-c", SCRIPT, str(tmp_path / "out")], capture_output=True, text=True,
                          env=env, timeout=900)
    assert done.returncode == 0, done.stderr[-3000:]
    got = json.loads(done.stdout.strip().splitlines()[-1])
    assert got["law"] == "SpringLaw" and got["pressure_rule"] == "zero"
    # its force law, as the pair loop evaluates it: K·(r0 − r)/r inside r0, nothing outside
    assert abs(got["s_half"] - got["stiffness"]) <= 1e-12 * got["stiffness"] and got["s_out"] == 0.0
    # the default placement without pressure (the thesis' virtual particles): dx/2, two layers
    assert got["walls"] == 0.01 and got["layers"] == 2
    # the run: no particle through the floor; the pressure above it hydrostatic to 15 % (a
    # zero-pressure wall reads low near the floor: the thesis' walls)
    assert got["status"] == "completed" and got["leaked"] == 0 and got["min_y"] > 0.0
    expected = 1000.0 * 9.81 * (got["depth"] - got["h"])
    assert abs(got["p_bottom"] / expected - 1) < 0.15, got
    assert (tmp_path / "out" / "summary.json").is_file()
    assert json.loads((tmp_path / "out" / "summary.json").read_text())["boundary"] == "toy_spring"
