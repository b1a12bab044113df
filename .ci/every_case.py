"""Run every built-in case for a few steps with the package installed without extras (its
core dependencies only), writing each output folder with its figures and report:

    python .ci/every_case.py OUT

Exit 1 with the case and its error when any fails.  .ci/run calls it from a virtual
environment made by ``pip install .``."""

import sys
import traceback
from pathlib import Path

import sloshsph as ss


def main(out: Path) -> int:
    failed = []
    for name in ss.cases():
        case = ss.load_case(name)
        d = case.derived
        steps = 5 * (float(case.time.dt) if case.time.dt != "auto" else case.time.cfl * d.h / d.sound_speed)
        try:
            case = case.replace(end_time=steps, set={"time.output_interval": steps / 2,
                                                     "output.probe_interval": steps / 5})
            res = ss.run(case, out=out / name, progress=False)
            ok = res.summary["status"] == "completed" and (out / name / "report.html").is_file()
            print(f"{name}: {res.summary['steps']} steps, {'ok' if ok else res.summary['status']}", flush=True)
            if not ok:
                failed.append(name)
        except Exception:  # noqa: BLE001 — report every case, then fail
            failed.append(name)
            print(f"{name}: FAILED\n{traceback.format_exc()}", flush=True)
    if failed:
        print(f"failed without extras: {', '.join(failed)}")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1] if len(sys.argv) > 1 else "out/every-case")))
