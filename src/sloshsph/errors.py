"""Every error sloshsph reports to a user, in one place (the bottom layer: any module may raise
them, the command line and the Python API catch them).

* :class:`CaseError` — a mistake in a case: unknown key, wrong type, impossible geometry,
  unstable Δt; the message is one line and starts with the offending key (exit status 2).
* :class:`GeometryError` — impossible geometry found while building a tank or baffle; its
  message starts with the key relative to its section (``baffle.0.`` is prefixed where it is
  caught) — a :class:`CaseError`.
* :class:`StudyError` — a bad study file or option (a :class:`CaseError`).
* :class:`CompareError` — a folder given to ``compare`` is not a run, or lacks the probe
  (:class:`RunFolderError`: one given to ``ss.open``).
* :class:`CheckpointError` — no usable checkpoint, or one of another run.
* :class:`OutputError` — a folder or file that cannot be created or written (read-only file
  system, a file where a folder should be, no permission, disk full); the message names the
  path (exit status 2).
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


class RunFolderError(CompareError):
    """A folder given as a run's output (``ss.open``) is not one."""


class CheckpointError(SloshError, ValueError):
    """No usable checkpoint, or one that belongs to another run."""


class OutputError(SloshError, OSError):
    """A folder or file that cannot be created or written; the message names the path."""


def output_error(path, err: OSError, doing: str = "write") -> OutputError:
    """One line for an operating-system error on ``path``: what could not be done, and why."""
    from pathlib import Path

    path = Path(path)
    reason = err.strerror or str(err)
    blocker = next((p for p in [path, *path.parents] if p.exists() and not p.is_dir()), None)
    if blocker is not None and blocker != path:
        reason = f"{blocker} is a file, not a folder"
    return OutputError(f"--output: cannot {doing} {path} ({reason})")


class RunFailed(SloshError, RuntimeError):
    """The simulation blew up; the message says which check failed, when and what to try."""
