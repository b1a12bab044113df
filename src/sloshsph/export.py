"""Results to look at without writing scripts: ParaView files, animations and a run report.

* **ParaView** (VTK XML, Kitware's "VTK File Formats" specification): every snapshot of
  ``snapshots.h5`` as ``vtk/particles_NNNNNN.vtp`` (PolyData, one vertex per particle; point
  data ``pressure`` [Pa], ``velocity`` [m/s], ``density`` [kg/m³], ``kind`` (0 fluid, 1 wall),
  ``id``), the tank and baffle outlines where the tank is at that time as
  ``vtk/outline_NNNNNN.vtp`` (poly-lines), and the series ``particles.pvd`` / ``outline.pvd``
  that ParaView opens as time series.  Arrays are inline base64 binary with UInt64 headers.
* **Animation**: the flow coloured by pressure (or speed) with the moving tank, a time stamp
  and the tank's displacement/angle, as MP4 (ffmpeg from imageio-ffmpeg) or GIF (Pillow).
* **Report**: ``report.html``, one self-contained file (plots embedded) with the run's
  summary, impacts, forces and configuration.
"""

from __future__ import annotations

import base64
import html
import json
import math
import os
from pathlib import Path

import numpy as np

from .io import atomic_write_text, read_snapshots


# --------------------------------------------------------------------------------------------
def _binary(array: np.ndarray) -> str:
    """A DataArray's inline binary content: base64 of (UInt64 byte count + raw bytes)."""
    raw = np.ascontiguousarray(array).tobytes()
    return base64.b64encode(np.uint64(len(raw)).tobytes() + raw).decode("ascii")


_VTK_TYPES = {np.dtype(np.float32): "Float32", np.dtype(np.float64): "Float64",
              np.dtype(np.int8): "Int8", np.dtype(np.int32): "Int32", np.dtype(np.int64): "Int64",
              np.dtype(np.uint8): "UInt8"}


def _data_array(name: str, array: np.ndarray, components: int = 1) -> str:
    array = np.asarray(array)
    little = array.astype(array.dtype.newbyteorder("<"), copy=False)
    return (f'<DataArray type="{_VTK_TYPES[array.dtype]}" Name="{name}" NumberOfComponents="{components}" '
            f'format="binary">{_binary(little)}</DataArray>')


def _polydata(points: np.ndarray, point_data: dict[str, tuple[np.ndarray, int]], *, verts: bool = False,
              lines: list[np.ndarray] | None = None) -> str:
    """A VTK XML PolyData document: ``points`` (N, 3), vertices for every point and/or
    poly-lines (lists of point indices)."""
    n = points.shape[0]
    pieces = [f'<Piece NumberOfPoints="{n}" NumberOfVerts="{n if verts else 0}" '
              f'NumberOfLines="{len(lines or [])}" NumberOfStrips="0" NumberOfPolys="0">']
    if point_data:
        pieces.append("<PointData>")
        pieces += [_data_array(name, values, comps) for name, (values, comps) in point_data.items()]
        pieces.append("</PointData>")
    pieces.append("<Points>" + _data_array("Points", points.astype(np.float64), 3) + "</Points>")
    if verts:
        pieces.append("<Verts>" + _data_array("connectivity", np.arange(n, dtype=np.int64))
                      + _data_array("offsets", np.arange(1, n + 1, dtype=np.int64)) + "</Verts>")
    if lines:
        connectivity = np.concatenate(lines).astype(np.int64)
        offsets = np.cumsum([len(line) for line in lines]).astype(np.int64)
        pieces.append("<Lines>" + _data_array("connectivity", connectivity)
                      + _data_array("offsets", offsets) + "</Lines>")
    pieces.append("</Piece>")
    return ('<?xml version="1.0"?>\n<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" '
            'header_type="UInt64">\n<PolyData>\n' + "\n".join(pieces) + "\n</PolyData>\n</VTKFile>\n")


def _collection(entries: list[tuple[float, str]]) -> str:
    rows = "\n".join(f'    <DataSet timestep="{t:.9g}" group="" part="0" file="{name}"/>' for t, name in entries)
    return ('<?xml version="1.0"?>\n<VTKFile type="Collection" version="1.0" byte_order="LittleEndian">\n'
            f"  <Collection>\n{rows}\n  </Collection>\n</VTKFile>\n")


def outlines(case) -> list[np.ndarray]:
    """Closed outlines (tank frame) of the tank and each baffle, (k, 2) arrays."""
    from .geometry import baffle_polygon, build_tank

    tank = build_tank(case)
    shapes = [np.asarray(tank.vertices, float)]
    shapes += [np.asarray(baffle_polygon(b, tank), float) for b in case.baffle]
    return [np.vstack([s, s[:1]]) for s in shapes]


