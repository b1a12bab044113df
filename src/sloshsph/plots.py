"""PNG plots of a run: particle snapshots coloured by pressure, and the probe histories."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .analytic import natural_frequency  # noqa: E402
from .config import PRESSURE_PROBES, PROBE_UNITS as UNITS  # noqa: E402
from .config import unit_of  # noqa: E402
from .panels import panel_specs, pressure_columns  # noqa: E402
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


SPEED_PERCENTILE = 99.0  # the speed scale's top: this percentile of the fluid speeds
SPEED_FLOOR = 0.01       # … but at least this fraction of the reference speed sqrt(2·g·H)
SPEED_SAMPLE = 200_000   # at most this many particles of each snapshot enter the percentile


def reference_speed(case) -> float:
    """sqrt(2·g·H) [m/s], the free-fall speed from the highest fill; the lid speed without
    gravity."""
    d = case.derived
    if d.g > 0:
        return math.sqrt(2.0 * d.g * d.max_fluid_height)
    return max(abs(case.tank.lid_velocity), 1e-6)


def fluid_speeds(snapshots: list[dict], most: int = SPEED_SAMPLE) -> np.ndarray:
    """The fluid particles' speeds |v| [m/s] of all ``snapshots`` together (at most ``most``
    of each, evenly picked, so that a long 3D run's scale stays cheap)."""
    parts = []
    for snap in snapshots:
        fluid = np.flatnonzero(snap["kind"] == 0)
        fluid = fluid[::max(1, len(fluid) // most)]
        parts.append(np.linalg.norm(np.asarray(snap["v"], float)[fluid], axis=1))
    return np.concatenate(parts) if parts else np.zeros(0)


def speed_scale(case, snapshots: list[dict] | None = None) -> float:
    """Top of the speed colour scale [m/s].  With ``snapshots``: the 99th percentile of their
    fluid speeds, so that a gentle roll spans the colours and a few fast spray particles do not
    wash the rest out, but at least 1 % of :func:`reference_speed` (a still tank's noise then
    shows dark, never a 0–0 scale).  Without: :func:`reference_speed` itself."""
    top = reference_speed(case)
    speeds = fluid_speeds(snapshots) if snapshots else np.zeros(0)
    if not len(speeds):
        return top
    return max(float(np.percentile(speeds, SPEED_PERCENTILE)), SPEED_FLOOR * top)


def colour_scale(case, field: str, snapshots: list[dict] | None = None) -> tuple[float, float, str, str]:
    """(vmin, vmax, colour map, label) of the snapshot figures' ``field``: pressure
    (:func:`pressure_scale`) or speed |v| (0 … :func:`speed_scale` of ``snapshots``: the run's
    robust scale when they are given; particles.png, velocity.png and ``sloshsph animate`` all
    pass every snapshot of the run, so their colours mean the same)."""
    if field == "speed":
        return 0.0, speed_scale(case, snapshots), "viridis", "speed |v| [m/s]"
    vmin, vmax = pressure_scale(case)
    return vmin, vmax, "jet", "pressure [Pa]"


def panel_grid(count: int, aspect: float, target: float = 4.0 / 3.0) -> tuple[int, int]:
    """(rows, columns) of ``count`` panels, each ``aspect`` wide per unit of height, whose
    whole is nearest ``target`` (4:3) in shape: a row of four squat panels is a strip no one
    can read, four wide ones are 2 × 2, tall ones one row.  A grid with empty cells costs a
    little, so that 3 panels are not put 2 × 2 unless that is much better."""
    best, shape = math.inf, (1, max(count, 1))
    for ncol in range(1, count + 1):
        nrow = math.ceil(count / ncol)
        if (nrow - 1) * ncol >= count:
            continue  # a whole row empty: a narrower grid holds it
        score = abs(math.log(ncol * aspect / nrow / target)) + 0.15 * (nrow * ncol - count)
        if score < best - 1e-12:
            best, shape = score, (nrow, ncol)
    return shape


def probe_marks(case) -> tuple[list[tuple[str, np.ndarray]], list[tuple[str, np.ndarray]]]:
    """Where the probes are, tank frame: the pressure transducers as (name, point (dim,)), the
    elevation gauges as (name, their vertical from the tank's floor to its top, (2, dim));
    ``front`` probes have no place and are left out."""
    dim = case.derived.dim
    tank = case.derived.tank
    low, high = float(tank.lower[-1]), float(tank.upper[-1])
    transducers, gauges = [], []
    for probe in case.probe:
        if probe.type in PRESSURE_PROBES:
            transducers.append((probe.name, np.asarray(probe.position, float)[:dim]))
        elif probe.type == "elevation":
            plan = [float(probe.x)] + ([float(probe.y or 0.0)] if dim == 3 else [])
            gauges.append((probe.name, np.array([[*plan, low], [*plan, high]])))
    return transducers, gauges


def _in_lab(points: np.ndarray, snap: dict) -> np.ndarray:
    """Tank-frame points where the tank is at ``snap`` (its pose attributes), as the particles."""
    if "tank_offset" not in snap:
        return points
    return transform(np.asarray(points, float), Kinematics.of_snapshot(snap), np.asarray(snap["pivot"], float))


def draw_probes(ax, case, snap: dict, axes: tuple[int, int] = (0, 1), names: bool = True) -> None:
    """The probes on a snapshot panel, moved with the tank: each transducer a white diamond on
    the wall, each elevation gauge a dashed vertical, named (``names``) towards the tank's
    inside.  ``axes``: the coordinates drawn (3D slices: x and z, seen along y)."""
    transducers, gauges = probe_marks(case)
    panels = [(name, corners) for name, corners in panel_specs(case) if name in {p.name for p in case.panel}]
    if not transducers and not gauges and not panels:
        return
    a, b = axes
    for name, corners in panels:  # the user's panels (not every wall of output.wall_panels)
        lab = _in_lab(np.vstack([corners, corners[:1]]) if len(corners) > 2 else corners, snap)
        ax.plot(lab[:, a], lab[:, b], "-", color="tab:orange", lw=2.6, alpha=0.9, zorder=5, solid_capstyle="butt")
        if names:
            mid = lab[:-1].mean(axis=0) if len(corners) > 2 else lab.mean(axis=0)
            ax.annotate(name, (mid[a], mid[b]), xytext=(3, 3), textcoords="offset points", fontsize=6.5, zorder=6,
                        color="tab:orange", bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none",
                                                  "alpha": 0.75})
    tank = case.derived.tank
    centre = 0.5 * (np.asarray(tank.lower, float) + np.asarray(tank.upper, float))
    for name, point in transducers:
        lab = _in_lab(point[None, :], snap)[0]
        ax.plot(lab[a], lab[b], "D", ms=4.5, mfc="white", mec="k", mew=0.9, zorder=5)
        if names:
            inward = 1.0 if centre[a] >= point[a] else -1.0
            ax.annotate(name, (lab[a], lab[b]), xytext=(6 * inward, 0), textcoords="offset points",
                        ha="left" if inward > 0 else "right", va="center", fontsize=6.5, zorder=6,
                        bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.75})
    for name, segment in gauges:
        lab = _in_lab(segment, snap)
        ax.plot(lab[:, a], lab[:, b], "--", color="k", lw=0.9, zorder=4)
        if names:
            ax.annotate(name, (lab[1, a], lab[1, b]), xytext=(2, -3), textcoords="offset points", ha="left",
                        va="top", fontsize=6.5, zorder=6,
                        bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.75})


