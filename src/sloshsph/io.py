"""Output files of a run.  Every file is written to a temporary name and renamed, so a killed
run leaves each file complete or absent."""

from __future__ import annotations

import csv
import json
import math
import os
from pathlib import Path

import numpy as np


def _h5py():
    """h5py, imported when a snapshot file is first opened (a run without snapshots never
    loads it: ~11 MiB less in the solver process)."""
    import h5py

    return h5py


def atomic_write_text(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w", encoding="utf-8") as handle:
        handle.write(text)
        handle.flush()
        os.fsync(handle.fileno())
    os.replace(tmp, path)


def write_probes_csv(path: Path, names: list[str], times: list[float], rows: list[list[float]]) -> None:
    """``time`` [s] then one column per probe (SI units), one row per sample."""
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(["time", *names])
        for t, row in zip(times, rows):
            writer.writerow([f"{t:.6f}", *(f"{value:.6g}" for value in row)])
        handle.flush()
        os.fsync(handle.fileno())
    os.replace(tmp, path)


def write_impacts_csv(path: Path, events: dict, threshold: float) -> None:
    """One row per impact: probe, threshold [Pa], start [s], time of peak [s], peak [Pa],
    rise time [s], duration [s], pressure impulse [Pa·s] (Peregrine 2003)."""
    lines = ["probe,threshold,start,time,peak,rise_time,duration,impulse"]
    for name, evs in events.items():
        for ev in evs:
            lines.append(f"{name},{threshold:.6g},{ev['start']:.6f},{ev['time']:.6f},{ev['peak']:.6g},"
                         f"{ev['rise_time']:.6f},{ev['duration']:.6f},{ev['impulse']:.6g}")
    atomic_write_text(path, "\n".join(lines) + "\n")


def read_probes_csv(path: Path) -> dict[str, np.ndarray]:
    with open(path, newline="", encoding="utf-8") as handle:
        reader = csv.reader(handle)
        header = next(reader)
        data = np.array([[float(v) for v in row] for row in reader]).reshape(-1, len(header))
    return {name: data[:, k] for k, name in enumerate(header)}


def write_json(path: Path, data: dict) -> None:
    """``data`` as standard JSON (RFC 8259): a non-finite number — an open window end, a
    quantity that does not exist — is written as ``null``, which every JSON reader accepts
    (``Infinity``/``NaN`` are Python's extension, refused by strict parsers such as jq's)."""
    atomic_write_text(path, json.dumps(_finite(data), indent=2, sort_keys=False, allow_nan=False) + "\n")


def _finite(value):
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite(v) for v in value]
    return value


class SnapshotWriter:
    """Particle snapshots in one HDF5 file: ``/snapshots/NNNNNN/{x, v, rho, p, kind}``.

    Each group has the attribute ``time`` [s]; arrays are in the particles' original order.
    The file is built under a temporary name and renamed when closed.
    """

    def __init__(self, path: Path, attrs: dict, keep_first: int | None = None):
        """``keep_first``: continue a resumed run's file, keeping its first snapshots (those
        taken before the checkpoint) and dropping later ones.  ``lost`` tells when the file
        of the interrupted run could not be read (killed while writing): the new file then
        starts at the checkpoint."""
        self.path = path
        self.tmp = path.with_name(path.name + ".tmp")
        self.lost = False
        self.count = 0
        if keep_first is not None and self._reopen(keep_first):
            return
        self.lost = keep_first is not None and keep_first > 0
        self.file = _h5py().File(self.tmp, "w")
        for key, value in attrs.items():
            self.file.attrs[key] = value
        self.group = self.file.create_group("snapshots")
        self.count = keep_first or 0

    def _reopen(self, keep_first: int) -> bool:
        for source in (self.tmp, self.path):
            if not source.exists():
                continue
            try:
                with _h5py().File(source, "r") as f:
                    f["snapshots"]
            except (OSError, KeyError):
                continue
            if source != self.tmp:
                os.replace(source, self.tmp)
            self.file = _h5py().File(self.tmp, "a")
            self.group = self.file["snapshots"]
            for name in list(self.group):
                if int(name) >= keep_first:
                    del self.group[name]
            self.count = keep_first
            return True
        return False

    def write(self, t: float, particles, kinematics=None, pivot=None) -> None:
        """Write one snapshot; ``kinematics``/``pivot`` record where the tank is (attributes
        ``tank_offset`` [m], ``tank_angle`` [rad], ``pivot`` [m], tank frame)."""
        g = self.group.create_group(f"{self.count:06d}")
        g.attrs["time"] = t
        if kinematics is not None:
            g.attrs["tank_offset"] = np.asarray(kinematics.d, float)
            g.attrs["tank_angle"] = float(kinematics.theta)
            g.attrs["pivot"] = np.asarray(pivot, float)
            if kinematics.dim == 3:
                g.attrs["tank_angles"] = np.zeros(3) if kinematics.angles is None else np.asarray(kinematics.angles)
        order = np.argsort(particles.pid)
        g.create_dataset("x", data=particles.x[order])
        g.create_dataset("v", data=particles.v[order].astype(np.float32))
        g.create_dataset("rho", data=particles.rho[order].astype(np.float32))
        g.create_dataset("p", data=particles.p[order].astype(np.float32))
        g.create_dataset("kind", data=particles.kind[order])
        self.count += 1
        self.file.flush()

    def flush(self) -> None:
        self.file.flush()

    def close(self) -> None:
        self.file.close()
        os.replace(self.tmp, self.path)


def read_snapshots(path: Path) -> list[dict]:
    """All snapshots as dicts of arrays plus ``time``."""
    out = []
    with _h5py().File(path, "r") as f:
        for name in sorted(f["snapshots"]):
            g = f["snapshots"][name]
            item = {key: g[key][...] for key in g}
            item["time"] = float(g.attrs["time"])
            for key in ("tank_offset", "tank_angle", "pivot", "tank_angles"):
                if key in g.attrs:
                    item[key] = g.attrs[key]
            out.append(item)
    return out
