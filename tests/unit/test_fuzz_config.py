"""Property-based tests (Hypothesis) over case files: random values of random types in random
keys, missing keys and extra keys.  A case either resolves or is rejected with a CaseError
whose message starts with the key it is about (``section.key: ...``); anything else — a
traceback — is a bug.  Through the command line the same inputs exit 0 or 2.
``SLOSHSPH_FUZZ_EXAMPLES`` sets the number of random cases (300 by default)."""

from __future__ import annotations

import copy
import os
import re

import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from sloshsph.cli import app
from sloshsph.config import load_case_dict
from sloshsph.errors import CaseError
from sloshsph.setup import resolve_case

BASES = ["kishev-2006", "dam-break-koshizuka", "spheric-10", "cavity", "bredmose-h10-arrow-0.1",
         "delorme-prismatic", "linear-sloshing"]
KEY = re.compile(r"^[A-Za-z_][\w\-]*(\.[\w\-]+)*: \S")

# TOML-representable values, including the awkward ones
scalars = st.one_of(
    st.integers(-10**6, 10**6), st.floats(allow_nan=True, allow_infinity=True),
    st.floats(-1e3, 1e3), st.sampled_from([0, 0.0, -1, 1e-12, 1e12, "", "auto", "x", True, False]),
    st.text(max_size=8))
values = st.recursive(scalars, lambda inner: st.one_of(st.lists(inner, max_size=3),
                                                       st.dictionaries(st.text("abcxyz_", min_size=1, max_size=5),
                                                                       inner, max_size=2)), max_leaves=4)


def _paths(node, prefix=()):
    """Every key path of a case dict (into tables and lists of tables)."""
    if isinstance(node, dict):
        for key, value in node.items():
            yield (*prefix, key)
            yield from _paths(value, (*prefix, key))
    elif isinstance(node, list):
        for k, value in enumerate(node):
            if isinstance(value, dict):
                yield from _paths(value, (*prefix, k))


def _get_parent(data, path):
    node = data
    for part in path[:-1]:
        node = node[part]
    return node


@st.composite
def mutated_cases(draw):
    base = draw(st.sampled_from(BASES))
    data = copy.deepcopy(load_case_dict(base))
    for _ in range(draw(st.integers(1, 3))):
        paths = list(_paths(data))
        action = draw(st.sampled_from(["set", "set", "delete", "extra"]))
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        parent = _get_parent(data, path)
        if action == "set":
            parent[path[-1]] = draw(values)
        elif action == "delete":
            del parent[path[-1]]
        elif isinstance(parent, dict):
            parent[draw(st.text("abcdefgh_", min_size=1, max_size=6))] = draw(scalars)
    return data


def _check(data):
    try:
        resolve_case(data)
    except CaseError as err:
        message = str(err)
        assert KEY.match(message), f"message does not start with a key: {message!r}"


@settings(max_examples=int(os.environ.get("SLOSHSPH_FUZZ_EXAMPLES", 300)), deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated_cases())
def test_random_case_files_resolve_or_name_the_key(data):
    _check(data)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                 HealthCheck.function_scoped_fixture])
@given(mutated_cases())
def test_random_case_files_on_the_command_line_exit_0_or_2(tmp_path, data):
    path = tmp_path / "case.toml"
    try:
        text = tomli_w.dumps(data)
    except (TypeError, ValueError):
        return  # not writable as TOML (e.g. a NaN key): no file to read
    path.write_text(text, encoding="utf-8")
    result = CliRunner().invoke(app, ["show-config", str(path)])
    assert result.exit_code in (0, 2), result.output
    assert "Traceback" not in result.output
    if result.exit_code == 2:
        message = " ".join(result.output.split()).removeprefix("error: ")
        assert KEY.match(message), message


@pytest.mark.parametrize("override", ["tank.width=-1", "particles.dx=nan", "particles.dx=inf", "fill=3",
                                      "fill.0.depth='deep'", "motion.period=0", "probe.0.position=[1]",
                                      "baffle.0.height=0.1", "sph.kernel=1", "time.end=[]", "tank=[]"])
def test_known_bad_overrides_name_their_key(override):
    key = override.split("=")[0].split(".")[0]
    with pytest.raises(CaseError) as err:
        resolve_case("kishev-2006", [override])
    assert KEY.match(str(err.value)) and str(err.value).startswith(key), str(err.value)
