"""Case files: layering, round trip, and one-line errors for user mistakes (exit 2)."""

import subprocess
import sys
import tomllib

import pytest

from sloshsph.config import builtin_case_names, case_to_toml, unit_of
from sloshsph.errors import CaseError
from sloshsph.setup import resolve_case

EXPECTED_CASES = {"hydrostatic", "dam-break-koshizuka", "dam-break-lobovsky", "dam-break-cruchaga",
                  "dam-break-monaghan", "cavity"}


def cli(*args, input_text=None):
    return subprocess.run([sys.executable, "-m", "sloshsph", *args], capture_output=True, text=True,
                          timeout=120)


def test_builtin_cases_present():
    assert EXPECTED_CASES <= set(builtin_case_names())


def test_layering_defaults_file_overrides():
    case = resolve_case("hydrostatic", ["sph.boundary=lennard_jones", "sph.artificial_viscosity.alpha=0.1",
                                        "fill.0.depth=0.15"], dx=0.02, end_time=0.3)
    assert case.sph.boundary == "lennard_jones"
    assert case.sph.artificial_viscosity.alpha == 0.1
    assert case.fill[0].depth == 0.15
    assert case.particles.dx == 0.02 and case.time.end == 0.3
    assert case.sph.kernel == "wendland_c2"  # default kept
    assert case.tank.width == 0.4  # from the file


def test_resolved_config_round_trips():
    case = resolve_case("dam-break-lobovsky")
    again = resolve_case(tomllib.loads(case_to_toml(case)))
    assert again == case


@pytest.mark.parametrize("override,key", [
    ("sph.bogus=1", "sph.bogus"),
    ("particles.dx='abc'", "particles.dx"),
    ("sph.boundary=magnets", "sph.boundary"),
    ("sph.kernel=quintic", "sph.kernel"),
    ("time.dt=0.01", "time.dt"),
    ("particles.dx=5.0", "particles.dx"),
    ("fill.0.depth=0.5", "fill.0"),
    ("probe.0.position=[2.0, 0.0]", "probe.0.position"),
    ("time.end=-1", "time.end"),
    ("tank.roof=3", "tank.roof"),
])
def test_bad_input_names_the_key(override, key):
    with pytest.raises(CaseError) as err:
        resolve_case("hydrostatic", [override])
    message = str(err.value)
    assert message.startswith(key) and "\n" not in message


@pytest.mark.parametrize("args,key", [
    (["run", "hydrostatic", "--set", "sph.bogus=1"], "sph.bogus"),
    (["run", "hydrostatic", "--set", "time.dt=0.01"], "time.dt"),
    (["run", "no-such-case"], "case"),
    (["run", "hydrostatic", "--threads", "100000"], "--threads"),
    (["show-config", "hydrostatic", "--set", "fill.0.depth=0.5"], "fill.0"),
])
def test_cli_bad_input_exit_2_without_traceback(args, key, tmp_path):
    result = cli(*args, "-o", str(tmp_path / "o")) if args[0] == "run" else cli(*args)
    assert result.returncode == 2
    assert "Traceback" not in result.stderr + result.stdout
    lines = [line for line in result.stderr.strip().splitlines() if line.strip()]
    assert len(lines) == 1 and key in lines[0]


