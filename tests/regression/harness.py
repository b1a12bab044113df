"""The regression tier: every built-in case over a short run, compared with stored outputs.

    python -m tests.regression.harness            # compare with tests/regression/reference/
    python -m tests.regression.harness --update   # rewrite the stored outputs (on purpose only:
                                                  # say why in the commit message)
    python -m tests.regression.harness --dump DIR # also write each case's full final state (.npz)

Each case runs at its default resolution for about 50 steps (``time.end`` = 50 × the acoustic
step CFL·h/c0, or 50 × a fixed ``time.dt``), with probes and forces sampled 20 times, outputs
to files off (snapshots, plots, ParaView, report), and the load maxima taken over the whole
run (``output.loads_from = 0``: the short run ends within the start-up the default leaves out).  What is stored, in
``reference/<case>.json``: the step count, the summary's values other than timings and
versions, the probe and force histories at full precision, and of the final particle state
(``x``, ``v``, ``rho``, ``p``, ``h`` in the particles' original order) a SHA-256 of each array's
bytes with its sum, sum of squares, minimum and maximum.

The comparison is exact — to the last bit — on the machine that wrote the reference (the same
CPU model, as LLVM names it, and the same Numba and llvmlite): a refactoring must not change a
single floating-point operation of the physics.  On another CPU, LLVM may fuse or order the
fast-math arithmetic differently, so there the histories and state statistics are compared to
a relative 1e-6 (the 50-step runs are short enough for round-off differences to stay far below
that) and the hashes are reported, not judged.  A force or moment component is judged on the
scale of its body's largest force (moment) component (:func:`load_scales`): the components a
symmetric tank has none of are round-off, ~1e-14 of the force, on every CPU differently.

All cases run in one child process of the test (``_runs``): the time loop then runs kernels
loaded from Numba's cache, as ``sloshsph run`` does, never kernels that the test process
compiled itself (whose last bits differ, see README "Long runs").
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REFERENCE = HERE / "reference"
STEPS = 50
SAMPLES = 20
TIMING = {"threads", "thread_steps", "wall_seconds", "compile_seconds", "particle_steps_per_second", "platform",
          "versions", "version", "checkpoint", "run_id"}
STATE = ("x", "v", "rho", "p", "h")
# option variants beyond the built-in cases' own settings, so that every registry entry and
# switch the engine has runs through the tier: "case+key=value+key=value"
VARIANTS = [
    "dam-break-koshizuka+time.integrator='symplectic'",
    "dam-break-koshizuka+sph.boundary='dynamic'+sph.xsph=0.5",
    "dam-break-koshizuka+sph.boundary='adami'+sph.kernel='cubic_spline'",
    "dam-break-koshizuka+sph.boundary='lennard_jones'+sph.wall_pressure='zero'+sph.density_diffusion.type='molteni'",
    "dam-break-koshizuka+sph.kernel='gaussian'+sph.variable_h=true+sph.symmetrization='max'",
    "dam-break-koshizuka+sph.density='summation'+sph.density_diffusion.type='none'",
    "dam-break-koshizuka+sph.neighbors='all_pairs'+sph.artificial_viscosity.beta=1.0",
    "dam-break-koshizuka+time.dt=5e-5+sph.laminar_viscosity=false",
    "kishev-2006+time.integrator='symplectic'+sph.boundary='dynamic'",
    "spheric-10+sph.boundary='adami'+sph.no_slip=false",
    "dam-break-koshizuka+sph.shifting.type='delta_plus'",
    "kishev-2006+sph.shifting.type='lind'+sph.xsph=0.5",
    "kishev-2006+sph.boundary='mdbc'",  # ghost nodes in a rolling tank
    "akyildiz-2006-pitch+sph.boundary='mdbc'",  # and in 3D, pitching
]


def host() -> dict:
    """What decides whether two machines compute the same bits."""
    import llvmlite
    import llvmlite.binding as llvm
    import numba

    return {"cpu": llvm.get_host_cpu_name(), "numba": numba.__version__, "llvmlite": llvmlite.__version__,
            "numpy": np.__version__}


def short_run(name: str):
    """The case ``name`` (a built-in case, or a variant "case+key=value+…") set up for the
    regression run: ~50 steps, 20 samples, no files."""
    from sloshsph.setup import resolve_case

    name, *options = name.split("+")
    case = resolve_case(name, options)
    dt = float(case.time.dt) if case.time.dt != "auto" else case.time.cfl * case.derived.h / case.derived.sound_speed
    end = STEPS * dt
    return resolve_case(name, [*options, f"time.end={end!r}", f"output.probe_interval={end / SAMPLES!r}",
                               "output.snapshots=false", "output.plots=false", "output.vtk=false",
                               "output.report=false", "output.checkpoint_wall_interval=0",
                               "output.progress=false", "output.loads_from=0.0"])


def final_state(result) -> dict[str, np.ndarray]:
    """The final particle arrays in original order (float64)."""
    particles = result.particles
    return {name: particles.in_original_order(getattr(particles, name)) for name in STATE}


def record(name: str, dump: Path | None = None) -> dict:
    """Run one case and return what the reference stores."""
    from sloshsph.api import run

    result = run(short_run(name), None, progress=False)
    summary = {k: v for k, v in result.summary.items() if k not in TIMING}
    state = final_state(result)
    if dump is not None:
        dump.mkdir(parents=True, exist_ok=True)
        np.savez(dump / f"{_file_name(name)}.npz", **state)
    arrays = {}
    for key, a in state.items():
        a = np.ascontiguousarray(a, dtype=np.float64)
        arrays[key] = {"sha256": hashlib.sha256(a.tobytes()).hexdigest(), "shape": list(a.shape),
                       "sum": float(a.sum()), "sum_sq": float(np.square(a).sum()),
                       "min": float(a.min()), "max": float(a.max())}
    return {"case": name, "summary": summary,
            "probes": {k: [float(v) for v in np.asarray(a)] for k, a in result.series.items()},
            "forces": {k: [float(v) for v in np.asarray(a)] for k, a in result.force_series.items()},
            "state": arrays}


def _close(a, b, rtol: float, floor: float = 1e-300) -> bool:
    """Equal, or within ``rtol`` of the larger magnitude; the values of a history (a list of
    numbers) within ``rtol`` of the history's largest magnitude, so that a value that is
    physically zero (a round-off residue, e.g. the cavity's centre pressure of 1e-16 Pa in a
    history of 1e-6 Pa) is judged on the history's scale, as round-off is."""
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_close(a[k], b[k], rtol) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return False
        numbers = [abs(v) for v in a + b if isinstance(v, float) and math.isfinite(v)]
        scale = max(numbers, default=floor)
        return all(_close(x, y, rtol, max(floor, scale)) for x, y in zip(a, b))
    if isinstance(a, float) and isinstance(b, float):
        return a == b or (math.isfinite(a) and math.isfinite(b) and abs(a - b) <= rtol * max(abs(a), abs(b), floor))
    return a == b