def draw_probes_3d(ax, case, snap: dict) -> None:
    """:func:`draw_probes` on a 3D view: the transducers as diamonds at their 3D places, the
    gauges as dashed verticals, each named."""
    transducers, gauges = probe_marks(case)
    for name, corners in panel_specs(case):
        if name in {p.name for p in case.panel}:
            lab = _in_lab(np.vstack([corners, corners[:1]]), snap)
            ax.plot(lab[:, 0], lab[:, 1], lab[:, 2], "-", color="tab:orange", lw=2.0, zorder=5)
            ax.text(*lab[:-1].mean(axis=0), f" {name}", fontsize=6.5, color="tab:orange", zorder=6)
    for name, point in transducers:
        lab = _in_lab(point[None, :], snap)[0]
        ax.scatter([lab[0]], [lab[1]], [lab[2]], marker="D", s=22, c="white", edgecolors="k", linewidths=0.9,
                   depthshade=False, zorder=5)
        ax.text(lab[0], lab[1], lab[2], f" {name}", fontsize=6.5, zorder=6)
    for name, segment in gauges:
        lab = _in_lab(segment, snap)
        ax.plot(lab[:, 0], lab[:, 1], lab[:, 2], "--", color="k", lw=0.9, zorder=4)
        ax.text(lab[1, 0], lab[1, 1], lab[1, 2], f" {name}", fontsize=6.5, zorder=6)


