"""PySPH side by side: PySPH from PyPI in its own environment, its ``dam_break_2d`` example
timed on this machine, and the equivalent sloshsph case.

PySPH builds from source: numpy, Cython, mako, beaker, cyarray and compyle first, then
``pip install --no-build-isolation pysph`` (about five minutes on two cores, once; the
environment is kept in ``.bench/pysph``).  numpy < 2 and Cython < 3.1: its example crashed at
start with numpy 2 here.

**The example's --dx.**  In PySPH 1.0b1 and 1.0b2, ``dam_break_2d.create_particles`` gives
every particle the module-level ``h`` and ``m``, which the module computes for its default
``dx = 0.03``; ``--dx`` changes only the lattice spacing.  At ``--dx 0.01`` the particles
then carry 3× the smoothing length and 9× the mass, the run goes unstable within ~35 steps
(negative density, h → NaN) and the linked-list neighbour search writes outside its cell
array: the SIGSEGV seen earlier on this machine (found with gdb: ``LinkedListNNPS._bin``).
The example is therefore run through a three-line driver (``_DRIVER``) that sets the module's
``dx``, ``h = hdx·dx`` and ``m = ρ0·dx²`` from the command line before the example's own
application runs; PySPH's files are not changed.

Its example runs with ``--openmp`` on the same thread count as sloshsph; the first run
compiles its kernels (cached in ``~/.pysph``) and is not timed.  Steps are read from the
name of PySPH's last output file (``dam_break_2d_<iteration>.npz``), particles from that
file, and the time from the wall clock of the timed run minus PySPH's own set-up time (its
log's "Setup took").
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path

PACKAGES = ["numpy<2", "Cython<3.1", "mako", "beaker", "setuptools", "wheel", "matplotlib"]

_COUNT = r"""
import glob, json, os, sys
from pysph.solver.utils import load
files = glob.glob(os.path.join(sys.argv[1], "dam_break_2d_*.npz"))
last = max(files, key=lambda f: int(f.rsplit("_", 1)[1].split(".")[0]))
data = load(last)
n = sum(pa.get_number_of_particles() for pa in data["arrays"].values())
print(json.dumps({"particles": n, "steps": int(last.rsplit("_", 1)[1].split(".")[0]),
                  "t": float(data["solver_data"]["t"])}))
"""


def ensure_env(env: Path, log) -> Path:
    python = env / "bin" / "python"
    if python.exists() and subprocess.run([python, "-c", "import pysph"], capture_output=True).returncode == 0:
        return python
    log(f"installing PySPH into {env} (once; a few minutes) …")
    subprocess.run([sys.executable, "-m", "venv", str(env)], check=True)
    pip = [str(python), "-m", "pip", "install", "--quiet"]
    subprocess.run(pip + ["--upgrade", "pip"], check=True)
    subprocess.run(pip + PACKAGES, check=True)
    subprocess.run(pip + ["--no-build-isolation", "--no-binary", "cyarray", "cyarray", "compyle"], check=True)
    subprocess.run(pip + ["--no-build-isolation", "pysph"], check=True)
    return python


_DRIVER = r"""
import sys
import pysph.examples.dam_break_2d as example


def option(name, default):
    args = sys.argv[1:]
    for k, arg in enumerate(args):
        if arg == name and k + 1 < len(args):
            return float(args[k + 1])
        if arg.startswith(name + "="):
            return float(arg.split("=", 1)[1])
    return default


# the example's particles take the module's h and m (made for dx = 0.03): make them follow --dx
dx = option("--dx", example.dx)
example.dx, example.h, example.m = dx, option("--hdx", example.hdx) * dx, dx * dx * example.ro
example.DamBreak2D(fname="dam_break_2d").run()
"""

_VERSIONS = r"""
import importlib.metadata as md, json
print(json.dumps({p: md.version(p) for p in ("pysph", "numpy", "Cython", "compyle", "cyarray")}))
"""


def pysph_versions(python: Path) -> dict:
    run = subprocess.run([str(python), "-c", _VERSIONS], capture_output=True, text=True)
    return json.loads(run.stdout) if run.returncode == 0 else {}


def run_pysph(python: Path, work: Path, dx: float, tf: float, threads: int) -> dict:
    """Time PySPH's dam_break_2d to ``tf``.  Returns the measurement, or ``{"error": ...}``
    when PySPH fails (it is a side-by-side, not a dependency: its failure is reported)."""
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    driver = work / "dam_break_2d_driver.py"
    driver.write_text(_DRIVER)
    cmd = [str(python), str(driver), "--openmp", "--dx", str(dx), "--pfreq", "100000000"]
    # warm-up: compiles (or loads) PySPH's generated extension
    warm = subprocess.run(cmd + ["--tf", str(min(tf, 0.001)), "-d", str(work / "warm")], env=env,
                          capture_output=True, text=True)
    if warm.returncode != 0:
        return {"error": f"PySPH warm-up exited with {warm.returncode}"}
    out = work / "timed"
    start = time.perf_counter()
    run = subprocess.run(cmd + ["--tf", str(tf), "-d", str(out)], env=env, capture_output=True, text=True)
    wall = time.perf_counter() - start
    if not list(out.glob("dam_break_2d_*.npz"))[1:]:
        signal = f" (signal {-run.returncode})" if run.returncode < 0 else ""
        return {"error": f"PySPH exited with {run.returncode}{signal} after {wall:.1f} s, before t = {tf} s"}
    setup = 0.0
    for logfile in out.glob("*.log"):
        m = re.search(r"Setup took:\s*([0-9.]+)", logfile.read_text())
        if m:
            setup = float(m.group(1))
    counted = json.loads(subprocess.run([str(python), "-c", _COUNT, str(out)], env=env, check=True,
                                        capture_output=True, text=True).stdout)
    wall_run = wall - setup
    return {"particles": counted["particles"], "steps": counted["steps"], "wall": wall_run,
            "rate": counted["particles"] * counted["steps"] / wall_run, "setup": setup, "t": counted["t"]}
