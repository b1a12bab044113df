"""sloshsph: weakly-compressible SPH for liquid sloshing, with the thesis' Coulomb wall.

The Python API (see the README, "From Python")::

    import sloshsph as ss
    case = ss.load_case("kishev-2006", dx=0.01, set={"sph.boundary": "lennard_jones"})
    res = ss.run(case, out="out/k")
    res.probes, res.forces, res.summary, res.impacts

:func:`load_case`, :func:`run`, :func:`cases`, :class:`Case`, :class:`Result`, the parameter
studies (:func:`load_study`, :func:`run_study`) and the errors
(:class:`CaseError`, :class:`RunFailed`, …) are imported on first use, so that ``import
sloshsph`` stays light.
"""

from . import kernel_cache

__version__ = "0.2.0"

kernel_cache.configure()

# name → module of the public API (imported when first used)
_API = {"load_case": "api", "run": "api", "cases": "api", "Result": "api", "load_study": "sweep", "run_study": "sweep",
        "Case": "setup", "CaseError": "errors", "RunFailed": "errors", "CheckpointError": "errors",
        "StudyError": "errors", "SloshError": "errors"}

__all__ = ["__version__", *_API]


def __getattr__(name: str):
    if name in _API:
        from importlib import import_module

        value = getattr(import_module(f"{__name__}.{_API[name]}"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))
