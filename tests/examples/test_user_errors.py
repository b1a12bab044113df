"""What a new user trips over gets one clear line and exit status 2, with nothing half-written:
output folders that cannot be written, a folder given as the case file, a motion table that is
absurd or too short, a run too large for the machine — and the estimate printed before a run."""

import errno
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def cli(*args, cwd=None, timeout=600):
    return subprocess.run([sys.executable, "-m", "sloshsph", *args], capture_output=True, text=True, cwd=cwd,
                          timeout=timeout)


def _one_line_error(result, *words):
    assert result.returncode == 2, result.stderr[-2000:]
    assert "Traceback" not in result.stderr, result.stderr[-2000:]
    error = [line for line in result.stderr.splitlines() if line.startswith("error:")]
    assert len(error) == 1, result.stderr
    for word in words:
        assert word in " ".join(result.stderr.split()), result.stderr
    return error[0]


SHORT = ["--end-time", "0.002", "-q", "--set", "output.snapshots=false"]


def test_output_under_a_file_is_one_line(tmp_path):
    afile = tmp_path / "afile"
    afile.write_text("not a folder")
    result = cli("run", "hydrostatic", "--dx", "0.02", "-o", str(afile / "sub"), *SHORT)
    _one_line_error(result, str(afile / "sub"), "is a file, not a folder")
    assert afile.read_text() == "not a folder"  # untouched


def test_output_folder_that_cannot_be_created(tmp_path):
    if not Path("/sys").is_dir():
        pytest.skip("no /sys to refuse a folder")
    result = cli("run", "hydrostatic", "--dx", "0.02", "-o", "/sys/sloshsph-test/out", *SHORT)
    _one_line_error(result, "/sys/sloshsph-test/out", "cannot create")


def test_read_only_output_folder_writes_nothing(tmp_path, monkeypatch):
    """A read-only file system (EROFS from the write of config.toml, the first file of a run)."""
    import sloshsph as ss
    from sloshsph import io
    from sloshsph.errors import OutputError

    def refuse(path, text):
        raise OSError(errno.EROFS, "Read-only file system", str(path))

    monkeypatch.setattr("sloshsph.api.atomic_write_text", refuse)
    case = ss.load_case("hydrostatic", dx=0.02, end_time=0.002, set={"output.snapshots": False})
    out = tmp_path / "ro"
    with pytest.raises(OutputError, match=r"^--output: cannot write to .*ro \(Read-only file system\)$"):
        ss.run(case, out, progress=False)
    assert [p.name for p in out.iterdir()] == []  # nothing half-written
    assert io.atomic_write_text is not refuse


def test_a_folder_as_case_file_says_so(tmp_path):
    result = cli("run", str(tmp_path), *SHORT)
    _one_line_error(result, "is a folder, not a case file")
    run = tmp_path / "run"
    run.mkdir()
    (run / "config.toml").write_text("")
    result = cli("show-config", str(run))
    _one_line_error(result, "is a folder", f"sloshsph run --resume {run}")


def _table_case(tmp_path, rows, end, hold=False):
    (tmp_path / "motion.csv").write_text("t,x\n" + "\n".join(f"{t},{x}" for t, x in rows) + "\n")
    (tmp_path / "case.toml").write_text(f"""
[case]
name = "table-test"
[time]
end = {end}
[particles]
dx = 0.02
[tank]
width = 0.4
height = 0.3
[[fill]]
depth = 0.1
[motion]
type = "table"
file = "motion.csv"
columns = ["t", "x"]
skip_rows = 1
hold_last = {'true' if hold else 'false'}
[output]
snapshots = false
""")
    return tmp_path / "case.toml"


def test_a_motion_table_of_absurd_values_is_refused_before_anything_is_written(tmp_path):
    case = _table_case(tmp_path, [(0.0, 0.0), (0.1, 1e300), (0.2, 0.0)], 0.2)
    out = tmp_path / "out"
    result = cli("run", str(case), "-o", str(out), "-q")
    _one_line_error(result, "motion.file:", "neighbour grid would need")
    assert not out.exists()


def test_a_motion_table_shorter_than_the_run(tmp_path):
    case = _table_case(tmp_path, [(0.0, 0.0), (0.05, 0.001), (0.1, 0.0)], 0.3)
    result = cli("show-config", str(case))
    _one_line_error(result, "motion.file:", "ends at t = 0.1 s", "time.end = 0.3 s", "motion.hold_last")
    case = _table_case(tmp_path, [(0.0, 0.0), (0.05, 0.001), (0.1, 0.0)], 0.3, hold=True)
    assert cli("show-config", str(case)).returncode == 0


def test_the_estimate_is_printed_and_a_run_too_large_refused_at_once(tmp_path):
    result = cli("run", "kishev-2006", "--dx", "1e-5", "-o", str(tmp_path / "huge"), "-q", timeout=120)
    line = _one_line_error(result, "particles.dx: 1e-05 m", "GiB of memory", "--force")
    assert not (tmp_path / "huge").exists()
    assert re.search(r"~7\.\d+e\+08 particles", line), line  # 0.6 m × 0.12 m of water at 10 µm
    ok = cli("run", "hydrostatic", "--dx", "0.02", "-o", str(tmp_path / "small"), *SHORT)
    assert ok.returncode == 0, ok.stderr[-2000:]
    estimate = re.search(r"~([\d ]+) particles \(([\d ]+) fluid \+ ([\d ]+) wall\), ~[\d.]+ MiB of memory, "
                         r"~([\d ]+) steps, ~\d+ s on \d threads?", ok.stderr)
    assert estimate, ok.stderr
    summary = json.loads((tmp_path / "small" / "summary.json").read_text())
    fluid = int(estimate.group(2).replace(" ", ""))
    walls = int(estimate.group(3).replace(" ", ""))
    steps = int(estimate.group(4).replace(" ", ""))
    # the estimate comes from the geometry alone: within 10 % of what was built and run
    assert abs(fluid / summary["particles_fluid"] - 1) < 0.1 and abs(walls / summary["particles_boundary"] - 1) < 0.1
    assert abs(steps / summary["steps"] - 1) < 0.3


def test_the_estimate_counts_the_compile_time_where_the_kernels_are_not_cached(tmp_path, monkeypatch):
    """Issue 38: "~1 s" and then 40 s of compiling.  With no compiled kernel of the case's
    dimension in Numba's cache the estimate adds the typical compile time and says so."""
    import numba

    from sloshsph.setup import COMPILE_SECONDS, estimate, resolve_case

    monkeypatch.setattr(numba.config, "CACHE_DIR", str(tmp_path))
    flat, box = resolve_case("hydrostatic", dx=0.02), resolve_case("hydrostatic-3d", dx=0.02)
    cold = estimate(flat, 2)
    assert cold.compile_seconds == COMPILE_SECONDS[2] > 0
    assert re.search(r"~\d+ s on 2 threads \+ ~\d+ s compiling the kernels first \(not in Numba's cache yet\)$",
                     cold.line(2)), cold.line(2)
    # a 2D run's kernels in the cache (as Numba names its files): the 2D estimate drops it, not the 3D one
    folder = tmp_path / "sloshsph_0123"
    folder.mkdir()
    (folder / "frames.place_rigid-167.py311.nbi").write_bytes(b"")
    warm = estimate(flat, 2)
    assert warm.compile_seconds == 0 and "compiling" not in warm.line(2) and warm.seconds == cold.seconds
    assert estimate(box, 2).compile_seconds == COMPILE_SECONDS[3] > 0
