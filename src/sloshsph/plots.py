"""PNG plots of a run: particle snapshots coloured by pressure, and the probe histories."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .analytic import natural_frequency  # noqa: E402
from .config import PROBE_UNITS as UNITS  # noqa: E402
from .frames import Kinematics, transform  # noqa: E402
from .io import read_probes_csv, read_snapshots  # noqa: E402
from .probes import impacts  # noqa: E402
from .reference import probe_references  # noqa: E402
from .setup import solids  # noqa: E402


def pressure_scale(case) -> tuple[float, float]:
    """Colour scale [Pa]: 0 … 1.5·ρ0·g·H (H the highest fill); ±ρ0·U² without gravity."""
    d = case.derived
    top = case.fluid.density * d.g * d.max_fluid_height
    if top <= 0.0:
        u = max(abs(case.tank.lid_velocity), d.sound_speed / 10.0)
        top = case.fluid.density * u * u
        return -top, top
    return 0.0, 1.5 * top


def speed_scale(case) -> float:
    """Colour scale of speed [m/s]: 0 … sqrt(2·g·H) (the free-fall speed from the highest
    fill), the lid speed without gravity."""
    d = case.derived
    if d.g > 0:
        return math.sqrt(2.0 * d.g * d.max_fluid_height)
    return max(abs(case.tank.lid_velocity), 1e-6)


def colour_scale(case, field: str) -> tuple[float, float, str, str]:
    """(vmin, vmax, colour map, label) of the snapshot figures' ``field``: pressure
    (:func:`pressure_scale`) or speed |v| (0 … :func:`speed_scale`)."""
    if field == "speed":
        return 0.0, speed_scale(case), "viridis", "speed |v| [m/s]"
    vmin, vmax = pressure_scale(case)
    return vmin, vmax, "jet", "pressure [Pa]"


def plot_snapshots(path: Path, snapshots: list[dict], case, outline: np.ndarray, count: int = 4,
                   field: str = "pressure") -> None:
    """Up to ``count`` snapshots, evenly spread in time, fluid coloured by pressure (scale
    :func:`pressure_scale`) or by speed |v| (``field="speed"``, scale 0 … sqrt(2gH),
    :func:`sloshsph.export.speed_scale`)."""
    if not snapshots:
        return
    picks = np.unique(np.linspace(0, len(snapshots) - 1, min(count, len(snapshots))).round().astype(int))
    vmin, vmax, cmap, label = colour_scale(case, field)
    lo, hi = outline.min(axis=0), outline.max(axis=0)
    width, height = hi - lo
    aspect = width / height
    ncol = len(picks) if aspect < 1.6 else min(2, len(picks))
    nrow = int(np.ceil(len(picks) / ncol))
    panel_w = 3.6 * max(min(aspect, 3.0), 0.6)
    fig, axes = plt.subplots(nrow, ncol, figsize=(panel_w * ncol + 1.4, 3.4 * nrow),
                             squeeze=False, constrained_layout=True)
    size = float(np.clip(2.0e4 * case.particles.dx ** 2 / (width * height) * panel_w, 0.3, 30.0))
    for ax in axes.ravel()[len(picks):]:
        ax.set_visible(False)
    for ax, k in zip(axes.ravel(), picks):
        snap = snapshots[k]
        fluid = snap["kind"] == 0
        walls = ~fluid
        ax.scatter(snap["x"][walls, 0], snap["x"][walls, 1], s=size * 0.6, c="0.45", linewidths=0)
        values = np.hypot(snap["v"][fluid, 0], snap["v"][fluid, 1]) if field == "speed" else snap["p"][fluid]
        sc = ax.scatter(snap["x"][fluid, 0], snap["x"][fluid, 1], s=size, c=values,
                        cmap=cmap, vmin=vmin, vmax=vmax, linewidths=0)
        closed = np.vstack([outline, outline[:1]])
        if "tank_offset" in snap:
            kin = Kinematics.of_snapshot(snap)
            closed = transform(closed, kin, np.asarray(snap["pivot"]))
        ax.plot(closed[:, 0], closed[:, 1], color="k", lw=0.6)
        ax.set_aspect("equal")
        ax.set_title(f"t = {snap['time']:.3f} s", fontsize=10)
        ax.set_xlabel("x [m]")
    for row in axes:
        row[0].set_ylabel("y [m]")
    fig.colorbar(sc, ax=axes.ravel().tolist(), label=label, shrink=0.9)
    fig.suptitle(f"{case.case.name}: particles coloured by {label.split(' [')[0]} ({case.sph.boundary} walls)",
                 fontsize=11)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def plot_snapshots_3d(path: Path, snapshots: list[dict], case, outline=None, count: int = 3,
                      field: str = "pressure") -> None:
    """The 3D :func:`plot_snapshots`: up to ``count`` snapshots as the mid-plane slice (the
    fluid particles within one spacing of the tank's y = B/2 plane, seen along y, with the
    tank's x–z section where the tank is), and a 3D view of the last snapshot's fluid (at most
    20 000 particles drawn, evenly picked)."""
    if not snapshots:
        return
    picks = np.unique(np.linspace(0, len(snapshots) - 1, min(count, len(snapshots))).round().astype(int))
    vmin, vmax, cmap, label = colour_scale(case, field)
    tank = case.derived.tank
    length, breadth, height = tank.upper - tank.lower
    dx = case.particles.dx
    section = tank.slice_outline(float(tank.lower[1]) + 0.5 * breadth)
    panels = len(picks) + 1
    aspect = length / height
    ncol = panels if aspect < 1.6 else 2  # wide tanks: two panels a row
    nrow = int(np.ceil(panels / ncol))
    panel_w = 3.4 * max(min(aspect, 2.5), 0.7)
    fig = plt.figure(figsize=(panel_w * ncol + 1.4, 3.6 * nrow if ncol == panels else (panel_w / aspect + 1.2) * nrow),
                     constrained_layout=True)
    size = float(np.clip(8.0e3 * dx ** 2 / (length * height) * panel_w, 0.5, 30.0))

    def values_of(snap, mask):
        return np.linalg.norm(snap["v"][mask], axis=1) if field == "speed" else snap["p"][mask]

    sc = None
    for n, k in enumerate(picks):
        snap = snapshots[k]
        ax = fig.add_subplot(nrow, ncol, n + 1)
        closed = section
        kin = None
        if "tank_offset" in snap:
            kin = Kinematics.of_snapshot(snap)
            closed = transform(section, kin, np.asarray(snap["pivot"]))
        mid = float(np.asarray(closed[:-1, 1]).mean())
        fluid = (snap["kind"] == 0) & (np.abs(snap["x"][:, 1] - mid) < dx)
        sc = ax.scatter(snap["x"][fluid, 0], snap["x"][fluid, 2], s=size, c=values_of(snap, fluid), cmap=cmap,
                        vmin=vmin, vmax=vmax, linewidths=0)
        ax.plot(closed[:, 0], closed[:, 2], color="k", lw=0.6)
        for _, solid in solids(case):  # the baffles' and obstacles' sections in the slice
            cut = solid.section(0.5 * breadth)
            if cut is not None:
                outline = np.column_stack([cut[:, 0], np.full(len(cut), 0.5 * breadth), cut[:, 1]])
                outline = np.vstack([outline, outline[:1]])
                if kin is not None:
                    outline = transform(outline, kin, np.asarray(snap["pivot"]))
                ax.fill(outline[:, 0], outline[:, 2], color="0.6", lw=0.6, ec="k")
        ax.set_aspect("equal")
        ax.set_title(f"t = {snap['time']:.3f} s, slice y = {mid:.3g} m", fontsize=9)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("z [m]")
    snap = snapshots[picks[-1]]
    ax = fig.add_subplot(nrow, ncol, panels, projection="3d")
    fluid = np.nonzero(snap["kind"] == 0)[0]
    fluid = fluid[::max(1, len(fluid) // 20000)]
    ax.scatter(snap["x"][fluid, 0], snap["x"][fluid, 1], snap["x"][fluid, 2], s=1.0, c=values_of(snap, fluid),
               cmap=cmap, vmin=vmin, vmax=vmax, linewidths=0)
    ax.set_box_aspect((length, breadth, height))
    ax.set_xlim(tank.lower[0], tank.upper[0])  # the whole tank, not only where the fluid is
    ax.set_ylim(tank.lower[1], tank.upper[1])
    ax.set_zlim(tank.lower[2], tank.upper[2])
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")
    ax.set_title(f"t = {snap['time']:.3f} s (3D view)", fontsize=9)
    if sc is not None:
        fig.colorbar(sc, ax=fig.axes, label=label, shrink=0.8)
    fig.suptitle(f"{case.case.name}: fluid coloured by {label.split(' [')[0]} ({case.sph.boundary} walls)",
                 fontsize=11)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_probes(path: Path, probes: dict[str, np.ndarray], case, references: dict | None = None,
                impacts: dict | None = None) -> None:
    """One panel per probe type; ``references`` maps probe name → (t, value, label);
    ``impacts`` maps a pressure probe → its impact events (peaks marked ▼ with their value)."""
    kinds = {}
    for probe in case.probe:
        kinds.setdefault(probe.type, []).append(probe.name)
    if not kinds:
        return
    fig, axes = plt.subplots(len(kinds), 1, figsize=(8, 2.8 * len(kinds)), squeeze=False,
                             constrained_layout=True)
    t = probes["time"]
    for ax, (kind, names) in zip(axes[:, 0], kinds.items()):
        top = []
        for name in names:
            (line,) = ax.plot(t, probes[name], lw=0.9, label=name)
            top.append(1.3 * np.percentile(probes[name], 99.9) if len(t) else 0.0)
            events = (impacts or {}).get(name, [])
            big = sorted(events, key=lambda ev: -ev["peak"])[:6]
            for ev in big:
                ax.annotate(f"{ev['peak']:.0f}", (ev["time"], min(ev["peak"], max(top))),
                            xytext=(0, 3), textcoords="offset points", ha="center", fontsize=7,
                            color=line.get_color())
                ax.plot(ev["time"], min(ev["peak"], max(top)), "v", ms=5, color=line.get_color())
            if references and name in references:
                rt, rv, label = references[name]
                ax.plot(rt, rv, "--", lw=1.6, color=line.get_color(), alpha=0.8, label=label)
                top.append(1.5 * np.max(rv))
        if kind == "pressure" and top and max(top) > 0:
            # isolated acoustic spikes would flatten everything else: clip, and say so
            ax.set_ylim(top=max(top))
            ax.text(0.01, 0.97, "y-axis clipped at 1.3× the 99.9th percentile; ▼ impact peaks (Pa)",
                    transform=ax.transAxes, fontsize=7, va="top", color="0.4")
        ax.set_ylabel(f"{kind} [{UNITS[kind]}]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    axes[-1, 0].set_xlabel("time [s]")
    fig.suptitle(f"{case.case.name}: probe histories", fontsize=11)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def _signed_percent(change: float) -> str:
    """A change in per cent with its sign: "−74 %" (lower), "+12 %" (higher), "±0 %"."""
    text = f"{change:+.0f}"
    return "±0 %" if text in ("+0", "-0") else text.replace("-", "−") + " %"


def plot_comparison(path: Path, runs: list, probe: str, peaks: dict, quantity: str = "pressure", unit: str = "Pa",
                    window: tuple[float, float] | None = None, baffles_differ: bool = False) -> None:
    """One probe's history for several runs on the same axes, the peaks (▼, over ``window``,
    whose outside is shaded) and their changes against the first run in the legend."""
    plot_comparison_panels(path, [(runs, probe, peaks, quantity, unit)], window, baffles_differ)


def plot_comparison_panels(path: Path, panels: list, window: tuple[float, float] | None = None,
                           baffles_differ: bool = False) -> None:
    """:func:`plot_comparison` for several probes: one panel per (runs, probe, peaks,
    quantity, unit), stacked over a shared time axis in one figure (``sloshsph compare``
    without ``--probe``: every probe the runs share)."""
    fig, axes = plt.subplots(len(panels), 1, figsize=(9, 4.2 if len(panels) == 1 else 1.2 + 3.0 * len(panels)),
                             constrained_layout=True, sharex=True, squeeze=False)
    for ax, (runs, probe, peaks, quantity, unit) in zip(axes[:, 0], panels):
        _comparison_panel(ax, runs, probe, peaks, quantity, unit, window)
        if len(panels) > 1:
            ax.set_title(f"{quantity} at {probe}", fontsize=10)
    axes[-1, 0].set_xlabel("time [s]")
    nruns = len(panels[0][0])
    if len(panels) == 1:
        title = f"{panels[0][3]} at {panels[0][1]}, {nruns} runs"
    else:
        title = f"{len(panels)} probes, {nruns} runs"
    if baffles_differ:
        title += ": effect of the baffle"
    if len(panels) == 1:
        axes[0, 0].set_title(title, fontsize=11)
    else:
        fig.suptitle(title, fontsize=11)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def _comparison_panel(ax, runs: list, probe: str, peaks: dict, quantity: str, unit: str, window) -> None:
    """One probe's panel of a comparison: each run's history, its peak (▼) and its change
    against the first run in the legend, the outside of the peak window shaded."""
    top = []
    digits = 0 if unit == "Pa" else 3
    for k, (name, data) in enumerate(runs):
        info = peaks[name]
        label = f"{name}: peak {info['peak']:.{digits}f} {unit}"
        if k:
            label += f" ({_signed_percent(-info['reduction_percent'])} vs first)"
        ax.plot(data["time"], data[probe], lw=0.9, label=label)
        ax.plot(info["peak_time"], info["peak"], "v", color=ax.lines[-1].get_color(), ms=6)
        top.append(np.percentile(data[probe], 99.7))
    ax.set_ylim(top=max(max(top), max(p["peak"] for p in peaks.values()) * 1.05))
    if window is not None:
        t_all = np.concatenate([np.asarray(data["time"]) for _, data in runs])
        t0, t1 = float(t_all.min()), float(t_all.max())
        start, end = window[0], min(window[1], t1)
        if start > t0:
            ax.axvspan(t0, start, color="0.5", alpha=0.12, lw=0, label="outside the peak window")
        if end < t1:
            ax.axvspan(end, t1, color="0.5", alpha=0.12, lw=0)
        ax.set_xlim(t0, t1)
    ax.set_ylabel(f"{quantity} at {probe} [{unit}]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)


# --------------------------------------------------------------------------------------------
# parameter studies (sloshsph sweep)
STUDY_UNITS = {"peak": "Pa", "impulse": "Pa·s", "max_elevation": "m", "max_rise": "m", "max_force": "N/m",
               "wall_seconds": "s", "leaked_particles": "", "spilled_particles": "", "steps": "",
               "particles": "", "max_sway": "m", "max_heave": "m", "max_roll": "deg", "damping_ratio": "-"}


def _metric_label(column: str) -> str:
    unit = STUDY_UNITS.get(column.split(".", 1)[0], "")
    return f"{column} [{unit}]" if unit else column


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def plot_study(out: Path, study, rows: dict) -> list[Path]:
    """``study.png``: metric vs parameter (one varied dimension, numeric), a heat map per
    metric (two numeric grid keys; with a fill depth and ``motion.period`` the linear natural
    period T1(h) is drawn on it), one curve per value of the other key against the numeric one
    (two grid keys, one numeric: a frequency-response picture), or a bar chart with reductions in percent against the first run
    (variants that are not numbers, e.g. baffles).  Failed runs are left out."""
    done = [run for run in study.runs if rows.get(run.name, {}).get("status") == "completed"]
    metrics = [m for m in study.metrics if m not in ("steps", "particles")]
    if not done or not metrics:
        return []
    values = {run.name: rows[run.name]["metrics"] for run in done}
    path = out / "study.png"
    numeric = [k for k in study.keys if all(_is_number(run.params[k]) for run in study.runs)]
    if len(study.grid) == 2 and not study.zipped and len(numeric) == 2:
        _heat_maps(path, study, done, values, metrics)
    elif len(study.grid) == 2 and not study.zipped and len(numeric) == 1:
        _curves(path, study, done, values, metrics, numeric[0])
    elif (len(study.grid) + (1 if study.zipped else 0)) == 1 and numeric:
        _lines(path, study, done, values, metrics, numeric[0])
    elif len(study.grid) + (1 if study.zipped else 0) == 1:
        _bars(path, study, done, values, metrics)
    else:
        return []
    return [path]


def _panels(count: int, width: float = 4.2, height: float = 3.2):
    ncol = min(3, count)
    nrow = int(np.ceil(count / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(width * ncol, height * nrow), squeeze=False)
    for ax in axes.flat[count:]:
        ax.set_visible(False)
    return fig, list(axes.flat[:count])


def _lines(path, study, done, values, metrics, key) -> None:
    fig, axes = _panels(len(metrics))
    xs = np.array([run.params[key] for run in done], float)
    order = np.argsort(xs, kind="stable")
    for ax, metric in zip(axes, metrics):
        ys = np.array([values[run.name].get(metric, np.nan) for run in done], float)
        ax.plot(xs[order], ys[order], "o-", color="tab:blue")
        ax.set_xlabel(key)
        ax.set_ylabel(_metric_label(metric))
        ax.grid(alpha=0.3)
    fig.suptitle(f"{study.name}: {len(done)} runs of {study.base}")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _curves(path, study, done, values, metrics, key) -> None:
    """Each metric against the numeric grid key, one curve per value of the other key (an empty
    ``fill`` is the tank without liquid: drawn dashed, black, as the reference)."""
    other = next(k for k in study.grid if k != key)
    fig, axes = _panels(len(metrics), width=4.6, height=3.4)
    for ax, metric in zip(axes, metrics):
        for index, level in enumerate(study.grid[other]):
            mine = [run for run in done if run.params[other] == level]
            if not mine:
                continue
            xs = np.array([run.params[key] for run in mine], float)
            ys = np.array([values[run.name].get(metric, np.nan) for run in mine], float)
            order = np.argsort(xs, kind="stable")
            empty = other == "fill" and level == []
            ax.plot(xs[order], ys[order], "--" if empty else "o-", color="k" if empty else f"C{index}",
                    label="no liquid" if empty else short_label(level), ms=3.5, lw=1.1)
        ax.set_xlabel(key)
        ax.set_ylabel(_metric_label(metric))
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, title=other, title_fontsize=7)
    fig.suptitle(f"{study.name}: {len(done)} runs of {study.base}")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def short_label(value) -> str:
    """A parameter value as a reader names it: numbers and text as they are, an empty list
    "none", a baffle by its shape and height ("vertical 0.1 m"), a list of them joined by "+",
    another table as key=value pairs."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return f"{value:g}"
    if isinstance(value, str):
        return value
    if isinstance(value, dict):
        if "shape" in value:
            height = value.get("height")
            return f"{value['shape']} {height:g} m" if isinstance(height, (int, float)) and height else str(value["shape"])
        return ", ".join(f"{k}={short_label(v)}" for k, v in value.items())
    if isinstance(value, (list, tuple)):
        if not value:
            return "none"
        if all(isinstance(v, dict) for v in value):
            return " + ".join(short_label(v) for v in value)
        return "[" + ", ".join(short_label(v) for v in value) + "]"
    return str(value)


