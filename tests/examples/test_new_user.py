"""The rest of what a new user met: loads that start after the acoustic start-up, a run
extended from its last checkpoint, compare's units and its signed changes, the study's labels, the command line's
help, version and commented configuration, and the report's units and phone width."""

import json
import re
import subprocess
import sys
import tomllib

import pytest
from typer.testing import CliRunner

import sloshsph as ss
from sloshsph.cli import app
from sloshsph.compare import signed_percent


def cli(*args, timeout=600):
    return subprocess.run([sys.executable, "-m", "sloshsph", *args], capture_output=True, text=True, timeout=timeout)


def test_loads_count_after_the_acoustic_start(tmp_path):
    """A new 1 × 0.5 m tank, a quarter full, swaying gently: the weakly-compressible start
    rings (its largest pressure comes in the first acoustic period 4H/c0); the summary's
    maximum, impacts.csv and the report leave that out and say from when."""
    case = ss.load_case({"case": {"name": "new-tank"}, "time": {"end": 0.6}, "particles": {"dx": 0.02},
                         "tank": {"width": 1.0, "height": 0.5}, "fill": [{"depth": 0.125}],
                         "motion": {"type": "sinusoid", "amplitude": 0.005, "period": 1.5},
                         "probe": [{"name": "p_left", "type": "pressure", "position": [0.0, 0.02]}],
                         "output": {"snapshots": False, "impact_threshold": 600.0}})
    d = case.derived
    assert d.loads_from == pytest.approx(max(2 * 1.0, 4 * 0.125) / d.sound_speed)  # 2W/c0 here
    res = ss.run(case, tmp_path / "r", progress=False)
    p, t = res.series["p_left"], res.series["time"]
    late = t >= d.loads_from
    assert res.summary["loads_from"] == pytest.approx(d.loads_from)
    assert res.summary["probe_max"]["p_left"] == pytest.approx(float(p[late].max()))
    assert res.summary["probe_max_time"]["p_left"] >= d.loads_from
    assert p[~late].max() > p[late].max()  # the ringing start is the run's largest pressure …
    rows = (tmp_path / "r" / "impacts.csv").read_text().splitlines()[1:]
    assert all(float(r.split(",")[3]) >= d.loads_from for r in rows)  # … and no impact
    assert "loads counted from" in (tmp_path / "r" / "report.html").read_text()


def test_a_finished_run_is_extended_from_its_last_checkpoint(tmp_path):
    """sloshsph run --resume OUT --end-time T continues a completed run to T; with a tank at rest
    (the same grid throughout) it ends as a run straight to T does, to the last bit."""
    base = ["run", "dam-break-koshizuka", "--dx", "0.02", "-q", "--set", "output.snapshots=false",
            "--set", "output.plots=false", "--set", "output.report=false"]
    first = cli(*base, "--end-time", "0.05", "-o", str(tmp_path / "ext"))
    assert first.returncode == 0, first.stderr[-2000:]
    assert list((tmp_path / "ext" / "checkpoints").glob("checkpoint-*.npz"))  # the final checkpoint
    more = cli("run", "--resume", str(tmp_path / "ext"), "--end-time", "0.1", "-q")
    assert more.returncode == 0, more.stderr[-2000:]
    straight = cli(*base, "--end-time", "0.1", "-o", str(tmp_path / "straight"))
    assert straight.returncode == 0, straight.stderr[-2000:]
    ext = json.loads((tmp_path / "ext" / "summary.json").read_text())
    ref = json.loads((tmp_path / "straight" / "summary.json").read_text())
    assert ext["status"] == "completed" and len(ext["resumed_at"]) == 1 and ext["simulated_seconds"] >= 0.1
    assert ext["steps"] == ref["steps"] and ext["simulated_seconds"] == ref["simulated_seconds"]
    assert (tmp_path / "ext" / "probes.csv").read_text() == (tmp_path / "straight" / "probes.csv").read_text()
    assert tomllib.loads((tmp_path / "ext" / "config.toml").read_text())["time"]["end"] == 0.1
    back = cli("run", "--resume", str(tmp_path / "ext"), "--end-time", "0.02", "-q")
    assert back.returncode == 2 and "before the run's checkpoint" in back.stderr


