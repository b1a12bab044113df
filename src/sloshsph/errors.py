"""Every error sloshsph reports to a user, in one place (the bottom layer: any module may raise
them, the command line and the Python API catch them).

* :class:`CaseError` — a mistake in a case: unknown key, wrong type, impossible geometry,
  unstable Δt; the message is one line and starts with the offending key (exit status 2).
* :class:`GeometryError` — impossible geometry found while building a tank or baffle; its
  message starts with the key relative to its section (``baffle.0.`` is prefixed where it is
  caught) — a :class:`CaseError`.
* :class:`StudyError` — a bad study file or option (a :class:`CaseError`).
* :class:`CompareError` — a folder given to ``compare`` is not a run, or lacks the probe.
* :class:`CheckpointError` — no usable checkpoint, or one of another run.
* :class:`RunFailed` — the simulation blew up; the message says which check failed, when and
  what to try (exit status 1).
"""


class SloshError(Exception):
    """Base of sloshsph's user-facing errors."""


class CaseError(SloshError, ValueError):
    """A user mistake in a case: unknown key, wrong type, impossible geometry, unstable dt.

    The message is one line and starts with the offending key.
    """


class GeometryError(CaseError):
    """Impossible geometry; the message starts with the key (relative to its section)."""


class StudyError(CaseError):
    """A bad study file or option; the message names the key."""


class CompareError(SloshError, ValueError):
    """A folder is not a run output, or lacks the probe."""


class CheckpointError(SloshError, ValueError):
    """No usable checkpoint, or one that belongs to another run."""


class RunFailed(SloshError, RuntimeError):
    """The simulation blew up; the message says which check failed, when and what to try."""