def test_bad_toml_file(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text("[time\nend = 1\n")
    result = cli("run", str(path), "-o", str(tmp_path / "o"))
    assert result.returncode == 2 and "not valid TOML" in result.stderr and "Traceback" not in result.stderr


def test_show_config_prints_resolved_toml():
    result = cli("show-config", "dam-break-koshizuka", "--set", "sph.boundary=dynamic")
    assert result.returncode == 0
    data = tomllib.loads(result.stdout)
    assert data["sph"]["boundary"] == "dynamic" and data["case"]["name"] == "dam-break-koshizuka"


def test_cases_lists_descriptions():
    result = cli("cases")
    assert result.returncode == 0
    for name in EXPECTED_CASES:
        assert name in result.stdout


@pytest.mark.parametrize("key, unit", [
    ("motion.period", "s"), ("motion.amplitude", "m"), ("fill.0.depth", "m"), ("particles.dx", "m"),
    ("fluid.density", "kg/m³"), ("fluid.viscosity", "m²/s"), ("sph.artificial_viscosity.alpha", "-"),
    ("motion.structure.sway.load.period", "s"), ("motion.structure.sway.stiffness", "N/m"),
    ("fill", ""), ("case.description", ""), ("baffle", ""), ("no.such.key", ""),
])
def test_unit_of_reads_the_schema(key, unit):
    """study.png's axes and the study table take units from the fields' descriptions."""
    assert unit_of(key) == unit


def test_unit_of_a_rotation_is_its_angle():
    """One description, a unit per variant: a pitched tank's amplitude is in degrees."""
    pitch, sway = resolve_case("akyildiz-2006-pitch", []), resolve_case("kishev-2006", [])
    assert (unit_of("motion.amplitude", pitch), unit_of("motion.amplitude", sway)) == ("deg", "m")
    assert unit_of("motion.period", pitch) == "s"


def test_fill_fraction_of_the_height():
    """Issue 38: ``[[fill]] fraction`` as 0.3 or "30%" of the tank's inner height, resolved to a
    depth (2D and 3D, a cylinder by its diameter); more than the whole, or two forms, refused."""
    for given in (0.3, "30%", "30 %"):
        case = resolve_case("hydrostatic", [("fill", [{"fraction": given}])])
        assert case.fill[0].depth == pytest.approx(0.3 * case.tank.height) and case.fill[0].fraction is None
    tanker = resolve_case("road-tanker", [("fill", [{"fraction": "50%"}])])
    assert tanker.fill[0].depth == pytest.approx(0.5 * tanker.tank.height)
    for bad, words in (("130%", "more than the whole height"), ("lots", 'percentage ("30%")'),
                       (0.0, "greater than 0")):
        with pytest.raises(CaseError, match=r"^fill\.0\.fraction: ") as err:
            resolve_case("hydrostatic", [("fill", [{"fraction": bad}])])
        assert words in str(err.value)
    with pytest.raises(CaseError, match="give one of depth, volume, fraction .*got depth and fraction"):
        resolve_case("hydrostatic", [("fill", [{"fraction": 0.3, "depth": 0.1}])])
    with pytest.raises(CaseError, match=r"got depth and fraction; .*--set 'fill=\[\{fraction = 0\.3\}\]'"):
        resolve_case("hydrostatic", ["fill.0.fraction=0.3"])  # --set adds a key beside the file's depth


def test_a_fill_too_deep_is_told_as_a_depth():
    """A layer deeper than the tank names its depth and the tank's height, not a block's corners."""
    with pytest.raises(CaseError, match=r"^fill\.0\.depth: 0\.5 m is deeper than the tank \(0\.3 m high\)$"):
        resolve_case("hydrostatic", ["fill.0.depth=0.5"])
    with pytest.raises(CaseError, match=r"^fill\.0\.depth: 5 m is deeper than the tank \(0\.3 m high\)$"):
        resolve_case("hydrostatic-3d", ["fill.0.depth=5.0"])


@pytest.mark.parametrize("override,hint", [
    ("sph.kernal=cubic_spline", "sph.kernal: unknown key (did you mean 'kernel'?)"),
    ("fill.0.dept=0.1", "fill.0.dept: unknown key (did you mean 'depth'?)"),
    ("tank.widht=1.0", "tank.widht: unknown key (did you mean 'width'?)"),
    ("sph.zzz=1", "sph.zzz: unknown key (known: kernel, h_factor,"),
])
def test_an_unknown_key_suggests_the_closest(override, hint):
    with pytest.raises(CaseError) as err:
        resolve_case("hydrostatic", [override])
    assert str(err.value).startswith(hint)


def test_an_unknown_case_name_suggests_the_closest():
    with pytest.raises(CaseError) as err:
        resolve_case("kishev")
    message = str(err.value)
    assert "did you mean 'kishev-2006'" in message and "sloshsph cases" in message
    assert "dam-break-lobovsky" not in message  # not every case listed
    with pytest.raises(CaseError) as err:
        resolve_case("zzzz")
    assert "did you mean" not in str(err.value)


def test_the_command_line_suggests_a_case_and_a_key():
    result = cli("show-config", "kishev-2006-bafle-0.1")
    assert result.returncode == 2 and "did you mean 'kishev-2006-baffle-0.1'" in result.stderr
    result = cli("show-config", "hydrostatic", "--set", "fill.0.dpth=0.1")
    assert result.returncode == 2 and "fill.0.dpth: unknown key (did you mean 'depth'?)" in result.stderr
    result = cli("validate", "spheric-1O")
    assert result.returncode == 2 and "did you mean 'spheric-10'" in result.stderr