def test_compare_names_the_quantity_and_unit_and_draws_the_window(tmp_path):
    runs = []
    for k, depth in enumerate((0.12, 0.1)):
        case = ss.load_case("kishev-2006", dx=0.02, end_time=0.3,
                            set={"fill.0.depth": depth, "output.snapshots": False, "output.plots": False})
        ss.run(case, tmp_path / f"r{k}", progress=False)
        runs.append(str(tmp_path / f"r{k}"))
    result = CliRunner().invoke(app, ["compare", *runs, "--probe", "eta_left", "--from", "0.1", "--to", "0.25",
                                      "-o", str(tmp_path / "cmp.png")])
    assert result.exit_code == 0, result.output
    data = json.loads((tmp_path / "cmp.json").read_text())
    assert data["type"] == "elevation" and data["unit"] == "m" and data["window"] == [0.1, 0.25]
    for info in data["runs"].values():
        assert 0.05 < info["peak"] < 0.2 and 0.1 <= info["peak_time"] <= 0.25  # an elevation in metres
    assert "[m]" in result.output and "Pa" not in result.output
    # issue 38: the lower peak is a signed change, not a positive "reduction"; "at" has its unit
    first, second = data["runs"].values()
    assert second["change_percent"] == pytest.approx(100 * (second["peak"] / first["peak"] - 1))
    assert second["reduction_percent"] == pytest.approx(-second["change_percent"])  # the old key kept
    assert "at [s]" in result.output and "change" in result.output and "reduction" not in result.output
    assert signed_percent(second["change_percent"]) in result.output


def test_compare_without_probe_takes_every_shared_probe(tmp_path):
    """``--probe`` left out: every probe the runs share, a table each, one JSON entry each."""
    case = ss.load_case("kishev-2006", dx=0.02, end_time=0.1, set={"output.snapshots": False, "output.plots": False})
    ss.run(case, tmp_path / "r", progress=False)
    result = CliRunner().invoke(app, ["compare", str(tmp_path / "r"), str(tmp_path / "r"), "-o",
                                      str(tmp_path / "cmp.png")])
    assert result.exit_code == 0, result.output
    data = json.loads((tmp_path / "cmp.json").read_text())
    assert list(data["probes"]) == ["left_100mm", "left_20mm", "eta_left"]
    assert data["probes"]["eta_left"]["unit"] == "m" and data["probes"]["left_20mm"]["unit"] == "Pa"
    assert all(r["change_percent"] == 0.0 for p in data["probes"].values() for r in p["runs"].values())
    assert result.output.count("at [s]") == 3 and "±0.0 %" in result.output
    assert (tmp_path / "cmp.png").stat().st_size > 0
    help_text = CliRunner().invoke(app, ["compare", "--help"]).output
    assert "elevation gauge" in help_text and "front" in help_text


def test_signed_percent():
    assert signed_percent(-30.7) == "−30.7 %" and signed_percent(5.24) == "+5.2 %"
    assert signed_percent(-0.01) == signed_percent(0.0) == "±0.0 %"


def test_study_labels_name_the_varied_values():
    from sloshsph.plots import short_label

    assert short_label([]) == "none"
    assert short_label([{"shape": "vertical", "x": 0.3, "height": 0.1, "thickness": 0.006}]) == "vertical 0.1 m"
    assert short_label([{"shape": "arrow", "height": 0.1}, {"shape": "vertical", "height": 0.05}]) == \
        "arrow 0.1 m + vertical 0.05 m"
    assert short_label(1.30) == "1.3" and short_label(True) == "true" and short_label("roll") == "roll"


def test_study_bars_and_table_are_labelled_by_value(tmp_path):
    (tmp_path / "s.toml").write_text("""
[study]
base = "kishev-2006"
metrics = ["peak.left_20mm"]
[study.zip]
baffle = [[], [{shape = "vertical", x = 0.3, height = 0.1, thickness = 0.006}]]
[study.set]
"particles.dx" = 0.02
"time.end" = 0.05
"output.snapshots" = false
""")
    # Dask's default HTTP port taken (another study, a notebook's cluster): no warning leaks
    import socket

    holder = socket.socket()
    try:
        holder.bind(("127.0.0.1", 8787))
        holder.listen()
    except OSError:
        pass  # already taken by something else: the same situation
    try:
        result = cli("sweep", str(tmp_path / "s.toml"), "-o", str(tmp_path / "out"), "--workers", "2", "-q")
    finally:
        holder.close()
    assert result.returncode == 0, result.stderr[-3000:]
    assert "vertical 0.1 m" in result.stdout and '{"height"' not in result.stdout
    assert "8787" not in result.stderr and "Warning" not in result.stderr, result.stderr
    assert (tmp_path / "out" / "study.png").is_file()


