"""``report.html``: one self-contained file (plots embedded) with a run's summary, impacts,
forces and configuration, to attach to an email."""

from __future__ import annotations

import base64
import html
import json
import tomllib
from pathlib import Path

from .config import PROBE_UNITS, THREE_D_SHAPES
from .io import atomic_write_text

# the columns of impacts.csv with their units
IMPACT_UNITS = {"probe": "", "threshold": "Pa", "start": "s", "time": "s", "peak": "Pa", "rise_time": "s",
                "duration": "s", "impulse": "Pa·s"}


def _png(path: Path) -> str:
    return "data:image/png;base64," + base64.b64encode(path.read_bytes()).decode("ascii")


def _count(n, noun: str) -> str:
    """``n`` and ``noun``, plural unless ``n`` is 1: "1 thread", "2 threads"; "? threads" when unknown."""
    if n is None:
        return f"? {noun}s"
    return f"{n} {noun}{'' if n == 1 else 's'}"


def write_report(out: Path) -> Path:
    """``report.html``: summary, impacts, force maxima, figures and configuration of a run
    folder, in one file with the figures embedded (it can be attached to an email)."""
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    config = (out / "config.toml").read_text(encoding="utf-8") if (out / "config.toml").is_file() else ""
    try:
        options = tomllib.loads(config)
    except tomllib.TOMLDecodeError:
        options = {}
    units = {p.get("name"): PROBE_UNITS.get(p.get("type"), "") for p in options.get("probe", [])}
    force_unit = "N" if options.get("tank", {}).get("shape") in THREE_D_SHAPES else "N/m"
    for panel in options.get("panel", []):
        units.update({panel.get("name"): "Pa", f"{panel.get('name')}_force": force_unit})
    info = options.get("case", {})
    esc = html.escape
    rows = [("case", summary.get("case")), ("status", summary.get("status")),
            ("error", summary.get("error") or "—"),
            ("particles", f"{summary.get('particles_fluid')} fluid + {summary.get('particles_boundary')} wall"),
            ("simulated", f"{summary.get('simulated_seconds', 0):.4g} s in {summary.get('steps')} steps"),
            ("wall time", f"{summary.get('wall_seconds', 0):.1f} s (+ {summary.get('compile_seconds', 0):.1f} s compile/load)"),
            ("speed", f"{summary.get('particle_steps_per_second', 0):.3g} particle-steps/s on "
                      f"{_count(summary.get('threads'), 'thread')}"),
            ("boundary / kernel / integrator", f"{summary.get('boundary')} / {summary.get('kernel')} / {summary.get('integrator')}"),
            ("leaked / spilled / dropped particles",
             f"{summary.get('leaked_particles')} / {summary.get('spilled_particles')} / {summary.get('dropped_particles', 0)}"),
            ("version", f"sloshsph {summary.get('version')} — {summary.get('platform')}")]
    if summary.get("resumed_at"):
        rows.append(("resumed at", ", ".join(f"{t:.4g} s" for t in summary["resumed_at"])))
    if summary.get("loads_from") is not None:
        rows.append(("loads counted from", f"t = {summary['loads_from']:.4g} s (the start-up rings before)"))
    motion = [f"{label} {summary[key] * scale:.4g} {unit}" for key, label, scale, unit in
              (("max_abs_x", "|x|", 1e3, "mm"), ("max_abs_y", "|y|", 1e3, "mm"), ("max_abs_z", "|z|", 1e3, "mm"),
               ("max_abs_theta", "|θ|", 1.0, "°"), ("max_abs_roll", "|roll|", 1.0, "°"),
               ("max_abs_pitch", "|pitch|", 1.0, "°"), ("max_abs_yaw", "|yaw|", 1.0, "°"))
              if summary.get(key)]
    if motion:
        what = "structure's response" if options.get("motion", {}).get("type") == "structure" else "tank's motion"
        rows.append((f"the {what}, largest", ", ".join(motion)))
    if summary.get("damping_ratio") is not None:
        rows.append(("damping ratio (free decay)", f"{summary['damping_ratio']:.4g} (logarithmic decrement)"))
    table = "".join(f"<tr><th>{esc(str(k))}</th><td>{esc(str(v))}</td></tr>" for k, v in rows)
    maxima = "".join(f"<tr><td>{esc(name)}</td><td>{value:.5g} {esc(units.get(name, ''))}</td>"
                     f"<td>{summary['probe_max_time'][name]:.4g}</td></tr>"
                     for name, value in summary.get("probe_max", {}).items() if value is not None)
    forces = "".join(f"<tr><td>{esc(name)}</td><td>{value:.5g} {'N·m/m' if name.endswith('_mz') else 'N/m'}</td></tr>"
                     for name, value in summary.get("force_max", {}).items() if value is not None)
    impacts = ""
    if (out / "impacts.csv").is_file():
        lines = (out / "impacts.csv").read_text(encoding="utf-8").splitlines()
        body = sorted((line.split(",") for line in lines[1:]), key=lambda r: -float(r[4]))[:15]
        impacts = "".join("<tr>" + "".join(f"<td>{esc(c)}</td>" for c in r) + "</tr>" for r in body)
        head = "".join(f"<th>{esc(c)}{f' [{esc(IMPACT_UNITS[c])}]' if IMPACT_UNITS.get(c) else ''}</th>"
                       for c in lines[0].split(","))
        impacts = (f'<h2>Largest impacts</h2><div class="wrap"><table><tr>{head}</tr>{impacts}</table></div>'
                   if body else "")
    description = (f"<p>{esc(info.get('description', ''))}</p>" if info.get("description") else "") + \
        (f"<p>Reference: {esc(info.get('reference', ''))}</p>" if info.get("reference") else "")
    figures = "".join(f'<figure><img src="{_png(out / name)}" alt="{name}"><figcaption>{name}</figcaption></figure>'
                      for name in ("particles.png", "velocity.png", "probes.png", "motion.png") if (out / name).is_file())
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>sloshsph: {esc(str(summary.get('case')))}</title>
<style>
body {{ font-family: system-ui, sans-serif; max-width: 1100px; margin: 1.5em auto; padding: 0 1em; color: #222; }}
.wrap {{ max-width: 100%; overflow-x: auto; margin: 0.5em 0 1.5em; }}
table {{ border-collapse: collapse; }}
th, td {{ border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: left; font-size: 0.92em; }}
td {{ overflow-wrap: anywhere; }}
th {{ background: #f3f3f3; }}
img {{ max-width: 100%; height: auto; }}
figure {{ margin: 1em 0; }}
pre {{ background: #f7f7f7; padding: 1em; white-space: pre-wrap; overflow-wrap: anywhere; font-size: 0.85em; }}
</style></head><body>
<h1>{esc(str(summary.get('case')))}</h1>
{description}
<div class="wrap"><table>{table}</table></div>
<h2>Probe maxima</h2><div class="wrap"><table><tr><th>probe</th><th>max</th><th>at [s]</th></tr>{maxima}</table></div>
{f'<h2>Largest force on each body</h2><div class="wrap"><table><tr><th>component</th><th>max |value|</th></tr>{forces}</table></div>' if forces else ''}
{impacts}
<h2>Figures</h2>{figures}
<h2>Configuration (config.toml)</h2><pre>{esc(config)}</pre>
</body></html>
"""
    atomic_write_text(out / "report.html", page)
    return out / "report.html"