def to_lab(points: np.ndarray, snap: dict) -> np.ndarray:
    """Tank-frame points where the tank is at a snapshot (its offset/angle attributes)."""
    if "tank_offset" not in snap:
        return points
    from .motion import Kinematics, transform

    kin = Kinematics(np.asarray(snap["tank_offset"], float), np.zeros(2), np.zeros(2), float(snap["tank_angle"]))
    return transform(points, kin, np.asarray(snap["pivot"], float))


def write_vtk(out: Path, case, snapshots: list[dict] | None = None) -> Path | None:
    """ParaView files of every snapshot of a run folder (see the module docstring); returns
    the path of ``particles.pvd`` (None without snapshots)."""
    if snapshots is None:
        if not (out / "snapshots.h5").is_file():
            return None
        snapshots = read_snapshots(out / "snapshots.h5")
    if not snapshots:
        return None
    folder = out / "vtk"
    folder.mkdir(exist_ok=True)
    shapes = outlines(case)
    particles, frames = [], []
    for k, snap in enumerate(snapshots):
        x = snap["x"]
        points = np.column_stack([x, np.zeros(len(x))])
        v = np.column_stack([snap["v"], np.zeros(len(x))]).astype(np.float32)
        data = {"pressure": (snap["p"].astype(np.float32), 1), "velocity": (v, 3),
                "density": (snap["rho"].astype(np.float32), 1), "kind": (snap["kind"].astype(np.int8), 1),
                "id": (np.arange(len(x), dtype=np.int32), 1)}
        name = f"particles_{k:06d}.vtp"
        atomic_write_text(folder / name, _polydata(points, data, verts=True))
        moved = [to_lab(s, snap) for s in shapes]
        pts = np.vstack(moved)
        starts = np.cumsum([0] + [len(s) for s in moved[:-1]])
        lines = [np.arange(s, s + len(m)) for s, m in zip(starts, moved)]
        oname = f"outline_{k:06d}.vtp"
        atomic_write_text(folder / oname, _polydata(np.column_stack([pts, np.zeros(len(pts))]), {}, lines=lines))
        particles.append((snap["time"], f"vtk/{name}"))
        frames.append((snap["time"], f"vtk/{oname}"))
    atomic_write_text(out / "outline.pvd", _collection(frames))
    atomic_write_text(out / "particles.pvd", _collection(particles))
    return out / "particles.pvd"


# --------------------------------------------------------------------------------------------
def speed_scale(case) -> float:
    """Colour scale of speed [m/s]: 0 … sqrt(2·g·H) (the free-fall speed from the highest
    fill), the lid speed without gravity."""
    gx, gy = case.fluid.gravity_vector()
    g = math.hypot(gx, gy)
    if g > 0:
        return math.sqrt(2.0 * g * case.max_fluid_height())
    return max(abs(case.tank.lid_velocity), 1e-6)


