"""A run into a folder that holds another run: refused without --overwrite; with it, the old
run's outputs are gone before the new one writes, and --resume only ever continues the run the
folder's run-id.json names (a new user's rerun over a 1.5 s run left its checkpoint and 62 VTK
files beside the new ones, and a resume carried on from the old run)."""

import json
import re
import shutil
import subprocess
import sys

import pytest

import sloshsph as ss
from sloshsph.errors import OutputError

QUIET = ["output.plots=false", "output.report=false"]


def case(end: float, name: str = "dam-break-koshizuka", snapshots: bool = True):
    return ss.load_case(name, set={"output.plots": False, "output.report": False, "output.snapshots": snapshots},
                        dx=0.02, end_time=end)


def files(folder, pattern):
    return sorted(p.name for p in folder.glob(pattern))


def test_a_shorter_rerun_over_a_longer_run(tmp_path):
    out = tmp_path / "lng"
    old = ss.run(case(0.06), out, progress=False)
    old_checkpoint = out / old.summary["checkpoint"]
    kept = tmp_path / old_checkpoint.name
    shutil.copy(old_checkpoint, kept)
    before = (out / "summary.json").read_text()
    with pytest.raises(OutputError, match=r"holds another run \(config\.toml, summary\.json, checkpoints"):
        ss.run(case(0.02), out, progress=False)
    assert (out / "summary.json").read_text() == before  # refused before anything was touched
    (out / "notes.txt").write_text("the user's own file")

    new = ss.run(case(0.02), out, progress=False, overwrite=True)
    assert new.summary["run_id"] != old.summary["run_id"]
    assert json.loads((out / "run-id.json").read_text())["run_id"] == new.summary["run_id"]
    checkpoints = files(out / "checkpoints", "*.npz")
    assert checkpoints == [new.summary["checkpoint"].split("/")[-1]] and kept.name not in checkpoints
    listed = re.findall(r'file="(vtk/particles_\d+\.vtp)"', (out / "particles.pvd").read_text())
    assert [f"vtk/{n}" for n in files(out / "vtk", "particles_*.vtp")] == listed  # no old frames beside
    assert (out / "notes.txt").read_text() == "the user's own file"

    # a stale checkpoint of the old run (more steps: the newest by name) is never continued
    shutil.copy(kept, out / "checkpoints" / kept.name)
    more = ss.run(case(0.03), out, progress=False, resume=True)
    assert more.summary["resumed_at"] == [pytest.approx(new.summary["simulated_seconds"])]
    assert more.summary["run_id"] == new.summary["run_id"]


def test_a_rerun_of_another_case_replaces_it(tmp_path):
    out = tmp_path / "mixed"
    ss.run(case(0.02, "hydrostatic", snapshots=False), out, progress=False)
    assert (out / "checkpoints").is_dir()
    ss.run(case(0.02, snapshots=False), out, progress=False, overwrite=True)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["case"] == "dam-break-koshizuka"
    assert len(files(out / "checkpoints", "*.npz")) == 1
    assert "[case]" in (out / "config.toml").read_text() and "dam-break-koshizuka" in (out / "config.toml").read_text()


def test_resume_refuses_a_folder_whose_checkpoints_are_another_runs(tmp_path):
    out = tmp_path / "foreign"
    ss.run(case(0.02, snapshots=False), out, progress=False)
    (out / "run-id.json").write_text(json.dumps({"run_id": "0" * 32, "case": "dam-break-koshizuka"}))
    with pytest.raises(ss.CheckpointError, match="belong to another run"):
        ss.run(case(0.03, snapshots=False), out, progress=False, resume=True)


def test_the_command_line_refuses_in_one_line_and_overwrites_on_request(tmp_path):
    out = tmp_path / "cli"
    base = [sys.executable, "-m", "sloshsph", "run", "dam-break-koshizuka", "--dx", "0.02", "--end-time", "0.02",
            "-q", "-o", str(out), *[a for s in QUIET for a in ("--set", s)]]
    assert subprocess.run(base, capture_output=True, text=True, timeout=600).returncode == 0
    again = subprocess.run(base, capture_output=True, text=True, timeout=600)
    assert again.returncode == 2
    lines = [line for line in again.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and "--overwrite" in lines[0] and "Traceback" not in again.stderr
    assert subprocess.run([*base, "--overwrite"], capture_output=True, text=True, timeout=600).returncode == 0
