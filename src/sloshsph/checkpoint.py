"""Checkpoints: everything a run needs to go on exactly where it stopped.

A checkpoint is one ``.npz`` file in ``OUT/checkpoints/`` (``checkpoint-<steps>.npz``) holding,
by field name, the particle arrays in their current (cell-sorted) order (``particles.<field>``),
the rates the next step starts from (``rates.<field>``), the integrator state's per-particle
fields (``integrator.<field>``), the probe, force and leak histories so far, and a JSON record
of the loop's scalars (time, step count, next output times, Δt bounds, timers) and of the
integrator state's scalars.  It is
written to a temporary name, flushed to disk (fsync) and renamed, so a checkpoint is complete
or absent; the newest ``keep`` are kept.

Restoring the arrays in their stored order, with the same sort counter and grid, makes the
continued run repeat the operations of an uninterrupted one: the same thread count gives the
same state to the last bit.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import numpy as np

from .errors import CheckpointError

FORMAT = 2  # 2: arrays stored by the field names of Particles, Rates and the integrator state
FOLDER = "checkpoints"


def config_digest(config_text: str) -> str:
    return hashlib.sha1(config_text.encode()).hexdigest()[:16]


def write_checkpoint(out: Path, meta: dict, arrays: dict[str, np.ndarray], keep: int) -> Path:
    folder = out / FOLDER
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"checkpoint-{int(meta['steps']):010d}.npz"
    tmp = path.with_name(path.name + ".tmp")
    record = json.dumps({"format": FORMAT, **meta}).encode()
    with open(tmp, "wb") as handle:
        np.savez(handle, _meta=np.frombuffer(record, np.uint8), **arrays)
        handle.flush()
        os.fsync(handle.fileno())
    os.replace(tmp, path)
    _fsync_dir(folder)
    for old in sorted(folder.glob("checkpoint-*.npz"))[:-keep]:
        old.unlink(missing_ok=True)
    return path


def _fsync_dir(folder: Path) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def read_checkpoint(path: Path) -> tuple[dict, dict[str, np.ndarray]]:
    with np.load(path, allow_pickle=False) as data:
        arrays = {key: data[key] for key in data.files if key != "_meta"}
        meta = json.loads(bytes(data["_meta"]).decode())
    if meta.get("format") != FORMAT:
        raise CheckpointError(f"{path}: checkpoint format {meta.get('format')} (this version reads {FORMAT})")
    return meta, arrays


def latest_checkpoint(out: Path, run_id: str | None = None) -> tuple[Path, dict, dict[str, np.ndarray]]:
    """The newest readable checkpoint in ``out`` of the run ``run_id`` (None: of any run);
    CheckpointError when there is none."""
    folder = out / FOLDER
    candidates = sorted(folder.glob("checkpoint-*.npz"), reverse=True) if folder.is_dir() else []
    others = 0
    for path in candidates:
        try:
            meta, arrays = read_checkpoint(path)
        except (OSError, ValueError, KeyError):
            continue  # unreadable: try the one before
        if run_id is not None and meta.get("run_id") != run_id:
            others += 1  # left by another run in this folder: never continued
            continue
        return path, meta, arrays
    if others:
        raise CheckpointError(f"--resume: the checkpoints in {folder}/ belong to another run than the one "
                              f"{out / 'run-id.json'} names; start the run again with --overwrite")
    raise CheckpointError(f"--resume: no checkpoint in {out / FOLDER}/ (a run writes one every "
                          "output.checkpoint_wall_interval seconds, every output.checkpoint_interval "
                          "simulated seconds, and when it is interrupted)")
