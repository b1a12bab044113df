"""Every module the package imports from outside the standard library is a declared dependency
(pyproject.toml), or an optional one behind its extra — read from the sources, imports inside
functions included.  (CI also installs the package without extras and runs every built-in case:
.ci/every_case.py.)"""

import ast
import re
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
# import name -> distribution, where they differ
DISTRIBUTION = {"tomli_w": "tomli-w", "distributed": "dask", "imageio_ffmpeg": "imageio-ffmpeg", "yaml": "pyyaml"}


def _declared():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    name = lambda spec: re.split(r"[\[<>=!~ ;]", spec, maxsplit=1)[0].strip().lower()  # noqa: E731
    required = {name(s) for s in project["dependencies"]}
    optional = {extra: {name(s) for s in specs} for extra, specs in project["optional-dependencies"].items()}
    return required, optional


def _imports():
    found = {}
    for path in sorted((ROOT / "src" / "sloshsph").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            else:
                continue
            for full in names:
                top = full.split(".")[0]
                if top != "sloshsph" and top not in sys.stdlib_module_names:
                    found.setdefault(top, set()).add(path.relative_to(ROOT).as_posix())
    return found


def test_every_import_is_declared():
    required, optional = _declared()
    # optional ones: imported only where their feature is asked for, each guarded
    allowed_optional = {"pyarrow": "parquet", "imageio_ffmpeg": "video", "trimesh": "mesh"}
    missing = []
    for module, where in _imports().items():
        dist = DISTRIBUTION.get(module, module).lower()
        if dist in required:
            continue
        extra = allowed_optional.get(module)
        if extra and DISTRIBUTION.get(module, module).lower() in optional.get(extra, set()):
            continue
        missing.append(f"{module} ({', '.join(sorted(where))})")
    assert not missing, "imported but not declared in pyproject.toml: " + "; ".join(missing)


def test_the_scanner_sees_the_imports():
    found = _imports()
    assert {"numpy", "numba", "scipy", "pandas", "psutil", "matplotlib"} <= set(found)
