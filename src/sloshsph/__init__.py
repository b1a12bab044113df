"""sloshsph: weakly-compressible SPH for liquid sloshing, with the thesis' Coulomb wall."""

__version__ = "0.1.0"


def _numba_cache_dir() -> None:
    """Keep the compiled kernels in a folder named after a hash of the package's sources.

    Numba invalidates a cached function when its own file changes, not when a function it
    inlines from another module does: after an update that touched only ``neighbors.py`` the
    probes would keep the old cell numbering.  One cache folder per source version rules that
    out.  ``NUMBA_CACHE_DIR`` set by the user wins; otherwise the folder is
    ``$SLOSHSPH_CACHE_DIR`` (default ``~/.cache/sloshsph``)/numba-<hash>.
    """
    import hashlib
    import os
    from pathlib import Path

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


_numba_cache_dir()
