"""The layers only point down: the import contract in pyproject.toml, checked with
import-linter (lint-imports), which reads every import of the package — those inside
functions too."""

import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_import_contract_is_kept():
    exe = shutil.which("lint-imports") or str(Path(sys.executable).with_name("lint-imports"))
    done = subprocess.run([exe], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout[-4000:] + done.stderr[-2000:]
    assert "sloshsph layers KEPT" in done.stdout and "0 broken" in done.stdout
