"""Compare runs: probe histories from several output folders on one figure (one panel per
probe), and the change of each run's peak relative to the first (the reference, e.g. the tank
without baffle)."""

from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path

import numpy as np

from .config import PROBE_UNITS, did_you_mean
from .errors import CompareError
from .io import read_probes_csv, write_json
from .plots import plot_comparison_panels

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


def common_probes(runs: list[tuple[Path, str, dict]]) -> list[str]:
    """The probes every run has (``runs``: :func:`load_run`'s (folder, case, histories)), in
    the first run's column order: what ``sloshsph compare`` compares without ``--probe``."""
    columns = [list(data)[1:] for _, _, data in runs]
    return [name for name in columns[0] if all(name in other for other in columns[1:])]


def signed_percent(change: float) -> str:
    """A change in per cent with its sign and one decimal: "−30.7 %", "+5.2 %", "±0.0 %" (the
    table's "change" column: a lower peak is negative, not a positive "reduction")."""
    text = f"{change:+.1f}"
    return "±0.0 %" if text in ("+0.0", "-0.0") else text.replace("-", "−") + " %"


def compare(folders: list[Path], probe: str | list[str] | None, out_png: Path,
            window: tuple[float, float] | None = None) -> dict:
    """Write the comparison figure and its numbers (``out_png`` with ``.json``); return
    {case: {peak, peak_time, reduction_percent, change_percent}} for one probe (``probe`` a
    name), or {probe: that} for several (``probe`` a list, or None: every probe common to
    the runs, :func:`common_probes`), drawn as one panel per probe in one figure.

    The peak is the maximum of the probe over ``window`` (default: from the latest
    ``loads_from`` of the runs' summaries — the start-up's acoustic ringing is not a load — to
    the end); the change is ``100·(peak/peak_reference − 1)`` with the first folder as the
    reference, and ``reduction_percent`` its opposite (kept: the key is public).  The probe's
    type (pressure [Pa], elevation or front [m]), read from each run's config.toml, names the
    quantity and its unit.  Runs are named by their case, and by case and folder when several
    runs of one case are compared.  In the JSON file an open window end (``--from`` without
    ``--to``) is ``null``; one probe given by name keeps the one-probe layout ({probe, type,
    unit, window, runs}), several are {window, probes: {name: {type, unit, runs}}}.
    """
    loaded = [(Path(folder), *load_run(Path(folder))) for folder in folders]
    configs = [_config(folder) for folder, _, _ in loaded]
    if isinstance(probe, str):
        panel = _compare_one(loaded, configs, probe, window)
        _draw(out_png, [panel], window=panel["window"])
        write_json(out_png.with_suffix(".json"), {"probe": probe, **{k: panel[k] for k in ("type", "unit")},
                                                  "window": panel["window"], "runs": panel["runs"]})
        return panel["runs"]
    names = list(probe) if probe else common_probes(loaded)
    if not names:
        have = "; ".join(f"{folder}: {', '.join(list(data)[1:]) or 'none'}" for folder, _, data in loaded)
        raise CompareError(f"--probe: the runs have no probe in common ({have}); give --probe to name one")
    panels = [_compare_one(loaded, configs, name, window) for name in names]
    _draw(out_png, panels, window=panels[0]["window"])
    write_json(out_png.with_suffix(".json"), {
        "window": panels[0]["window"],
        "probes": {p["probe"]: {"type": p["type"], "unit": p["unit"], "runs": p["runs"]} for p in panels}})
    return {p["probe"]: p["runs"] for p in panels}


def _compare_one(loaded: list, configs: list[dict], probe: str, window) -> dict:
    """One probe's peaks in every run (``loaded``: :func:`load_run`'s, ``configs``: their
    config.toml): {probe, type, unit, window, runs, series, baffles_differ}."""
    kinds = {p.get("type") for c in configs for p in c.get("probe", []) if p.get("name") == probe}
    kind = kinds.pop() if len(kinds) == 1 else "pressure"
    if window is None:
        window = (max(_loads_from(folder) for folder, _, _ in loaded), math.inf)
    cases = [name for _, name, _ in loaded]
    runs = []
    for k, (folder, name, data) in enumerate(loaded):
        if probe not in data:
            have = list(data)[1:]
            raise CompareError(f"--probe: {folder} has no probe {probe!r}{did_you_mean(probe, have)} "
                               f"(has {', '.join(have)})")
        if cases.count(name) > 1:  # runs of one case (other settings): told apart by folder
            name = f"{name} ({folder})"
        if any(name == other for other, _ in runs):  # one folder given twice: by position
            name = f"{name} #{k + 1}"
        runs.append((name, data))
    result = {}
    reference = None
    for name, data in runs:
        t, p = data["time"], data[probe]
        keep = (t >= window[0]) & (t <= window[1])
        k = int(np.argmax(np.where(keep, p, -np.inf)))
        peak = float(p[k])
        reference = peak if reference is None else reference
        reduction = 100.0 * (1.0 - peak / reference) if reference else 0.0
        result[name] = {"peak": peak, "peak_time": float(t[k]), "reduction_percent": reduction,
                        "change_percent": 0.0 - reduction}  # 0.0 - 0.0 is 0.0, not -0.0
    baffles = {json.dumps(c.get("baffle", []), sort_keys=True) for c in configs}
    return {"probe": probe, "type": kind, "unit": PROBE_UNITS.get(kind, ""), "window": window, "runs": result,
            "series": runs, "baffles_differ": len(baffles) > 1}


def _draw(out_png: Path, panels: list[dict], window) -> None:
    """The figure: one panel per probe compared."""
    plot_comparison_panels(out_png, [(p["series"], p["probe"], p["runs"], QUANTITY.get(p["type"], p["type"]),
                                      p["unit"]) for p in panels],
                           window=window, baffles_differ=any(p["baffles_differ"] for p in panels))
