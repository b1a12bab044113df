"""The validation suite: every case against published data, one module per case.

``sloshsph validate [CASE ...] [--quick]`` runs each case at its validation resolution (or
a CI-sized one with ``--quick``), compares with its reference and writes, in the output
folder (default ``validation/``), one figure per case under ``figures/``, the numbers of each
case under ``results/<case>.json`` and ``RESULTS.md`` rebuilt from all of them.  The quick
suite's files carry the suffix ``-quick`` everywhere (``figures/<case>-quick.png``,
``results/<case>-quick.json``, ``RESULTS-quick.md``, all ignored by git): only a full run
writes the committed results and figures.  Every
comparison reports a number (an error norm, a peak ratio, a timing shift, a frequency error)
with the tolerance it is judged by; a quick run checks the machinery and loose bounds.
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Callable


@dataclass
class Check:
    """One compared number."""

    name: str
    value: float
    reference: float | None
    unit: str
    tolerance: str  # how the number is judged, in words ("|error| < 5 %")
    ok: bool | None  # None: reported, not judged

    def __post_init__(self):  # NumPy scalars → plain numbers (JSON, Markdown)
        self.value = float(self.value)
        self.reference = None if self.reference is None else float(self.reference)
        self.ok = None if self.ok is None else bool(self.ok)

    def row(self) -> str:
        ref = "—" if self.reference is None else f"{self.reference:.4g}"
        verdict = {True: "pass", False: "**fail**", None: "reported"}[self.ok]
        return f"| {self.name} | {self.value:.4g} | {ref} | {self.unit} | {self.tolerance} | {verdict} |"


@dataclass
class Outcome:
    """What one validation case found."""

    case: str
    title: str
    reference: str
    resolution: str
    checks: list[Check] = field(default_factory=list)
    figure: str | None = None
    wall_seconds: float = 0.0
    quick: bool = False
    notes: list[str] = field(default_factory=list)
    table: str | None = None  # an extra Markdown table (e.g. the boundary comparison)

    @property
    def passed(self) -> bool:
        return all(c.ok is not False for c in self.checks)


@dataclass
class Context:
    """Where a case writes: ``work`` for run folders, ``figures`` for its PNG."""

    quick: bool
    work: Path
    figures: Path
    progress: bool = False


def _registry() -> dict[str, Callable[[Context], Outcome]]:
    from . import boundaries, cavity, convergence, dam_break, orifice, schemes, sloshing, structures

    return {
        "dam-break-koshizuka": dam_break.koshizuka,
        "dam-break-lobovsky": dam_break.lobovsky,
        "dam-break-buchner": dam_break.buchner,
        "kleefsman-2005": dam_break.kleefsman,
        "quasi-2d": dam_break.quasi_2d,
        "cavity": cavity.cavity,
        "linear-sloshing": sloshing.linear_sloshing,
        "linear-sloshing-3d": sloshing.linear_sloshing_3d,
        "bouscasse-2013": sloshing.bouscasse,
        "akyildiz-2006-pitch": sloshing.akyildiz,
        "spheric-10": sloshing.spheric10,
        "bredmose-h10": sloshing.bredmose,
        "kishev-baffles": sloshing.kishev_baffles,
        "orifice-discharge": orifice.orifice_discharge,
        "spheric-9": structures.spheric9,
        "boundaries": boundaries.boundaries,
        "schemes": schemes.schemes,
        "convergence": convergence.convergence,
    }


def names() -> list[str]:
    return list(_registry())


def run_case(name: str, ctx: Context) -> Outcome:
    start = time.perf_counter()
    outcome = _registry()[name](ctx)
    outcome.wall_seconds = time.perf_counter() - start
    outcome.quick = ctx.quick
    return outcome


def save(outcome: Outcome, out: Path) -> None:
    folder = out / "results"
    folder.mkdir(parents=True, exist_ok=True)
    suffix = "-quick" if outcome.quick else ""
    (folder / f"{outcome.case}{suffix}.json").write_text(json.dumps(asdict(outcome), indent=2) + "\n")


def load_all(out: Path, quick: bool) -> list[Outcome]:
    outcomes = []
    for path in sorted((out / "results").glob("*.json")):
        if path.stem.endswith("-quick") != quick:
            continue
        data = json.loads(path.read_text())
        data["checks"] = [Check(**c) for c in data["checks"]]
        outcomes.append(Outcome(**data))
    order = {name: k for k, name in enumerate(names())}
    return sorted(outcomes, key=lambda o: order.get(o.case, 99))


def write_results(out: Path, quick: bool = False) -> Path:
    """Rebuild RESULTS.md (RESULTS-quick.md) from every saved case."""
    outcomes = load_all(out, quick)
    lines = ["# Validation results", "",
             "Written by `sloshsph validate" + (" --quick" if quick else "") + "` from "
             "`results/*.json`; each section names its reference, resolution and run time. "
             "Every number below was produced by that command on the project's 2-core machine.", ""]
    total = sum(o.wall_seconds for o in outcomes)
    lines += ["| case | checks passed | wall time [s] |", "|---|---|---|"]
    for o in outcomes:
        judged = [c for c in o.checks if c.ok is not None]
        lines.append(f"| [{o.case}](#{o.case}) | {sum(c.ok for c in judged)}/{len(judged)} | {o.wall_seconds:.0f} |")
    lines += [f"| total | | {total:.0f} |", ""]
    for o in outcomes:
        lines += [f"## {o.case}", "", f"**{o.title}**", "", f"Reference: {o.reference}", "",
                  f"Resolution: {o.resolution}; wall time {o.wall_seconds:.0f} s.", "",
                  "| quantity | simulated | reference | unit | judged by | verdict |",
                  "|---|---|---|---|---|---|"]
        lines += [c.row() for c in o.checks]
        lines.append("")
        if o.table:
            lines += [o.table, ""]
        for note in o.notes:
            lines.append(f"* {note}")
        if o.notes:
            lines.append("")
        if o.figure:
            lines += [f"![{o.case}]({o.figure})", ""]
    path = out / ("RESULTS-quick.md" if quick else "RESULTS.md")
    path.write_text("\n".join(lines) + "\n")
    return path
