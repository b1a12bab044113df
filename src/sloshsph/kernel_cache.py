"""Numba's kernel cache: where compiled kernels are kept, and how a run makes sure it loads them
instead of compiling them itself.

* :func:`configure` (at import): one cache folder per version of the package's sources,
  ``$SLOSHSPH_CACHE_DIR`` (default ``~/.cache/sloshsph``)/numba-<hash>, unless
  ``NUMBA_CACHE_DIR`` is set — Numba does not invalidate a kernel when a function it inlines
  from another module changes;
* :func:`refuse_compiling`: a context in which a kernel Numba would compile raises
  :class:`WouldCompile` (Numba's event API, ``numba:compile``);
* :func:`compile_lock`: held while compiling into the cache, so processes that start together
  compile each kernel once;
* :func:`compile_in_child`: compile a case's kernels in a child process (``python -m
  sloshsph.warm``) so this one loads them: a process that has just compiled the parallel
  kernels differs in the last bits from one that loads them.  Why: the docs' "Design" page.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import subprocess
import sys
import tempfile
from pathlib import Path


def configure() -> None:
    """Point Numba's cache at the folder of this version of the sources (module docstring)."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    digest = hashlib.sha1()
    here = Path(__file__).resolve().parent
    for path in sorted(here.rglob("*.py")):
        digest.update(path.relative_to(here).as_posix().encode())
        digest.update(path.read_bytes())
    base = Path(os.environ.get("SLOSHSPH_CACHE_DIR", Path.home() / ".cache" / "sloshsph"))
    folder = base / f"numba-{digest.hexdigest()[:16]}"
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:  # read-only home: fall back to Numba's default (next to the sources)
        return
    import numba

    numba.config.CACHE_DIR = str(folder)


class WouldCompile(Exception):
    """Raised inside :func:`refuse_compiling` where Numba was about to compile a kernel."""


def refuse_compiling():
    """Context in which compiling any kernel raises :class:`WouldCompile` (its name)."""
    from numba.core import event as numba_event

    class _Refusal(numba_event.Listener):
        def on_start(self, event):
            dispatcher = event.data.get("dispatcher")
            raise WouldCompile(getattr(getattr(dispatcher, "py_func", None), "__qualname__", "?"))

        def on_end(self, event):
            pass

    return numba_event.install_listener("numba:compile", _Refusal())


def cache_folder() -> str:
    """Where Numba keeps the compiled kernels (for messages)."""
    import numba

    return numba.config.CACHE_DIR or "next to the sources"


# a kernel every run of a dimension compiles (placing the walls with the tank's motion), by
# the name Numba's cache files carry ("frames.place_rigid-167.py311.nbi"): seen in the caches
# a 2D and a 3D hydrostatic run filled
_MARKERS = {2: "frames.place_rigid-*.nbi", 3: "frames.place_rigid_3d-*.nbi"}


def kernels_cached(dim: int | None = None) -> bool:
    """Whether Numba's cache holds this package's compiled kernels (``*.nbi`` index files in
    :func:`cache_folder`, or, without one, in the package's ``__pycache__`` folders), for a
    ``dim``-D case where given: where not, a run compiles them first.  By file, not by
    signature: a cache filled by a case with other options (another wall treatment) counts as
    holding them, though such a run compiles a few kernels more."""
    import numba

    here = Path(__file__).resolve().parent
    folders = [Path(numba.config.CACHE_DIR)] if numba.config.CACHE_DIR else list(here.rglob("__pycache__"))
    pattern = _MARKERS.get(dim, "*.nbi")
    return any(folder.is_dir() and any(folder.rglob(pattern)) for folder in folders)


def compile_in_child(case_toml: str) -> str | None:
    """Compile the time loop's kernels for the case ``case_toml`` (its resolved TOML) into
    Numba's cache in a child process; None when done, else why not (one line)."""
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "case.toml"
        path.write_text(case_toml)
        try:
            done = subprocess.run([sys.executable, "-m", "sloshsph.warm", str(path)],
                                  capture_output=True, text=True)
        except OSError as err:
            return f"no child process: {err}"
    if done.returncode == 0:
        return None
    lines = done.stderr.strip().splitlines()
    return "the compiling process failed" + (f": {lines[-1]}" if lines else f" (exit {done.returncode})")


@contextlib.contextmanager
def compile_lock(waiting=None):
    """Hold the cache folder's compile lock (an exclusive ``flock`` on ``compile.lock`` there,
    released by the system if the process dies); ``waiting()`` is called once if another
    process holds it.  Without ``fcntl`` (Windows) or a writable folder: no lock."""
    try:
        import fcntl
    except ImportError:
        yield
        return
    import numba

    folder = Path(numba.config.CACHE_DIR or tempfile.gettempdir())
    try:
        handle = open(folder / "compile.lock", "a")
    except OSError:
        yield
        return
    with handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            if waiting is not None:
                waiting()
            fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)
