"""ParaView files of a run (VTK XML, Kitware's "VTK File Formats" specification): every snapshot of
  ``snapshots.h5`` as ``vtk/particles_NNNNNN.vtp`` (PolyData, one vertex per particle; point
  data ``pressure`` [Pa], ``velocity`` [m/s], ``density`` [kg/m³], ``kind`` (0 fluid, 1 wall),
  ``id``), the tank and baffle outlines where the tank is at that time as
  ``vtk/outline_NNNNNN.vtp`` (poly-lines), and the series ``particles.pvd`` / ``outline.pvd``
  that ParaView opens as time series.  Arrays are inline base64 binary with UInt64 headers.
"""

from __future__ import annotations

import base64
from pathlib import Path

import numpy as np

from .frames import Kinematics, transform
from .geometry import baffle_polygons
from .io import atomic_write_text, read_snapshots
from .setup import solids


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
              lines: list[np.ndarray] | None = None, polys: list[np.ndarray] | None = None) -> str:
    """A VTK XML PolyData document: ``points`` (N, 3), vertices for every point and/or
    poly-lines and polygons (lists of point indices)."""
    n = points.shape[0]
    pieces = [f'<Piece NumberOfPoints="{n}" NumberOfVerts="{n if verts else 0}" '
              f'NumberOfLines="{len(lines or [])}" NumberOfStrips="0" NumberOfPolys="{len(polys or [])}">']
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
    if polys:
        connectivity = np.concatenate(polys).astype(np.int64)
        offsets = np.cumsum([len(poly) for poly in polys]).astype(np.int64)
        pieces.append("<Polys>" + _data_array("connectivity", connectivity)
                      + _data_array("offsets", offsets) + "</Polys>")
    pieces.append("</Piece>")
    return ('<?xml version="1.0"?>\n<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" '
            'header_type="UInt64">\n<PolyData>\n' + "\n".join(pieces) + "\n</PolyData>\n</VTKFile>\n")


def _collection(entries: list[tuple[float, str]]) -> str:
    rows = "\n".join(f'    <DataSet timestep="{t:.9g}" group="" part="0" file="{name}"/>' for t, name in entries)
    return ('<?xml version="1.0"?>\n<VTKFile type="Collection" version="1.0" byte_order="LittleEndian">\n'
            f"  <Collection>\n{rows}\n  </Collection>\n</VTKFile>\n")


def outlines(case) -> list[np.ndarray]:
    """Closed outlines (tank frame) of the tank and each baffle, (k, 2) arrays."""
    tank = case.derived.tank
    shapes = [np.asarray(tank.vertices, float)]
    shapes += [np.asarray(polygon, float) for b in case.baffle for polygon in baffle_polygons(b, tank)]
    return [np.vstack([s, s[:1]]) for s in shapes]


def to_lab(points: np.ndarray, snap: dict) -> np.ndarray:
    """Tank-frame points where the tank is at a snapshot (its offset/angle attributes)."""
    if "tank_offset" not in snap:
        return points
    return transform(points, Kinematics.of_snapshot(snap), np.asarray(snap["pivot"], float))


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
    if case.derived.dim == 3:
        return _write_vtk_3d(out, folder, case, snapshots)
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




def _write_vtk_3d(out: Path, folder: Path, case, snapshots: list[dict]) -> Path:
    """:func:`write_vtk` of a 3D case: the particles as in 2D (their three coordinates), the
    tank's wall faces and its obstacles' as polygons (``vtk/tank_NNNNNN.vtp``, series ``tank.pvd``)."""
    faces = case.derived.tank.faces() + [f for _, solid in solids(case) for f in solid.faces()]
    particles, frames = [], []
    for k, snap in enumerate(snapshots):
        x = snap["x"]
        data = {"pressure": (snap["p"].astype(np.float32), 1), "velocity": (snap["v"].astype(np.float32), 3),
                "density": (snap["rho"].astype(np.float32), 1), "kind": (snap["kind"].astype(np.int8), 1),
                "id": (np.arange(len(x), dtype=np.int32), 1)}
        name = f"particles_{k:06d}.vtp"
        atomic_write_text(folder / name, _polydata(np.asarray(x, float), data, verts=True))
        corners = to_lab(np.vstack(faces), snap)
        starts = np.cumsum([0] + [len(f) for f in faces[:-1]])
        polys = [np.arange(start, start + len(f)) for start, f in zip(starts, faces)]
        tname = f"tank_{k:06d}.vtp"
        atomic_write_text(folder / tname, _polydata(corners, {}, polys=polys))
        particles.append((snap["time"], f"vtk/{name}"))
        frames.append((snap["time"], f"vtk/{tname}"))
    atomic_write_text(out / "tank.pvd", _collection(frames))
    atomic_write_text(out / "particles.pvd", _collection(particles))
    return out / "particles.pvd"