def animate(out: Path, case, target: Path, fps: float = 20.0, field: str = "pressure",
            progress=None) -> Path:
    """An animation of a run's snapshots (MP4 or GIF by ``target``'s suffix)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib import animation

    from .plots import pressure_scale

    snapshots = read_snapshots(out / "snapshots.h5")
    if not snapshots:
        raise ValueError(f"{out / 'snapshots.h5'} holds no snapshot")
    shapes = outlines(case)
    every = np.vstack([to_lab(s, snap) for snap in snapshots for s in shapes[:1]])
    lo, hi = every.min(axis=0), every.max(axis=0)
    pad = 0.03 * max(hi - lo)
    width, height = (hi - lo) + 2 * pad
    fig_w = 7.0
    fig_h = float(np.clip(fig_w * height / width, 2.5, 8.0)) + 0.9
    fig, ax = plt.subplots(figsize=(fig_w, fig_h), constrained_layout=True)
    if field == "speed":
        vmin, vmax, label, cmap = 0.0, speed_scale(case), "speed |v| [m/s]", "viridis"
    else:
        (vmin, vmax), label, cmap = pressure_scale(case), "pressure [Pa]", "jet"
    first = snapshots[0]
    size = float(np.clip(1.5e4 * case.particles.dx ** 2 / (width * height) * fig_w, 0.3, 30.0))
    fluid0 = first["kind"] == 0
    walls = ax.scatter(first["x"][~fluid0, 0], first["x"][~fluid0, 1], s=0.6 * size, c="0.45", linewidths=0)
    dots = ax.scatter(first["x"][fluid0, 0], first["x"][fluid0, 1], s=size, c=np.zeros(fluid0.sum()),
                      cmap=cmap, vmin=vmin, vmax=vmax, linewidths=0)
    lines = [ax.plot([], [], "k-", lw=0.8)[0] for _ in shapes]
    stamp = ax.text(0.01, 0.98, "", transform=ax.transAxes, va="top", fontsize=9, family="monospace",
                    zorder=5, bbox={"facecolor": "white", "alpha": 0.85, "edgecolor": "none", "pad": 2})
    fig.colorbar(dots, ax=ax, label=label, shrink=0.85)
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"{case.case.name}: {label.split(' [')[0]}", fontsize=10)

    def draw(k):
        snap = snapshots[k]
        fluid = snap["kind"] == 0
        walls.set_offsets(snap["x"][~fluid])
        dots.set_offsets(snap["x"][fluid])
        values = np.hypot(snap["v"][fluid, 0], snap["v"][fluid, 1]) if field == "speed" else snap["p"][fluid]
        dots.set_array(np.asarray(values, float))
        for line, shape in zip(lines, shapes):
            moved = to_lab(shape, snap)
            line.set_data(moved[:, 0], moved[:, 1])
        motion = ""
        if "tank_offset" in snap:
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


# --------------------------------------------------------------------------------------------
def _png(path: Path) -> str:
    return "data:image/png;base64," + base64.b64encode(path.read_bytes()).decode("ascii")


def write_report(out: Path) -> Path:
    """``report.html``: summary, impacts, force maxima, figures and configuration of a run
    folder, in one file with the figures embedded (it can be attached to an email)."""
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    config = (out / "config.toml").read_text(encoding="utf-8") if (out / "config.toml").is_file() else ""
    esc = html.escape
    rows = [("case", summary.get("case")), ("status", summary.get("status")),
            ("error", summary.get("error") or "—"),
            ("particles", f"{summary.get('particles_fluid')} fluid + {summary.get('particles_boundary')} wall"),
            ("simulated", f"{summary.get('simulated_seconds', 0):.4g} s in {summary.get('steps')} steps"),
            ("wall time", f"{summary.get('wall_seconds', 0):.1f} s (+ {summary.get('compile_seconds', 0):.1f} s compile/load)"),
            ("speed", f"{summary.get('particle_steps_per_second', 0):.3g} particle-steps/s on {summary.get('threads', '?')} threads"),
            ("boundary / kernel / integrator", f"{summary.get('boundary')} / {summary.get('kernel')} / {summary.get('integrator')}"),
            ("leaked / spilled / dropped particles",
             f"{summary.get('leaked_particles')} / {summary.get('spilled_particles')} / {summary.get('dropped_particles', 0)}"),
            ("version", f"sloshsph {summary.get('version')} — {summary.get('platform')}")]
    if summary.get("resumed_at"):
        rows.append(("resumed at", ", ".join(f"{t:.4g} s" for t in summary["resumed_at"])))
    table = "".join(f"<tr><th>{esc(str(k))}</th><td>{esc(str(v))}</td></tr>" for k, v in rows)
    maxima = "".join(f"<tr><td>{esc(name)}</td><td>{value:.5g}</td><td>{summary['probe_max_time'][name]:.4g}</td></tr>"
                     for name, value in summary.get("probe_max", {}).items() if value is not None)
    forces = "".join(f"<tr><td>{esc(name)}</td><td>{value:.5g}</td></tr>"
                     for name, value in summary.get("force_max", {}).items())
    impacts = ""
    if (out / "impacts.csv").is_file():
        lines = (out / "impacts.csv").read_text(encoding="utf-8").splitlines()
        body = sorted((line.split(",") for line in lines[1:]), key=lambda r: -float(r[4]))[:15]
        impacts = "".join("<tr>" + "".join(f"<td>{esc(c)}</td>" for c in r) + "</tr>" for r in body)
        head = "".join(f"<th>{esc(c)}</th>" for c in lines[0].split(","))
        impacts = f"<h2>Largest impacts</h2><table><tr>{head}</tr>{impacts}</table>" if body else ""
    figures = "".join(f'<figure><img src="{_png(out / name)}" alt="{name}"><figcaption>{name}</figcaption></figure>'
                      for name in ("particles.png", "velocity.png", "probes.png") if (out / name).is_file())
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>sloshsph: {esc(str(summary.get('case')))}</title>
<style>
body {{ font-family: system-ui, sans-serif; max-width: 1100px; margin: 2em auto; color: #222; }}
table {{ border-collapse: collapse; margin: 0.5em 0 1.5em; }}
th, td {{ border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: left; font-size: 0.92em; }}
th {{ background: #f3f3f3; }}
img {{ max-width: 100%; }}
figure {{ margin: 1em 0; }}
pre {{ background: #f7f7f7; padding: 1em; overflow-x: auto; font-size: 0.85em; }}
</style></head><body>
<h1>{esc(str(summary.get('case')))}</h1>
<table>{table}</table>
<h2>Probe maxima</h2><table><tr><th>probe</th><th>max (SI)</th><th>at [s]</th></tr>{maxima}</table>
{f'<h2>Largest force on each body [N/m, N·m/m]</h2><table><tr><th>component</th><th>max |value|</th></tr>{forces}</table>' if forces else ''}
{impacts}
<h2>Figures</h2>{figures}
<h2>Configuration (config.toml)</h2><pre>{esc(config)}</pre>
</body></html>
"""
    atomic_write_text(out / "report.html", page)
    return out / "report.html"