def _marker_size(dx: float, points_per_metre: float, low: float = 0.3, high: float = 80.0) -> float:
    """A scatter marker's area [pt²] whose width is about one particle spacing ``dx`` at
    ``points_per_metre``: the particles then tile the fluid at any resolution and figure size."""
    return float(np.clip((0.9 * dx * points_per_metre) ** 2, low, high))


def _bounds(shapes: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """The box around every shape (the tank's outline at each drawn pose), padded by 3 %."""
    every = np.vstack(shapes)
    lo, hi = every.min(axis=0), every.max(axis=0)
    pad = 0.03 * float(np.max(hi - lo))
    return lo - pad, hi + pad


def plot_snapshots(path: Path, snapshots: list[dict], case, outline: np.ndarray, count: int = 4,
                   field: str = "pressure") -> None:
    """Up to ``count`` snapshots, evenly spread in time, fluid coloured by pressure (scale
    :func:`pressure_scale`) or by speed |v| (``field="speed"``, the run's robust
    :func:`speed_scale`), on a grid near 4:3 (:func:`panel_grid`), every panel to the same
    limits (the tank's outline at each drawn pose) so the tank's motion shows, with the probes
    (:func:`draw_probes`)."""
    if not snapshots:
        return
    picks = np.unique(np.linspace(0, len(snapshots) - 1, min(count, len(snapshots))).round().astype(int))
    vmin, vmax, cmap, label = colour_scale(case, field, snapshots)
    closed = np.vstack([outline, outline[:1]])
    shapes = [_in_lab(closed, snapshots[k]) for k in picks]
    lo, hi = _bounds(shapes)
    width, height = hi - lo
    aspect = width / height
    nrow, ncol = panel_grid(len(picks), aspect)
    panel_w = float(np.clip(9.6 / ncol, 3.0, 6.0 if aspect >= 1.0 else 4.0))
    panel_h = (panel_w - 0.55) / aspect  # the y ticks and label take ~0.55 in of the width
    fig, axes = plt.subplots(nrow, ncol, figsize=(panel_w * ncol + 1.3, (panel_h + 0.65) * nrow + 0.45),
                             squeeze=False, constrained_layout=True)
    size = _marker_size(case.particles.dx, 72.0 * 0.85 * min(panel_w / width, panel_h / height))
    for ax in axes.ravel()[len(picks):]:
        ax.set_visible(False)
    sc = None
    for n, (ax, k) in enumerate(zip(axes.ravel(), picks)):
        snap = snapshots[k]
        fluid = snap["kind"] == 0
        walls = ~fluid
        ax.scatter(snap["x"][walls, 0], snap["x"][walls, 1], s=size * 0.6, c="0.45", linewidths=0)
        values = np.hypot(snap["v"][fluid, 0], snap["v"][fluid, 1]) if field == "speed" else snap["p"][fluid]
        sc = ax.scatter(snap["x"][fluid, 0], snap["x"][fluid, 1], s=size, c=values,
                        cmap=cmap, vmin=vmin, vmax=vmax, linewidths=0)
        ax.plot(shapes[n][:, 0], shapes[n][:, 1], color="k", lw=0.6)
        draw_probes(ax, case, snap)
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_aspect("equal")
        ax.set_title(f"t = {snap['time']:.3f} s", fontsize=10)
        row, col = divmod(n, ncol)
        if row == nrow - 1 or n + ncol >= len(picks):
            ax.set_xlabel("x [m]")
        if col == 0:
            ax.set_ylabel("y [m]")
    fig.colorbar(sc, ax=axes.ravel().tolist(), label=label, shrink=0.9)
    fig.suptitle(f"{case.case.name}: particles coloured by {label.split(' [')[0]} ({case.sph.boundary} walls)",
                 fontsize=11)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def _tidy_3d_axes(ax) -> None:
    """A 3D view's axes readable: units in the labels, three ticks an axis with short labels
    (matplotlib's defaults crowd the corners: "0.400.00")."""
    from matplotlib.ticker import FormatStrFormatter, MaxNLocator

    for axis, name in ((ax.xaxis, "x"), (ax.yaxis, "y"), (ax.zaxis, "z")):
        axis.set_major_locator(MaxNLocator(nbins=3, min_n_ticks=2))
        axis.set_major_formatter(FormatStrFormatter("%.2g"))
        axis.set_label_text(f"{name} [m]", fontsize=8)
        axis.labelpad = 2
    ax.tick_params(labelsize=7, pad=0)


def plot_snapshots_3d(path: Path, snapshots: list[dict], case, outline=None, count: int = 3,
                      field: str = "pressure") -> None:
    """The 3D :func:`plot_snapshots`: up to ``count`` snapshots as the mid-plane slice (the
    fluid particles within one spacing of the tank's y = B/2 plane, seen along y, with the
    tank's x–z section where the tank is), and a 3D view of the last snapshot's fluid (at most
    20 000 particles drawn, evenly picked, each marker sized to the particles it stands for);
    the probes drawn on all of them (:func:`draw_probes`, :func:`draw_probes_3d`; the slices
    show every probe seen along y)."""
    if not snapshots:
        return
    picks = np.unique(np.linspace(0, len(snapshots) - 1, min(count, len(snapshots))).round().astype(int))
    vmin, vmax, cmap, label = colour_scale(case, field, snapshots)
    tank = case.derived.tank
    length, breadth, height = tank.upper - tank.lower
    dx = case.particles.dx
    section = tank.slice_outline(float(tank.lower[1]) + 0.5 * breadth)
    shapes = [_in_lab(section, snapshots[k])[:, [0, 2]] for k in picks]
    lo, hi = _bounds(shapes)
    width, tall = hi - lo
    aspect = width / tall
    panels = len(picks) + 1
    nrow, ncol = panel_grid(panels, aspect)
    panel_w = float(np.clip(9.6 / ncol, 3.0, 6.0 if aspect >= 1.0 else 4.2))
    panel_h = max(panel_w / aspect, 0.75 * panel_w)  # the 3D view needs some height whatever the tank
    fig = plt.figure(figsize=(panel_w * ncol + 1.3, (panel_h + 0.7) * nrow + 0.45), constrained_layout=True)
    size = _marker_size(dx, 72.0 * 0.85 * min(panel_w / width, panel_h / tall))

    def values_of(snap, mask):
        return np.linalg.norm(snap["v"][mask], axis=1) if field == "speed" else snap["p"][mask]

    sc = None
    for n, k in enumerate(picks):
        snap = snapshots[k]
        ax = fig.add_subplot(nrow, ncol, n + 1)
        kin = Kinematics.of_snapshot(snap) if "tank_offset" in snap else None
        closed = _in_lab(section, snap)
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
        draw_probes(ax, case, snap, axes=(0, 2))
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_aspect("equal")
        ax.set_title(f"t = {snap['time']:.3f} s, slice y = {mid:.3g} m", fontsize=9)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("z [m]")
    snap = snapshots[picks[-1]]
    ax = fig.add_subplot(nrow, ncol, panels, projection="3d")
    fluid = np.nonzero(snap["kind"] == 0)[0]
    stride = max(1, len(fluid) // 20000)
    fluid = fluid[::stride]
    # the view's box spans about 60 % of the panel along its longest side; a marker stands for
    # ``stride`` particles, so it is that much wider in volume
    view = _marker_size(dx * stride ** (1.0 / 3.0), 72.0 * 0.6 * panel_w / max(length, breadth, height), 1.0, 60.0)
    ax.scatter(snap["x"][fluid, 0], snap["x"][fluid, 1], snap["x"][fluid, 2], s=view, c=values_of(snap, fluid),
               cmap=cmap, vmin=vmin, vmax=vmax, linewidths=0)
    draw_probes_3d(ax, case, snap)
    ax.set_box_aspect((length, breadth, height))
    ax.set_xlim(tank.lower[0], tank.upper[0])  # the whole tank, not only where the fluid is
    ax.set_ylim(tank.lower[1], tank.upper[1])
    ax.set_zlim(tank.lower[2], tank.upper[2])
    _tidy_3d_axes(ax)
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
    panels = [name for name, _ in panel_specs(case)]
    if panels:  # the panels' mean pressures, then their normal forces
        kinds["panel"] = panels
        kinds["panel_force"] = [f"{name}_force" for name in panels]
    units = {**UNITS, "panel": "Pa", "panel_force": "N/m" if case.derived.dim == 2 else "N"}
    labels = {"panel": "panel mean pressure", "panel_force": "panel normal force"}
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
        if (kind in PRESSURE_PROBES or kind == "panel") and top and max(top) > 0:
            # isolated acoustic spikes would flatten everything else: clip, and say so
            ax.set_ylim(top=max(top))
            ax.text(0.01, 0.97, "y-axis clipped at 1.3× the 99.9th percentile; ▼ impact peaks (Pa)",
                    transform=ax.transAxes, fontsize=7, va="top", color="0.4")
        ax.set_ylabel(f"{labels.get(kind, kind)} [{units[kind]}]")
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
               "peak_panel": "Pa", "max_dynamic_force": "N/m",
               "wall_seconds": "s", "leaked_particles": "", "spilled_particles": "", "steps": "",
               "particles": "", "max_sway": "m", "max_heave": "m", "max_roll": "deg", "damping_ratio": "-",
               "max_surge": "m", "max_pitch": "deg", "max_yaw": "deg"}


def metric_unit(column: str) -> str:
    """The unit of a study's metric column ("peak.left_20mm" → "Pa"); "" for a count."""
    return STUDY_UNITS.get(column.split(".", 1)[0], "")


def _first_case(study):
    """The study's first resolved case (its variant picks a unit: a roll's amplitude in deg)."""
    return study.cases[0] if getattr(study, "cases", None) else None


def _metric_label(column: str) -> str:
    unit = metric_unit(column)
    return f"{column} [{unit}]" if unit else column


def parameter_label(key: str, case=None) -> str:
    """An axis label for a study's varied key with its unit from the case schema
    (:func:`sloshsph.config.unit_of`): "motion.period [s]"; the bare key when it has none."""
    unit = unit_of(key, case)
    return f"{key} [{unit}]" if unit else key


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def plot_study(out: Path, study, rows: dict) -> list[Path]:
    """``study.png``: metric vs parameter (one varied dimension, numeric), a heat map per
    metric (two numeric grid keys; with a fill depth and ``motion.period`` the linear natural
    period T1(h) is drawn on it), one curve per value of the other key against the numeric one
    (two grid keys, one numeric: a frequency-response picture), or a bar chart with reductions
    in percent against the first run (variants that are not numbers, e.g. baffles).  Failed runs
    are left out."""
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
        ax.set_xlabel(parameter_label(key, _first_case(study)))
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
        ax.set_xlabel(parameter_label(key, _first_case(study)))
        ax.set_ylabel(_metric_label(metric))
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, title=parameter_label(other, _first_case(study)), title_fontsize=7)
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
        ax.set_xlabel(parameter_label(kx, _first_case(study)))
        ax.set_ylabel(parameter_label(ky, _first_case(study)))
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
    if case.probe or panel_specs(case):
        plot_probes(out / "probes.png", probe_data, case, probe_references(case), events)
        written.append(out / "probes.png")
    if motion is not None and plot_motion(out / "motion.png", motion, case):
        written.append(out / "motion.png")
    return written


def redraw(out: Path, case) -> list[Path]:
    """The figures of a run folder from its files (``sloshsph plot``)."""
    probe_data = read_probes_csv(out / "probes.csv") if (out / "probes.csv").is_file() else {"time": np.zeros(0)}
    threshold = case.derived.impact_threshold
    events = {name: impacts(probe_data["time"], probe_data[name], threshold, case.output.impact_separation)
              for name in pressure_columns(case) if name in probe_data}
    motion = read_probes_csv(out / "motion.csv") if (out / "motion.csv").is_file() else None
    return write_run_plots(out, case, probe_data, events, motion)
