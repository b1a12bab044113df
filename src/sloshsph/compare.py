"""Compare runs: one probe's history from several output folders on one figure, and the peak
reduction of each run relative to the first (the reference, e.g. the tank without baffle)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .errors import CompareError
from .io import read_probes_csv, write_json
from .plots import plot_comparison


def load_run(folder: Path) -> tuple[str, dict]:
    probes_csv = folder / "probes.csv"
    summary = folder / "summary.json"
    if not probes_csv.is_file() or not summary.is_file():
        raise CompareError(f"{folder}: not a sloshsph output folder (no probes.csv / summary.json)")
    name = json.loads(summary.read_text()).get("case", folder.name)
    return name, read_probes_csv(probes_csv)


def compare(folders: list[Path], probe: str, out_png: Path, window: tuple[float, float] | None = None) -> dict:
    """Write the comparison figure and return {case: {peak, peak_time, reduction_percent}}.

    The peak is the maximum of the probe over ``window`` (default: the whole run); the
    reduction is ``100·(1 − peak/peak_reference)`` with the first folder as the reference.
    Runs are named by their case, and by case and folder when several runs of one case are
    compared.  In the JSON file an open window end (``--from`` without ``--to``) is ``null``.
    """
    loaded = [(Path(folder), *load_run(Path(folder))) for folder in folders]
    cases = [name for _, name, _ in loaded]
    runs = []
    for k, (folder, name, data) in enumerate(loaded):
        if probe not in data:
            raise CompareError(f"--probe: {folder} has no probe {probe!r} (has {', '.join(list(data)[1:])})")
        if cases.count(name) > 1:  # runs of one case (other settings): told apart by folder
            name = f"{name} ({folder})"
        if any(name == other for other, _ in runs):  # one folder given twice: by position
            name = f"{name} #{k + 1}"
        runs.append((name, data))
    result = {}
    reference = None
    for name, data in runs:
        t, p = data["time"], data[probe]
        keep = np.ones_like(t, bool) if window is None else (t >= window[0]) & (t <= window[1])
        k = int(np.argmax(np.where(keep, p, -np.inf)))
        peak = float(p[k])
        reference = peak if reference is None else reference
        result[name] = {"peak": peak, "peak_time": float(t[k]),
                        "reduction_percent": 100.0 * (1.0 - peak / reference) if reference else 0.0}
    plot_comparison(out_png, runs, probe, result)
    write_json(out_png.with_suffix(".json"), {"probe": probe, "window": window, "runs": result})
    return result