def _bars(path, study, done, values, metrics) -> None:
    """One bar per run, named by its varied value; above each after the first its change
    100·(v/v_first − 1) %."""
    text_keys = [k for k in study.keys if all(isinstance(run.params[k], str) for run in study.runs)]

    def label(run):
        if text_keys:
            return str(run.params[text_keys[0]])
        return "; ".join(short_label(run.params[k]) for k in study.keys)

    names = [label(run) for run in done]
    fig, axes = _panels(len(metrics), width=max(4.2, 0.9 * len(done) + 1.5), height=3.6)
    for ax, metric in zip(axes, metrics):
        ys = np.array([values[run.name].get(metric, np.nan) for run in done], float)
        bars = ax.bar(range(len(done)), np.nan_to_num(ys), color="tab:blue")
        bars[0].set_color("tab:gray")
        ref = ys[0]
        top = np.nanmax(ys) if np.any(np.isfinite(ys)) else 1.0
        for k in range(1, len(done)):
            if np.isfinite(ys[k]) and np.isfinite(ref) and ref != 0:
                ax.text(k, ys[k] + 0.02 * top, f"{100 * (ys[k] / ref - 1):+.0f} %", ha="center",
                        va="bottom", fontsize=8)
        ax.set_xticks(range(len(done)), names, rotation=20, ha="right", fontsize=8)
        ax.set_ylabel(_metric_label(metric))
        ax.set_ylim(0, 1.15 * top if top > 0 else 1)
        ax.grid(axis="y", alpha=0.3)
    fig.suptitle(f"{study.name}: change against {names[0]!r} (grey)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _heat_maps(path, study, done, values, metrics) -> None:
    kx, ky = list(study.grid)
    # the period on the horizontal axis when one is there (the resonance map's convention)
    if "period" in ky and "period" not in kx:
        kx, ky = ky, kx
    xs, ys = sorted(set(study.grid[kx])), sorted(set(study.grid[ky]))
    fig, axes = _panels(len(metrics), width=4.6, height=3.8)
    depth_key = next((k for k in (kx, ky) if k.startswith("fill.") and k.endswith(".depth")), None)
    period_key = next((k for k in (kx, ky) if k == "motion.period"), None)
    for ax, metric in zip(axes, metrics):
        grid = np.full((len(ys), len(xs)), np.nan)
        for run in done:
            grid[ys.index(run.params[ky]), xs.index(run.params[kx])] = values[run.name].get(metric, np.nan)
        image = ax.imshow(grid, origin="lower", aspect="auto", cmap="viridis",
                          extent=(-0.5, len(xs) - 0.5, -0.5, len(ys) - 0.5))
        fig.colorbar(image, ax=ax, label=_metric_label(metric))
        ax.set_xticks(range(len(xs)), [f"{v:g}" for v in xs], fontsize=8)
        ax.set_yticks(range(len(ys)), [f"{v:g}" for v in ys], fontsize=8)
        ax.set_xlabel(kx)
        ax.set_ylabel(ky)
        if depth_key and period_key and len(xs) > 1 and len(ys) > 1:
            # linear first-mode period T1 = 2π/ω1, ω1² = g·k1·tanh(k1·h), k1 = π/L
            # (Faltinsen & Timokha 2009), drawn in the axes' index coordinates
            width = float(study.cases[0].tank.width)
            depths = np.linspace(min(study.grid[depth_key]), max(study.grid[depth_key]), 100)
            periods = np.array([2 * np.pi / natural_frequency(width, d) for d in depths])
            dvals, pvals = (ys, xs) if depth_key == ky else (xs, ys)
            di = np.interp(depths, dvals, np.arange(len(dvals)))
            pi = np.interp(periods, pvals, np.arange(len(pvals)), left=np.nan, right=np.nan)
            cx, cy = (pi, di) if depth_key == ky else (di, pi)
            ax.plot(cx, cy, "w--", lw=1.5, label="linear $T_1(h)$")
            ax.legend(loc="upper right", fontsize=7, framealpha=0.5)
    fig.suptitle(f"{study.name}: {len(done)} runs of {study.base}")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


# --------------------------------------------------------------------------------------------
# a run's figures
MOTION_PANELS = (("x", "sway x [mm]", 1e3), ("y", "heave y [mm]", 1e3), ("theta", "roll θ [deg]", 1.0))
MOTION_PANELS_3D = (("x", "surge x [mm]", 1e3), ("y", "sway y [mm]", 1e3), ("z", "heave z [mm]", 1e3),
                    ("roll", "roll [deg]", 1.0), ("pitch", "pitch [deg]", 1.0), ("yaw", "yaw [deg]", 1.0))


def plot_motion(path: Path, motion: dict[str, np.ndarray], case) -> bool:
    """motion.png: the tank's displacement and roll against time, one panel per component
    that moves (for a structure the liquid moves, its solved response); False (nothing
    written) when the tank does not move."""
    t = motion.get("time", np.zeros(0))
    panels = [(k, label, scale) for k, label, scale in (MOTION_PANELS if "theta" in motion else MOTION_PANELS_3D)
              if k in motion and len(t) and np.any(motion[k] != 0.0)]
    if not panels:
        return False
    fig, axes = plt.subplots(len(panels), 1, figsize=(8, 2.4 * len(panels)), squeeze=False, sharex=True,
                             constrained_layout=True)
    for ax, (key, label, scale) in zip(axes[:, 0], panels):
        ax.plot(t, scale * motion[key], lw=0.9, color="C3")
        ax.axhline(0.0, color="0.5", lw=0.5)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time [s]")
    if case.motion.type != "structure":
        what = "the tank's prescribed motion"
    else:
        what = "the structure's response (" + ("solved with the liquid)" if case.fill else "empty tank)")
    fig.suptitle(f"{case.case.name}: {what}", fontsize=11)
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return True


def write_run_plots(out: Path, case, probe_data: dict, events: dict | None = None,
                    motion: dict | None = None) -> list[Path]:
    """particles.png (by pressure), velocity.png (by speed), probes.png (histories, impacts
    marked, reference data where the case has them), motion.png (the tank's motion, when it
    moves); the paths written."""
    written = []
    if (out / "snapshots.h5").exists():
        snapshots = read_snapshots(out / "snapshots.h5")
        draw = plot_snapshots if case.derived.dim == 2 else plot_snapshots_3d
        outline = case.derived.tank.vertices if case.derived.dim == 2 else None
        draw(out / "particles.png", snapshots, case, outline)
        draw(out / "velocity.png", snapshots, case, outline, field="speed")
        written += [out / "particles.png", out / "velocity.png"]
    if case.probe:
        plot_probes(out / "probes.png", probe_data, case, probe_references(case), events)
        written.append(out / "probes.png")
    if motion is not None and plot_motion(out / "motion.png", motion, case):
        written.append(out / "motion.png")
    return written


def redraw(out: Path, case) -> list[Path]:
    """The figures of a run folder from its files (``sloshsph plot``)."""
    probe_data = read_probes_csv(out / "probes.csv") if (out / "probes.csv").is_file() else {"time": np.zeros(0)}
    threshold = case.derived.impact_threshold
    events = {p.name: impacts(probe_data["time"], probe_data[p.name], threshold, case.output.impact_separation)
              for p in case.probe if p.type == "pressure" and p.name in probe_data}
    motion = read_probes_csv(out / "motion.csv") if (out / "motion.csv").is_file() else None
    return write_run_plots(out, case, probe_data, events, motion)
