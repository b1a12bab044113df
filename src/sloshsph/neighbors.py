"""Neighbour search: a cell-linked list (the default) and the all-pair search of the thesis.

The cell list bins particles into square cells of edge ``support radius / reach``, so that every
neighbour of a particle lies in the (2·reach + 1)² block of cells around its own
(Monaghan & Lattanzio 1985; Liu & Liu 2003 §4.4).  Binning is a counting sort: ``order``
lists the particle indices cell by cell and ``cell_start[c]:cell_start[c+1]`` is the slice
of cell ``c``.  Particles outside the grid are clamped into its border cells, which keeps
every interaction (the distance test decides) at the price of a longer loop for strays.

The all-pair search is the same structure with one cell holding every particle: the pair
loops then visit all N² pairs, as the thesis' code did.  :func:`brute_force_pairs` is an
independent distance-matrix reference used by the tests.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit, prange


INDEX_DTYPE = np.uint32  # particle and cell indices of the cell list: see CellGrid.order


@dataclass
class CellGrid:
    """A uniform grid of square cells.

    Attributes
    ----------
    x0, y0 : float
        Lower-left corner [m].
    size : float
        Cell edge [m] (≥ the largest support radius).
    ncx, ncy : int
        Number of cells along x and y.
    reach : int
        Cells searched on each side: the cell edge is support radius / reach (reach 2
        visits a 5 × 5 block of half-size cells, 30 % fewer candidates than 3 × 3).
    cell_start : (ncx·ncy + 1,) int32
        Start of each cell's slice of ``order``.
    order : (N,) uint32
        Particle indices sorted by cell.  Unsigned, so that the kernels' ``x[j]`` with
        ``j = order[k]`` index without Numba's negative-index wraparound (a compare and a
        select per access, which LLVM cannot remove for an index loaded from memory): the
        rate evaluation runs 7–13 % faster than with int32 indices, with bitwise the same results
        (benchmarks/RESULTS.md, change 16).
    cell_of : (N,) uint32
        Cell index of each particle (unsigned for the same reason: the binning's counting sort
        indexes ``cell_start`` with it, 23 % faster).
    """

    x0: float
    y0: float
    size: float
    ncx: int
    ncy: int
    reach: int
    cell_start: np.ndarray
    order: np.ndarray
    cell_of: np.ndarray

    @classmethod
    def covering(cls, lower, upper, radius: float, n: int, single_cell: bool = False,
                 reach: int = 2) -> "CellGrid":
        """A grid over the box ``lower``–``upper`` [m] for neighbours within ``radius``."""
        x0, y0 = float(lower[0]), float(lower[1])
        if single_cell:
            ncx = ncy = 1
            reach = 1
            size = max(float(upper[0]) - x0, float(upper[1]) - y0, radius)
        else:
            size = radius / reach
            ncx = max(1, int(np.ceil((float(upper[0]) - x0) / size)))
            ncy = max(1, int(np.ceil((float(upper[1]) - y0) / size)))
        return cls(x0, y0, float(size), ncx, ncy, reach, np.zeros(ncx * ncy + 1, np.int32),
                   np.zeros(n, INDEX_DTYPE), np.zeros(n, INDEX_DTYPE))

    def build(self, x: np.ndarray) -> None:
        """Bin the positions ``x`` (N, 2) into the cells."""
        if self.order.size != x.shape[0]:
            self.order = np.zeros(x.shape[0], INDEX_DTYPE)
            self.cell_of = np.zeros(x.shape[0], INDEX_DTYPE)
        bin_particles(x, self.x0, self.y0, 1.0 / self.size, self.ncx, self.ncy,
                      self.cell_of, self.cell_start, self.order)

    def arrays(self):
        """The arguments the Numba pair loops take, in their order."""
        return (self.cell_of, self.cell_start, self.order, self.ncx, self.ncy, self.reach)


PARALLEL_CELLS = 1 << 20  # grids with at least this many cells zero and scan them in parallel


@njit(cache=True, parallel=True)
def bin_particles(x, x0, y0, inv_size, ncx, ncy, cell_of, cell_start, order):
    """Counting sort of particles into cells (stable: by index within a cell), cells numbered
    column by column (``cx·ncy + cy``).

    The cell of every particle is computed in parallel; one serial pass counts; the prefix
    sum that turns the counts into the end of each cell runs in parallel blocks of cells on
    grids of ≥ PARALLEL_CELLS cells (a large, mostly empty tank has several cells per particle, and this pass over them was
    the binning's largest part at 4·10⁶ particles); placing the particles in reverse order
    then moves each cell's end back to its start (no second pass over the cells)."""
    n = x.shape[0]
    ncells = ncx * ncy
    large = ncells >= PARALLEL_CELLS  # below: a parallel region costs more than it saves
    if large:
        for c in prange(ncells):
            cell_start[c] = 0
    else:
        cell_start[:] = 0
    for i in prange(n):
        cx = int((x[i, 0] - x0) * inv_size)
        cy = int((x[i, 1] - y0) * inv_size)
        cx = min(max(cx, 0), ncx - 1)
        cy = min(max(cy, 0), ncy - 1)
        cell_of[i] = cx * ncy + cy
    for i in range(n):
        cell_start[cell_of[i]] += 1
    if large:
        _inclusive_scan(cell_start, ncells)
    else:
        total = 0
        for c in range(ncells):
            total += cell_start[c]
            cell_start[c] = total
    cell_start[ncells] = n
    for i in range(n - 1, -1, -1):
        c = cell_of[i]
        cell_start[c] -= 1
        order[cell_start[c]] = i


@njit(cache=True, parallel=True)
def _inclusive_scan(a, count):
    """a[k] = a[0] + … + a[k] for k < ``count``, in place: each of B blocks sums itself, the
    block totals are scanned serially, and each block adds its offset while it scans
    (integer sums: the same result as one serial pass)."""
    blocks = max(1, min(count // 65536, 64))
    size = (count + blocks - 1) // blocks
    totals = np.zeros(blocks + 1, a.dtype)
    for b in prange(blocks):
        s = 0
        for k in range(b * size, min((b + 1) * size, count)):
            s += a[k]
        totals[b + 1] = s
    for b in range(blocks):
        totals[b + 1] += totals[b]
    for b in prange(blocks):
        s = totals[b]
        for k in range(b * size, min((b + 1) * size, count)):
            s += a[k]
            a[k] = s


@njit(cache=True, inline="always")
def row_slice(cell, k, ncx, ncy, cell_start, reach):
    """``(start, stop)`` slice of ``order`` for slice ``k`` (0 … 2·reach) of the block of
    (2·reach + 1)² cells around ``cell``: the cells of block column k.  Cells are numbered
    column by column (``cx·ncy + cy``), so the cells of one grid column are consecutive and
    each block column is one slice; columns outside the grid give an empty slice.  Returns
    scalars (no allocation in hot loops).
    """
    cy = cell % ncy
    col = cell // ncy - reach + k
    if col < 0 or col >= ncx:
        return 0, 0
    lo_y = max(cy - reach, 0)
    hi_y = min(cy + reach, ncy - 1)
    return cell_start[col * ncy + lo_y], cell_start[col * ncy + hi_y + 1]


@njit(cache=True)
def point_cell(px, py, x0, y0, inv_size, ncx, ncy):
    """Cell index of an arbitrary point (clamped to the grid)."""
    cx = min(max(int((px - x0) * inv_size), 0), ncx - 1)
    cy = min(max(int((py - y0) * inv_size), 0), ncy - 1)
    return cx * ncy + cy


@njit(cache=True)
def count_neighbours(x, radius, cell_of, cell_start, order, ncx, ncy, reach):
    """Number of particles within ``radius`` of each particle (itself excluded)."""
    n = x.shape[0]
    counts = np.zeros(n, np.int64)
    r2max = radius * radius
    for i in range(n):
        for row in range(2 * reach + 1):
            start, stop = row_slice(cell_of[i], row, ncx, ncy, cell_start, reach)
            for k in range(start, stop):
                j = order[k]
                if j == i:
                    continue
                dx = x[i, 0] - x[j, 0]
                dy = x[i, 1] - x[j, 1]
                if dx * dx + dy * dy < r2max:
                    counts[i] += 1
    return counts


def cell_list_pairs(x: np.ndarray, radius: float) -> set[tuple[int, int]]:
    """All pairs (i < j) closer than ``radius``, found with the cell list (for tests)."""
    lower = x.min(axis=0) - radius
    upper = x.max(axis=0) + radius
    grid = CellGrid.covering(lower, upper, radius, x.shape[0])
    grid.build(x)
    pairs = set()
    r2max = radius * radius
    for i in range(x.shape[0]):
        for row in range(2 * grid.reach + 1):
            start, stop = row_slice(grid.cell_of[i], row, grid.ncx, grid.ncy, grid.cell_start,
                                    grid.reach)
            for j in grid.order[start:stop]:
                if j > i and np.sum((x[i] - x[j]) ** 2) < r2max:
                    pairs.add((i, int(j)))
    return pairs


def brute_force_pairs(x: np.ndarray, radius: float) -> set[tuple[int, int]]:
    """All pairs (i < j) closer than ``radius`` from the full distance matrix."""
    d2 = np.sum((x[:, None, :] - x[None, :, :]) ** 2, axis=-1)
    i, j = np.nonzero(np.triu(d2 < radius * radius, k=1))
    return set(zip(i.tolist(), j.tolist()))
