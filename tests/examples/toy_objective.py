"""Cheap analytic stand-ins for a run, for ``sloshsph optimize``'s ``runner`` hook (the design
file's ``runner = "tests.examples.toy_objective:quadratic"``): each is called with a trial's
merged case dict and its folder, and returns its metrics, in microseconds.

The parameters are two keys of Kishev's tank, ``motion.period`` T and ``fill.0.depth`` h, scaled
to the unit square of their search ranges (T 0.8 … 1.8 s, h 0.05 … 0.2 m):

* ``f`` = ((T − 1.2)/1.0)² + ((h − 0.1)/0.15)² — one quadratic bowl, minimum 0 at (1.2 s, 0.1 m);
* ``g`` = ((T − 1.6)/1.0)² + ((h − 0.1)/0.15)² — the same bowl around T = 1.6 s; (f, g) have the
  Pareto set T ∈ [1.2, 1.6], h = 0.1 m;
* ``h`` = T + 10 h (for constraints).
"""

from __future__ import annotations

import json
import time
from pathlib import Path

OPTIMUM = {"motion.period": 1.2, "fill.0.depth": 0.1}
SPAN = {"motion.period": 1.0, "fill.0.depth": 0.15}
BLOW_UP_DEPTH = 0.17   # quadratic_with_blowups raises above this depth


def _point(case: dict) -> tuple[float, float]:
    return float(case["motion"]["period"]), float(case["fill"][0]["depth"])


def _bowl(period: float, depth: float, centre: float) -> float:
    return ((period - centre) / SPAN["motion.period"]) ** 2 + ((depth - OPTIMUM["fill.0.depth"]) / SPAN["fill.0.depth"]) ** 2


def quadratic(case: dict, folder: Path) -> dict:
    """The metrics f, g, h of the module docstring; writes ``toy.json`` into the trial's folder."""
    period, depth = _point(case)
    metrics = {"f": _bowl(period, depth, OPTIMUM["motion.period"]), "g": _bowl(period, depth, 1.6),
               "h": period + 10.0 * depth}
    Path(folder).mkdir(parents=True, exist_ok=True)
    (Path(folder) / "toy.json").write_text(json.dumps({"period": period, "depth": depth, **metrics}))
    return metrics


def quadratic_with_blowups(case: dict, folder: Path) -> dict:
    """:func:`quadratic`, but a run deeper than 0.17 m "blows up" (raises, as a failed run)."""
    period, depth = _point(case)
    if depth > BLOW_UP_DEPTH:
        raise FloatingPointError(f"toy blow-up: fill depth {depth:.3f} m > {BLOW_UP_DEPTH} m")
    return quadratic(case, folder)


def slow_quadratic(case: dict, folder: Path) -> dict:
    """:func:`quadratic` after 0.4 s, so that an interrupt can arrive while trials are in flight."""
    time.sleep(0.4)
    return quadratic(case, folder)
