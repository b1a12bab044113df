"""A run's output folder: what marks one as holding a run, the run's id, and clearing it.

A fresh run refuses a folder that holds another run (its ``config.toml``, ``summary.json``,
``checkpoints/``, ``probes.csv`` or ``snapshots.h5``) unless told to overwrite it; it then
removes that run's outputs, and only those, before it writes its own.  ``run-id.json`` names the
run (a random id, the case, the start time); every checkpoint carries the id, and ``--resume``
only takes a checkpoint of the run the folder names.  Folders written before run ids existed
have no ``run-id.json``: their checkpoints are taken as before.
"""

from __future__ import annotations

import json
import shutil
import uuid
from datetime import datetime, timezone
from pathlib import Path

from .io import atomic_write_text

RUN_ID_FILE = "run-id.json"
MARKERS = ("config.toml", "summary.json", "checkpoints", "probes.csv", "snapshots.h5")
OUTPUT_FILES = ("config.toml", "config.toml.tmp", "summary.json", "probes.csv", "forces.csv", "motion.csv",
                "impacts.csv", "snapshots.h5", "snapshots.h5.tmp", "report.html", "particles.pvd", "outline.pvd",
                "tank.pvd", "particles.png", "velocity.png", "probes.png", "motion.png", "animation.mp4",
                RUN_ID_FILE)
OUTPUT_FOLDERS = ("checkpoints", "vtk")


def previous_run(out: Path) -> list[str]:
    """The names in ``out`` that show it holds a run (empty: a new or unrelated folder)."""
    return [name for name in MARKERS if (out / name).exists()]


def refuse_or_clear(out: Path, overwrite: bool) -> None:
    """Before a fresh run into ``out``: a :class:`~sloshsph.errors.OutputError` naming what is
    there when it holds another run, unless ``overwrite``; then that run's outputs are removed
    (other files in the folder stay)."""
    from .errors import OutputError

    found = previous_run(out)
    if not found:
        return
    if not overwrite:
        raise OutputError(f"--output: {out} holds another run ({', '.join(found)}); give --overwrite "
                          "(overwrite=True in Python) to replace it, --resume to continue it, or another folder")
    for name in OUTPUT_FOLDERS:
        shutil.rmtree(out / name, ignore_errors=True)
    for name in OUTPUT_FILES:
        (out / name).unlink(missing_ok=True)


def new_run_id() -> str:
    return uuid.uuid4().hex


def write_run_id(out: Path, run_id: str, case_name: str) -> None:
    atomic_write_text(out / RUN_ID_FILE, json.dumps(
        {"run_id": run_id, "case": case_name, "started": datetime.now(timezone.utc).isoformat(timespec="seconds")},
        indent=2) + "\n")


def folder_run_id(out: Path) -> str | None:
    """The id of the run in ``out`` (None: a folder from before run ids, or none written)."""
    try:
        return str(json.loads((out / RUN_ID_FILE).read_text())["run_id"])
    except (OSError, ValueError, KeyError, TypeError):
        return None