def _load_group(key: str) -> str:
    """The body and kind of a force column ("tank_fy" → "tank_f", "baffle1_mz" → "baffle1_m")."""
    body, _, component = key.rpartition("_")
    return f"{body}_{component[:1]}"


def load_scales(*records: dict) -> dict[str, float]:
    """The largest magnitude of each body's force components together, and of its moments,
    over the force histories and the summary's ``force_max`` of ``records``: a component that
    is zero in exact arithmetic (the cross-tank force of a symmetric tank, ~1e-14 N beside a
    force of 0.03 N) is judged on its body's scale, where its round-off belongs, not on its own
    history's, which is round-off alone and differs wholly between CPUs.  A body's moments are
    judged on at least its forces' scale times the extent of the particle positions (the
    lever arm the round-off of a force has), as the moments of a tank that holds none (a still
    tank about its centre) are round-off too."""
    scales: dict[str, float] = {}
    length = 0.0
    for record in records:
        x = record.get("state", {}).get("x", {})
        if "min" in x and "max" in x:
            length = max(length, float(x["max"]) - float(x["min"]))
        columns = dict(record.get("forces", {}))
        columns.update({k: [v] for k, v in (record.get("summary", {}).get("force_max") or {}).items()})
        for key, values in columns.items():
            finite = [abs(v) for v in values if isinstance(v, float) and math.isfinite(v)]
            group = _load_group(key)
            scales[group] = max(scales.get(group, 0.0), max(finite, default=0.0))
    for group in [g for g in scales if g.endswith("_m")]:
        scales[group] = max(scales[group], scales.get(group[:-1] + "f", 0.0) * length)
    return scales


