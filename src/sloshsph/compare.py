"""Compare runs: one probe's history from several output folders on one figure, and the peak
reduction of each run relative to the first (the reference, e.g. the tank without baffle)."""

from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path

import numpy as np

from .config import PROBE_UNITS
from .errors import CompareError
from .io import read_probes_csv, write_json
from .plots import plot_comparison

QUANTITY = {"pressure": "pressure", "point_pressure": "pressure", "elevation": "elevation",
            "front": "front position"}


def load_run(folder: Path) -> tuple[str, dict]:
    """(case name, probe histories) of a run folder."""
    probes_csv = folder / "probes.csv"
    summary = folder / "summary.json"
    if not probes_csv.is_file() or not summary.is_file():
        raise CompareError(f"{folder}: not a sloshsph output folder (no probes.csv / summary.json)")
    name = json.loads(summary.read_text()).get("case", folder.name)
    return name, read_probes_csv(probes_csv)


def _config(folder: Path) -> dict:
    try:
        return tomllib.loads((folder / "config.toml").read_text(encoding="utf-8"))
    except (OSError, tomllib.TOMLDecodeError):
        return {}


def _loads_from(folder: Path) -> float:
    try:
        value = json.loads((folder / "summary.json").read_text()).get("loads_from")
    except (OSError, ValueError):
        return 0.0
    return float(value) if isinstance(value, (int, float)) else 0.0


def compare(folders: list[Path], probe: str, out_png: Path, window: tuple[float, float] | None = None) -> dict:
    """Write the comparison figure and return {case: {peak, peak_time, reduction_percent}}.

    The peak is the maximum of the probe over ``window`` (default: from the latest
    ``loads_from`` of the runs' summaries — the start-up's acoustic ringing is not a load — to
    the end); the reduction is ``100·(1 − peak/peak_reference)`` with the first folder as the
    reference.  The probe's type (pressure [Pa], elevation or front [m]), read from each run's
    config.toml, names the quantity and its unit.  Runs are named by their case, and by case
    and folder when several runs of one case are compared.  In the JSON file an open window
    end (``--from`` without ``--to``) is ``null``.
    """
    loaded = [(Path(folder), *load_run(Path(folder))) for folder in folders]
    configs = [_config(folder) for folder, _, _ in loaded]
    kinds = {p.get("type") for c in configs for p in c.get("probe", []) if p.get("name") == probe}
    kind = kinds.pop() if len(kinds) == 1 else "pressure"
    if window is None:
        window = (max(_loads_from(folder) for folder, _, _ in loaded), math.inf)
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
    baffles = {json.dumps(c.get("baffle", []), sort_keys=True) for c in configs}
    plot_comparison(out_png, runs, probe, result, quantity=QUANTITY.get(kind, kind), unit=PROBE_UNITS.get(kind, ""),
                    window=window, baffles_differ=len(baffles) > 1)
    write_json(out_png.with_suffix(".json"), {"probe": probe, "type": kind, "unit": PROBE_UNITS.get(kind, ""),
                                              "window": window, "runs": result})
    return result
