"""The compiled-kernel cache lives in one folder per version of the sources (see
sloshsph/__init__.py: Numba alone would keep a kernel whose inlined helper changed)."""

import os
import subprocess
import sys


def _cache_dir(env_extra):
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env.update(env_extra)
    out = subprocess.run([sys.executable, "-c", "import sloshsph, numba; print(numba.config.CACHE_DIR)"],
                         env=env, capture_output=True, text=True, check=True)
    return out.stdout.strip()


def test_cache_folder_is_named_by_the_source_hash(tmp_path):
    folder = _cache_dir({"SLOSHSPH_CACHE_DIR": str(tmp_path)})
    assert folder.startswith(str(tmp_path)) and os.path.basename(folder).startswith("numba-")
    assert os.path.isdir(folder)
    assert _cache_dir({"SLOSHSPH_CACHE_DIR": str(tmp_path)}) == folder  # same sources, same folder


def test_user_numba_cache_dir_wins(tmp_path):
    assert _cache_dir({"NUMBA_CACHE_DIR": str(tmp_path / "mine")}) == str(tmp_path / "mine")
