"""An animation of a run: the flow coloured by pressure (or speed) with the moving tank, a
time stamp and the tank's displacement/angle, as MP4 (ffmpeg from imageio-ffmpeg) or GIF
(Pillow).  A 3D run is shown as its mid-plane slice (the particles within one spacing of the
tank's y = B/2 plane, seen along y), as particles.png shows it."""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from .io import read_snapshots
from .plots import colour_scale
from .vtk import outlines, to_lab


def animate(out: Path, case, target: Path, fps: float = 20.0, field: str = "pressure",
            progress=None) -> Path:
    """An animation of a run's snapshots (MP4 or GIF by ``target``'s suffix)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib import animation

    snapshots = read_snapshots(out / "snapshots.h5")
    if not snapshots:
        raise ValueError(f"{out / 'snapshots.h5'} holds no snapshot")
    if case.derived.dim == 3:
        tank = case.derived.tank
        mid = float(tank.lower[1] + 0.5 * (tank.upper[1] - tank.lower[1]))
        shapes = [tank.slice_outline(mid)]
        axes2 = [0, 2]

        def seen(snap):  # the slice's particles
            return np.abs(snap["x"][:, 1] - mid) < case.particles.dx
    else:
        shapes = outlines(case)
        axes2 = [0, 1]

        def seen(snap):
            return np.ones(len(snap["x"]), bool)
    every = np.vstack([to_lab(s, snap)[:, axes2] for snap in snapshots for s in shapes[:1]])
    lo, hi = every.min(axis=0), every.max(axis=0)
    pad = 0.03 * max(hi - lo)
    width, height = (hi - lo) + 2 * pad
    fig_w = 7.0
    fig_h = float(np.clip(fig_w * height / width, 2.5, 8.0)) + 0.9
    fig, ax = plt.subplots(figsize=(fig_w, fig_h), constrained_layout=True)
    vmin, vmax, cmap, label = colour_scale(case, field, snapshots)  # the scale particles.png and velocity.png use
    first = snapshots[0]
    size = float(np.clip(1.5e4 * case.particles.dx ** 2 / (width * height) * fig_w, 0.3, 30.0))
    fluid0 = (first["kind"] == 0) & seen(first)
    wall0 = (first["kind"] != 0) & seen(first)
    walls = ax.scatter(first["x"][wall0, axes2[0]], first["x"][wall0, axes2[1]], s=0.6 * size, c="0.45",
                       linewidths=0)
    dots = ax.scatter(first["x"][fluid0, axes2[0]], first["x"][fluid0, axes2[1]], s=size,
                      c=np.zeros(fluid0.sum()), cmap=cmap, vmin=vmin, vmax=vmax, linewidths=0)
    lines = [ax.plot([], [], "k-", lw=0.8)[0] for _ in shapes]
    stamp = ax.text(0.01, 0.98, "", transform=ax.transAxes, va="top", fontsize=9, family="monospace",
                    zorder=5, bbox={"facecolor": "white", "alpha": 0.85, "edgecolor": "none", "pad": 2})
    fig.colorbar(dots, ax=ax, label=label, shrink=0.85)
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]" if case.derived.dim == 3 else "y [m]")
    ax.set_title(f"{case.case.name}: {label.split(' [')[0]}", fontsize=10)

    def draw(k):
        snap = snapshots[k]
        inside = seen(snap)
        fluid = (snap["kind"] == 0) & inside
        walls.set_offsets(snap["x"][(snap["kind"] != 0) & inside][:, axes2])
        dots.set_offsets(snap["x"][fluid][:, axes2])
        values = np.linalg.norm(snap["v"][fluid], axis=1) if field == "speed" else snap["p"][fluid]
        dots.set_array(np.asarray(values, float))
        for line, shape in zip(lines, shapes):
            moved = to_lab(shape, snap)
            line.set_data(moved[:, axes2[0]], moved[:, axes2[1]])
        motion = ""
        if "tank_offset" in snap and case.derived.dim == 3:
            d = np.asarray(snap["tank_offset"], float)
            roll, pitch, yaw = np.degrees(np.asarray(snap.get("tank_angles", np.zeros(3)), float))
            motion = (f"   tank x {1e3 * d[0]:+7.1f} y {1e3 * d[1]:+6.1f} z {1e3 * d[2]:+6.1f} mm  roll {roll:+5.2f}° "
                      f"pitch {pitch:+5.2f}° yaw {yaw:+5.2f}°")
        elif "tank_offset" in snap:
            d = np.asarray(snap["tank_offset"], float)
            motion = f"   tank x {1e3 * d[0]:+7.1f} mm  y {1e3 * d[1]:+6.1f} mm  θ {math.degrees(float(snap['tank_angle'])):+6.2f}°"
        stamp.set_text(f"t = {snap['time']:7.3f} s{motion}")
        return [walls, dots, stamp, *lines]

    movie = animation.FuncAnimation(fig, draw, frames=len(snapshots), blit=False)
    target = Path(target)
    tmp = target.with_name(target.stem + ".tmp" + target.suffix)
    if target.suffix.lower() == ".gif":
        writer = animation.PillowWriter(fps=fps)
    else:
        import imageio_ffmpeg

        matplotlib.rcParams["animation.ffmpeg_path"] = imageio_ffmpeg.get_ffmpeg_exe()
        writer = animation.FFMpegWriter(fps=fps, codec="libx264", extra_args=["-pix_fmt", "yuv420p"])
    movie.save(tmp, writer=writer, dpi=110,
               progress_callback=(lambda i, n: progress(i + 1, n)) if progress else None)
    plt.close(fig)
    os.replace(tmp, target)
    return target


