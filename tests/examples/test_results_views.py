"""Results people can see: ParaView files read back with VTK's own reader, an animation
written and decoded, the figures of ``sloshsph plot``, a self-contained report."""

from __future__ import annotations

import base64
import json
import re
import shutil
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from typer.testing import CliRunner

from sloshsph.cli import app
from sloshsph.setup import resolve_case
from sloshsph.io import read_snapshots
from sloshsph.api import run


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    """A short Kishev run with a baffle: a moving tank, snapshots every 0.1 s."""
    out = tmp_path_factory.mktemp("views") / "run"
    case = resolve_case("kishev-2006-baffle-0.1", ["particles.dx=0.02", "time.output_interval=0.1"], end_time=0.6)
    run(case, out, progress=False)
    return out


def test_paraview_files_read_back_with_vtk(folder):
    vtk = pytest.importorskip("vtk")
    from vtk.util.numpy_support import vtk_to_numpy

    snapshots = read_snapshots(folder / "snapshots.h5")
    series = ET.parse(folder / "particles.pvd").getroot().find("Collection")
    entries = [(float(d.get("timestep")), d.get("file")) for d in series]
    assert [t for t, _ in entries] == pytest.approx([s["time"] for s in snapshots], abs=1e-9)
    for (t, name), snap in zip(entries, snapshots):
        reader = vtk.vtkXMLPolyDataReader()
        reader.SetFileName(str(folder / name))
        reader.Update()
        data = reader.GetOutput()
        assert data.GetNumberOfPoints() == len(snap["x"]) == data.GetNumberOfVerts()
        points = vtk_to_numpy(data.GetPoints().GetData())
        assert np.array_equal(points[:, :2], snap["x"]) and np.all(points[:, 2] == 0)
        fields = data.GetPointData()
        assert np.array_equal(vtk_to_numpy(fields.GetArray("pressure")), snap["p"])
        assert np.array_equal(vtk_to_numpy(fields.GetArray("velocity"))[:, :2], snap["v"])
        assert np.array_equal(vtk_to_numpy(fields.GetArray("density")), snap["rho"])
        assert np.array_equal(vtk_to_numpy(fields.GetArray("kind")), snap["kind"])
    # the outline moves with the tank: the tank's polyline is displaced as the snapshot says
    outline = ET.parse(folder / "outline.pvd").getroot().find("Collection")
    last = list(outline)[-1].get("file")
    reader = vtk.vtkXMLPolyDataReader()
    reader.SetFileName(str(folder / last))
    reader.Update()
    lines = reader.GetOutput()
    assert lines.GetNumberOfLines() == 2  # the tank and the baffle
    corner = vtk_to_numpy(lines.GetPoints().GetData())[0, :2]
    tank0 = vtk_to_numpy(_read(vtk, folder / list(outline)[0].get("file")).GetPoints().GetData())[0, :2]
    assert corner - tank0 == pytest.approx(np.asarray(snapshots[-1]["tank_offset"]) - snapshots[0]["tank_offset"])


def _read(vtk, path):
    reader = vtk.vtkXMLPolyDataReader()
    reader.SetFileName(str(path))
    reader.Update()
    return reader.GetOutput()


@pytest.mark.parametrize("suffix, field", [(".mp4", "pressure"), (".gif", "speed")])
def test_animation_is_written_and_decodes(folder, tmp_path, suffix, field):
    target = tmp_path / f"flow{suffix}"
    result = CliRunner().invoke(app, ["animate", str(folder), "-o", str(target), "--fps", "5", "--field", field])
    assert result.exit_code == 0, result.output
    frames = len(read_snapshots(folder / "snapshots.h5"))
    if suffix == ".mp4":
        imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg")
        reader = imageio_ffmpeg.read_frames(str(target))
        meta = next(reader)
        images = [np.frombuffer(f, np.uint8) for f in reader]
        assert meta["fps"] == 5 and len(images) == frames
        assert images[0].std() > 10  # not a blank frame
    else:
        from PIL import Image

        image = Image.open(target)
        assert image.n_frames == frames
    assert not list(tmp_path.glob("*.tmp*"))