def test_version_help_units_and_flags():
    assert cli("--version").stdout.strip() == f"sloshsph {ss.__version__}"
    text = cli("run", "--help").stdout
    assert "particle spacing [m]" in text and "end time [s]" in text
    assert "<bool>" not in text and re.search(r"-q, --quiet\s+no progress bar", text)


def test_show_config_comments_every_key_and_reads_back():
    out = cli("show-config", "kishev-2006-baffle-0.1").stdout
    assert "source_dir" not in out
    assert "# initial fluid particle spacing [m]\ndx = " in out
    assert "# numerical sound speed c0 [m/s]" in out and "[[baffle]]" in out
    again = ss.load_case(tomllib.loads(out))
    case = ss.load_case("kishev-2006-baffle-0.1")
    assert again.model_dump(exclude={"case": {"source_dir"}}) == case.model_dump(exclude={"case": {"source_dir"}})


def test_show_config_lists_the_keys_that_apply_and_all_with_all():
    """Issue 38: a 2D rectangle's configuration without the chamfers, polygon vertices,
    cylinder heads, 3D-only keys and the other wall treatments' tables; --all lists them;
    both read back as the case."""
    case = ss.load_case("kishev-2006")
    short, full = cli("show-config", "kishev-2006").stdout, cli("show-config", "kishev-2006", "--all").stdout
    for key in ("chamfer_bottom = ", "vertices = ", "head_depth = ", "wave_mode_y = ", "[sph.lennard_jones]",
                "pivot = ", "hold_last = "):
        assert key not in short and key in full, key
    assert "wave_amplitude = " in short and "period = 1.3" in short and "[sph.coulomb]" in short
    assert "show-config --all lists every key" in short and "show-config --all" not in full
    for text in (short, full):
        again = ss.load_case(tomllib.loads(text))
        assert again.model_dump(exclude={"case": {"source_dir"}}) == case.model_dump(exclude={"case": {"source_dir"}})
    tanker = cli("show-config", "road-tanker").stdout  # a 3D cylinder: its heads, not the chamfers
    assert "head_depth = " in tanker and "chamfer_top = " not in tanker and "wave_mode_y = " in tanker
    # a key set away from its default is shown even where it does not apply
    changed = cli("show-config", "kishev-2006", "--set", "tank.chamfer_top=[0.01, 0.01]").stdout
    assert "chamfer_top = [0.01, 0.01]" in changed


def test_an_invalid_choice_names_the_value_once():
    result = cli("show-config", "hydrostatic", "--set", "sph.kernel=cubic")
    assert result.returncode == 2 and result.stderr.count("(got 'cubic')") == 1, result.stderr


def test_report_gives_units_the_description_and_fits_a_phone(tmp_path):
    case = ss.load_case("kishev-2006", dx=0.02, end_time=0.4, set={"output.loads_from": 0.0, "output.impact_threshold": 200.0})
    ss.run(case, tmp_path / "r", progress=False)
    page = (tmp_path / "r" / "report.html").read_text()
    assert case.case.description.split(":")[0] in page
    assert re.search(r"<td>left_20mm</td><td>[\d.e+-]+ Pa</td>", page) and re.search(r"<td>eta_left</td><td>[\d.e+-]+ m</td>", page)
    assert "peak [Pa]" in page and "impulse [Pa·s]" in page and "rise_time [s]" in page
    assert re.search(r"tank_fx</td><td>[\d.e+-]+ N/m</td>", page) and re.search(r"tank_mz</td><td>[\d.e+-]+ N·m/m", page)
    # phone width: the viewport is the device's, every table scrolls inside its own box, the
    # configuration wraps, figures shrink
    assert '<meta name="viewport" content="width=device-width, initial-scale=1">' in page
    assert page.count("<table>") == page.count('<div class="wrap"><table>')
    assert "white-space: pre-wrap" in page and "img { max-width: 100%" in page
