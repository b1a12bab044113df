"""sloshsph: weakly-compressible SPH for liquid sloshing, with the thesis' Coulomb wall.

The Python API (see the README, "From Python")::

    import sloshsph as ss
    case = ss.load_case("kishev-2006", dx=0.01, set={"sph.boundary": "lennard_jones"})
    res = ss.run(case, out="out/k")
    res.probes, res.forces, res.summary, res.impacts

:func:`load_case`, :func:`run`, :func:`open` (a finished run's :class:`Result` from its
folder), :func:`cases`, :class:`Case`, :class:`Result`, the parameter
studies (:func:`load_study`, :func:`run_study`) and the errors
(:class:`CaseError`, :class:`RunFailed`, …) are imported on first use, so that ``import
sloshsph`` stays light.
"""

from . import kernel_cache

__version__ = "0.2.0"

kernel_cache.configure()

# name → module (or module:name) of the public API (imported when first used)
_API = {"load_case": "api", "run": "api", "cases": "api", "Result": "api", "open": "api:open_run",
        "open_run": "api", "load_study": "sweep", "run_study": "sweep",
        "Case": "setup", "CaseError": "errors", "RunFailed": "errors", "CheckpointError": "errors",
        "StudyError": "errors", "SloshError": "errors", "RunFolderError": "errors"}

# ``open`` stays out of ``from sloshsph import *``: it would hide the built-in open
__all__ = ["__version__", *(name for name in _API if name != "open")]


def __getattr__(name: str):
    if name in _API:
        from importlib import import_module

        module, _, attribute = _API[name].partition(":")
        value = getattr(import_module(f"{__name__}.{module}"), attribute or name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_API))