def differences(new: dict, old: dict, exact: bool) -> list[str]:
    """What differs between a fresh record and the stored one (empty: the same)."""
    out = []
    rtol = 0.0 if exact else 1e-6
    scales = load_scales(new, old)
    for part in ("summary", "probes", "forces"):
        a, b = new[part], old[part]
        for key in sorted(set(a) | set(b)):
            if key not in a or key not in b:
                out.append(f"{part}.{key}: present in only one of the two")
                continue
            if part == "forces":
                same = _close(a[key], b[key], rtol, scales.get(_load_group(key), 1e-300))
            elif part == "summary" and key == "force_max" and isinstance(a[key], dict) and isinstance(b[key], dict):
                same = a[key].keys() == b[key].keys() and all(
                    _close(a[key][k], b[key][k], rtol, scales.get(_load_group(k), 1e-300)) for k in a[key])
            else:
                same = _close(a[key], b[key], rtol)
            if not same:
                worst = ""
                if isinstance(a[key], list) and isinstance(b[key], list) and len(a[key]) == len(b[key]):
                    x, y = np.asarray(a[key], float), np.asarray(b[key], float)
                    scale = max(float(np.max(np.abs(y))), 1e-300)
                    worst = f" (largest difference {np.max(np.abs(x - y)) / scale:.3g} of the largest value)"
                out.append(f"{part}.{key}: {a[key]!r:.80} against {b[key]!r:.80}{worst}")
    for key in STATE:
        a, b = new["state"][key], old["state"][key]
        if exact and a["sha256"] != b["sha256"]:
            rel = abs(a["sum_sq"] - b["sum_sq"]) / max(abs(b["sum_sq"]), 1e-300)
            out.append(f"state.{key}: bits differ (sum of squares {rel:.3g} apart, relative)")
        elif not exact and not _close({k: v for k, v in a.items() if k != "sha256"},
                                      {k: v for k, v in b.items() if k != "sha256"}, rtol):
            out.append(f"state.{key}: statistics {a} against {b}")
    return out


def _file_name(name: str) -> str:
    """A file name for a case or variant: options joined by '+', quotes and '=' kept out."""
    return name.replace("'", "").replace("=", "-").replace("+", "+")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("cases", nargs="*", help="built-in cases (default: all)")
    parser.add_argument("--update", action="store_true", help="rewrite the stored outputs")
    parser.add_argument("--dump", type=Path, default=None, help="also write each final state as DIR/<case>.npz")
    args = parser.parse_args(argv)
    from sloshsph.config import builtin_case_names

    names = args.cases or [*builtin_case_names(), *VARIANTS]
    machine = host()
    REFERENCE.mkdir(exist_ok=True)
    stamp = REFERENCE / "host.json"
    if args.update:
        stamp.write_text(json.dumps(machine, indent=1) + "\n")
    recorded = json.loads(stamp.read_text()) if stamp.is_file() else {}
    exact = recorded == machine
    if not exact:
        print(f"note: reference written on {recorded}, this is {machine}: compared to rtol 1e-6, not bitwise")
    failed = 0
    for name in names:
        new = record(name, args.dump)
        path = REFERENCE / f"{_file_name(name)}.json"
        if args.update:
            path.write_text(json.dumps(new, indent=0) + "\n")
            print(f"{name}: stored ({new['summary']['steps']} steps)")
            continue
        if not path.is_file():
            print(f"{name}: FAIL no stored reference {path.name} (run with --update)")
            failed += 1
            continue
        problems = differences(new, json.loads(path.read_text()), exact)
        if problems:
            failed += 1
            print(f"{name}: FAIL")
            for line in problems:
                print(f"  {line}")
        else:
            print(f"{name}: same{' (bitwise)' if exact else ''} after {new['summary']['steps']} steps")
    if failed:
        print(f"{failed} case(s) differ from the stored outputs")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