def test_animate_rejects_bad_requests(folder, tmp_path):
    runner = CliRunner()
    assert runner.invoke(app, ["animate", str(folder), "--field", "vorticity"]).exit_code == 2
    assert runner.invoke(app, ["animate", str(folder), "-o", str(tmp_path / "x.avi")]).exit_code == 2
    assert runner.invoke(app, ["animate", str(tmp_path)]).exit_code == 2


def test_plot_command_redraws_the_figures_and_the_report(folder):
    for name in ("particles.png", "velocity.png", "probes.png", "motion.png", "report.html"):
        (folder / name).unlink()
    result = CliRunner().invoke(app, ["plot", str(folder)])
    assert result.exit_code == 0, result.output
    import matplotlib.image

    for name in ("particles.png", "velocity.png", "probes.png", "motion.png"):  # the tank sways: motion.png
        assert matplotlib.image.imread(folder / name).shape[0] > 300
    page = (folder / "report.html").read_text()
    # self-contained: the figures are embedded, nothing is fetched
    images = re.findall(r'src="data:image/png;base64,([^"]+)"', page)
    assert len(images) == 4 and all(base64.b64decode(i)[:8] == b"\x89PNG\r\n\x1a\n" for i in images)
    assert not re.search(r'(src|href)="(http|//|[^d"#][^"]*\.(png|css|js))', page)
    assert "kishev-2006-baffle-0.1" in page and "[[baffle]]" in page and "left_20mm" in page


def test_vtk_command(folder):
    (folder / "particles.pvd").unlink()
    result = CliRunner().invoke(app, ["vtk", str(folder)])
    assert result.exit_code == 0 and (folder / "particles.pvd").is_file()


def test_compare_writes_standard_json(folder, tmp_path):
    """``sloshsph compare`` with an open window (``--from`` only): the JSON beside the figure
    is standard JSON (an open end is null, not Python's ``Infinity``, which strict readers
    refuse), and a run compared with itself has the same peak, reduction 0."""
    copy = tmp_path / "copy"
    shutil.copytree(folder, copy)
    out = tmp_path / "cmp.png"
    result = CliRunner().invoke(app, ["compare", str(folder), str(copy), "--probe", "left_20mm",
                                      "--from", "0.2", "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert out.stat().st_size > 0

    def refuse(token):
        raise ValueError(f"non-standard JSON constant {token}")

    data = json.loads(out.with_suffix(".json").read_text(), parse_constant=refuse)
    assert data["window"] == [0.2, None]
    # two runs of one case are told apart by their folders, not merged into one entry
    assert list(data["runs"]) == [f"kishev-2006-baffle-0.1 ({folder})", f"kishev-2006-baffle-0.1 ({copy})"]
    first, second = data["runs"].values()
    assert first["peak"] > 0.0 and second["peak"] == first["peak"] and second["reduction_percent"] == 0.0
    # one folder given twice: still two entries
    result = CliRunner().invoke(app, ["compare", str(folder), str(folder), "--probe", "left_20mm", "-o", str(out)])
    assert result.exit_code == 0, result.output
    twice = json.loads(out.with_suffix(".json").read_text(), parse_constant=refuse)
    # without --from/--to the window starts where the runs' loads count (summary.json loads_from)
    loads_from = json.loads((folder / "summary.json").read_text())["loads_from"]
    assert len(twice["runs"]) == 2 and twice["window"] == [loads_from, None] and loads_from > 0


def test_comparison_legend_signs():
    """The legend gives the change of the peak against the first run: a lower peak (a
    positive reduction) is negative."""
    from sloshsph.plots import _signed_percent

    assert _signed_percent(-74.0) == "−74 %"
    assert _signed_percent(12.4) == "+12 %"
    assert _signed_percent(-0.2) == _signed_percent(0.0) == "±0 %"


@pytest.mark.parametrize("threads, words", [(1, "on 1 thread<"), (2, "on 2 threads<")])
def test_report_counts_threads_in_good_english(tmp_path, threads, words):
    """report.html's speed row: "on 1 thread", not "on 1 threads"."""
    from sloshsph.report import write_report

    (tmp_path / "summary.json").write_text(json.dumps({"case": "x", "status": "completed", "threads": threads,
                                                       "particle_steps_per_second": 1e6}))
    page = write_report(tmp_path).read_text()
    assert words in page and "1 threads" not in page
