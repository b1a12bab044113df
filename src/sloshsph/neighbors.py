"""Neighbour search: a cell-linked list (the default) and the all-pair search of the thesis.

The cell list bins particles into square (in 3D cubic) cells of edge ``support radius /
reach``, so that every neighbour of a particle lies in the (2·reach + 1)^dim block of cells
around its own (Monaghan & Lattanzio 1985; Liu & Liu 2003 §4.4).  The numbering and binning
are written for any dimension; :func:`row_slice`, the block's traversal in slices of
consecutive cells, is the 2D grid's (a 3D grid adds its own).  Binning is a counting sort: ``order``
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
from numba import njit, prange, types
from numba.extending import overload

from .vectors import row, vdot, vsub

INDEX_DTYPE = np.uint32  # particle and cell indices of the cell list: see CellGrid.order


@dataclass
class CellGrid:
    """A uniform grid of square (cubic) cells in ``dim`` dimensions.

    Cells are numbered with the first axis slowest (2D: ``cx·ncy + cy``), so the cells of one grid
    column are consecutive, which the pair loop's strips rely on.

    Attributes
    ----------
    origin : (dim,) tuple of float
        Lower corner [m].
    size : float
        Cell edge [m]: the largest support radius / ``reach``.
    counts : (dim,) tuple of int
        Number of cells along each axis.
    reach : int
        Cells searched on each side (reach 2: a 5 × 5 block of half-size cells, fewer candidates
        than 3 × 3).
    cell_start : (prod(counts) + 1,) int32
        Start of each cell's slice of ``order``.
    order : (N,) uint32
        Particle indices sorted by cell; unsigned so that Numba indexes without its
        negative-index wraparound (see the docs' performance page).
    cell_of : (N,) uint32
        Cell index of each particle (unsigned for the same reason).
    """

    origin: tuple
    size: float
    counts: tuple
    reach: int
    cell_start: np.ndarray
    order: np.ndarray
    cell_of: np.ndarray
    kind_start: np.ndarray | None = None  # the cells of one kind of particle (:meth:`of_kind`)
    kind_order: np.ndarray | None = None

    @classmethod
    def covering(cls, lower, upper, radius: float, n: int, single_cell: bool = False,
                 reach: int = 2) -> "CellGrid":
        """A grid over the box ``lower``–``upper`` [m] (one corner per axis) for neighbours
        within ``radius``; ``single_cell``: one cell holding everything (the all-pair search)."""
        lower = [float(v) for v in lower]
        upper = [float(v) for v in upper]
        if single_cell:
            reach = 1
            size = max(*(u - lo for lo, u in zip(lower, upper)), radius)
            counts = tuple(1 for _ in lower)
        else:
            size = radius / reach
            counts = tuple(max(1, int(np.ceil((u - lo) / size))) for lo, u in zip(lower, upper))
        cells = int(np.prod(counts))
        return cls(tuple(lower), float(size), counts, reach, np.zeros(cells + 1, np.int32),
                   np.zeros(n, INDEX_DTYPE), np.zeros(n, INDEX_DTYPE))

    @property
    def dim(self) -> int:
        return len(self.counts)

    @property
    def lower(self) -> np.ndarray:
        """The grid's lower corner [m]."""
        return np.asarray(self.origin, float)

    @property
    def upper(self) -> np.ndarray:
        """The grid's upper corner [m]."""
        return self.lower + self.size * np.asarray(self.counts, float)

    def covers(self, lower, upper) -> bool:
        """Whether the box ``lower``–``upper`` lies inside the grid."""
        return bool(np.all(np.asarray(lower) >= self.lower) and np.all(np.asarray(upper) <= self.upper))

    def build(self, x: np.ndarray) -> None:
        """Bin the positions ``x`` (N, dim) into the cells."""
        if self.order.size != x.shape[0]:
            self.order = np.zeros(x.shape[0], INDEX_DTYPE)
            self.cell_of = np.zeros(x.shape[0], INDEX_DTYPE)
        bin_particles(x, self.origin, 1.0 / self.size, self.counts, self.cell_of, self.cell_start, self.order)

    def of_kind(self, kind: np.ndarray, value: int) -> tuple[np.ndarray, np.ndarray]:
        """``(cell_start, order)`` of the particles whose ``kind`` is ``value`` alone, in the
        same cells and, within each cell, the same order as the full grid's (so a loop over
        them sums in the order the full grid's loop with a kind test does, to the last bit);
        rebuilt from the current binning at each call.  The wall treatments that read the fluid
        around each wall particle (Adami's extrapolation, mDBC's ghost nodes) walk these: the
        wall particles a full cell walk would visit and skip are most of the candidates near
        a wall (three layers of them), and a dry wall particle's block then holds no one."""
        cells = self.cell_start.shape[0]
        if self.kind_start is None or self.kind_start.shape[0] != cells:
            self.kind_start = np.zeros(cells, np.int32)
        if self.kind_order is None or self.kind_order.shape[0] != self.order.shape[0]:
            self.kind_order = np.zeros(self.order.shape[0], INDEX_DTYPE)
        select_kind(kind, value, self.cell_start, self.order, self.kind_start, self.kind_order)
        return self.kind_start, self.kind_order

    def arrays(self):
        """The arguments the Numba pair loops take, in their order: ``cell_of``,
        ``cell_start``, ``order``, the cell counts (whose length tells the loops the
        dimension) and ``reach``."""
        return (self.cell_of, self.cell_start, self.order, self.counts, self.reach)


PARALLEL_CELLS = 1 << 20  # grids with at least this many cells zero and scan them in parallel


@njit(cache=True, inline="always")
def cell_index(point, origin, inv_size, counts):
    """Cell of a point (a tuple, one coordinate per axis), clamped to the grid: particles
    outside the grid are binned into its border cells, which keeps every interaction (the
    distance test decides) at the price of a longer loop for strays."""
    cell = 0
    for d in range(len(counts)):
        c = int((point[d] - origin[d]) * inv_size)
        c = min(max(c, 0), counts[d] - 1)
        cell = cell * counts[d] + c
    return cell


@njit(cache=True, parallel=True)
def bin_particles(x, origin, inv_size, counts, cell_of, cell_start, order):
    """Counting sort of particles into cells (stable: by index within a cell), cells numbered
    as :class:`CellGrid` says (first axis slowest).

    The cell of every particle is computed in parallel; one serial pass counts; the prefix
    sum that turns the counts into the end of each cell runs in parallel blocks of cells on
    grids of ≥ PARALLEL_CELLS cells (a large, mostly empty tank has several cells per
    particle, and this pass over them was the binning's largest part at 4·10⁶ particles);
    placing the particles in reverse order then moves each cell's end back to its start (no
    second pass over the cells)."""
    n = x.shape[0]
    ncells = 1
    for d in range(len(counts)):
        ncells *= counts[d]
    large = ncells >= PARALLEL_CELLS  # below: a parallel region costs more than it saves
    if large:
        for c in prange(ncells):
            cell_start[c] = 0
    else:
        cell_start[:] = 0
    for i in prange(n):
        cell_of[i] = cell_index(row(x, i, counts), origin, inv_size, counts)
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
def select_kind(kind, value, cell_start, order, kind_start, kind_order):
    """The binning of the particles with ``kind == value`` alone (:meth:`CellGrid.of_kind`):
    ``kind_start``/``kind_order`` as ``cell_start``/``order``, each cell's particles in the
    full grid's order.  Each cell counts its own in parallel, a prefix sum (in parallel
    blocks on large grids, as :func:`bin_particles`) turns the counts into starts, and each
    cell copies its own."""
    ncells = cell_start.shape[0] - 1
    for c in prange(ncells):
        count = 0
        for k in range(cell_start[c], cell_start[c + 1]):
            if kind[order[k]] == value:
                count += 1
        kind_start[c + 1] = count
    kind_start[0] = 0
    if ncells >= PARALLEL_CELLS:
        _inclusive_scan(kind_start[1:], ncells)
    else:
        for c in range(ncells):
            kind_start[c + 1] += kind_start[c]
    for c in prange(ncells):
        slot = kind_start[c]
        for k in range(cell_start[c], cell_start[c + 1]):
            j = order[k]
            if kind[j] == value:
                kind_order[slot] = j
                slot += 1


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
def row_slice(cell, slot, ncx, ncy, cell_start, reach):
    """``(start, stop)`` slice of ``order`` for slice ``slot`` (0 … 2·reach) of the block of
    (2·reach + 1)² cells around ``cell``: the cells of block column ``slot``.  Cells are numbered
    column by column (``cx·ncy + cy``), so the cells of one grid column are consecutive and
    each block column is one slice; columns outside the grid give an empty slice.  Returns
    scalars (no allocation in hot loops).
    """
    cy = cell % ncy
    col = cell // ncy - reach + slot
    if col < 0 or col >= ncx:
        return 0, 0
    lo_y = max(cy - reach, 0)
    hi_y = min(cy + reach, ncy - 1)
    return cell_start[col * ncy + lo_y], cell_start[col * ncy + hi_y + 1]


def block_slices(like, reach):
    """Number of slices of the block of (2·reach + 1)^dim cells around a cell: (2·reach + 1)
    in 2D (block columns), (2·reach + 1)² in 3D (block rows along the last axis)."""
    side = 2 * reach + 1
    return side * side if len(like) == 3 else side


def block_slice(cell, slot, like, cell_start, reach):
    """``(start, stop)`` slice of ``order`` for slice ``slot`` (0 … :func:`block_slices` − 1) of
    the block of cells around ``cell``, in the grid's dimension (``like``: its cell counts).
    Cells are numbered with the last axis fastest, so the block's cells along the last axis
    are consecutive and each is one slice: in 2D :func:`row_slice`; in 3D slot =
    s0·(2·reach + 1) + s1 picks the offsets (s0 − reach, s1 − reach) on the first two axes.
    Slices outside the grid are empty.  Returns scalars (no allocation in hot loops).  In
    kernels the dimension selects the code at compile time (the overloads below)."""
    if len(like) == 3:
        return _block_slice_3d(cell, slot, like[0], like[1], like[2], cell_start, reach)
    return row_slice(cell, slot, like[0], like[1], cell_start, reach)


@njit(cache=True, inline="always")
def _block_slice_3d(cell, slot, n0, n1, n2, cell_start, reach):
    side = 2 * reach + 1
    c2 = cell % n2
    c01 = cell // n2
    c0 = c01 // n1 - reach + slot // side
    c1 = c01 % n1 - reach + slot % side
    if c0 < 0 or c0 >= n0 or c1 < 0 or c1 >= n1:
        return 0, 0
    base = (c0 * n1 + c1) * n2
    return cell_start[base + max(c2 - reach, 0)], cell_start[base + min(c2 + reach, n2 - 1) + 1]


def _length(t):
    return t.count if isinstance(t, types.UniTuple) else None


@overload(block_slices, inline="always")
def _block_slices(like, reach):
    if _length(like) == 3:
        return lambda like, reach: (2 * reach + 1) * (2 * reach + 1)
    if _length(like) == 2:
        return lambda like, reach: 2 * reach + 1
    return None


@overload(block_slice)
def _block_slice(cell, slot, like, cell_start, reach):
    if _length(like) == 3:
        return lambda cell, slot, like, cell_start, reach: _block_slice_3d(cell, slot, like[0], like[1], like[2],
                                                                          cell_start, reach)
    if _length(like) == 2:
        return lambda cell, slot, like, cell_start, reach: row_slice(cell, slot, like[0], like[1], cell_start,
                                                                    reach)
    return None


def forward_slices(like, reach):
    """Number of slices of the forward half of the block around a cell (the pair loop's
    each-pair-once traversal, :func:`forward_slice`): 1 + reach in 2D, 1 + reach + reach·(2·reach + 1)
    in 3D."""
    if len(like) == 3:
        return 1 + reach + reach * (2 * reach + 1)
    return 1 + reach


def forward_slice(c0, within, first, part, like, cell_start, reach):
    """``(start, stop)`` slice of ``order`` for slice ``part`` of the forward half of the block
    of cells around the cell ``within`` of slab ``c0`` (its number is c0·(cells per slab) +
    within; in 2D ``within`` is cy), for the particle at position ``first − 1`` of ``order``: the cells
    after ``cell`` in the numbering (last axis fastest) that lie in its block, so that each pair
    of the block is met once, from its particle earlier in that order.

    2D (cells cx·ncy + cy): part 0 is the rest of the own cell with the cells above it in the own
    column (from ``first``), part k ≥ 1 the block's part of column cx + k.  3D: part 0 the rest
    of the own cell with the cells after it along the last axis; parts 1 … reach the block's
    part of the rows c1 + 1 … c1 + reach of the own slab c0; the next reach·(2·reach + 1) parts
    the block's rows of the slabs c0 + 1 … c0 + reach.  Slices outside the grid are empty."""
    if len(like) == 3:
        return _forward_slice_3d(c0, within, first, part, like[0], like[1], like[2], cell_start, reach)
    return _forward_slice_2d(c0, within, first, part, like[0], like[1], cell_start, reach)


@njit(cache=True, inline="always")
def _forward_slice_2d(cx, cy, first, part, ncx, ncy, cell_start, reach):
    if part == 0:
        return first, cell_start[cx * ncy + min(cy + reach, ncy - 1) + 1]
    col = cx + part
    if col >= ncx:
        return 0, 0
    return cell_start[col * ncy + max(cy - reach, 0)], cell_start[col * ncy + min(cy + reach, ncy - 1) + 1]


@njit(cache=True, inline="always")
def _forward_slice_3d(c0, within, first, part, n0, n1, n2, cell_start, reach):
    c2 = within % n2
    c1 = within // n2
    c01 = c0 * n1 + c1
    lo2 = max(c2 - reach, 0)
    hi2 = min(c2 + reach, n2 - 1) + 1
    if part == 0:
        return first, cell_start[c01 * n2 + hi2]
    if part <= reach:
        r1 = c1 + part
        if r1 >= n1:
            return 0, 0
        return cell_start[(c0 * n1 + r1) * n2 + lo2], cell_start[(c0 * n1 + r1) * n2 + hi2]
    q = part - reach - 1
    side = 2 * reach + 1
    s0 = c0 + 1 + q // side
    r1 = c1 - reach + q % side
    if s0 >= n0 or r1 < 0 or r1 >= n1:
        return 0, 0
    return cell_start[(s0 * n1 + r1) * n2 + lo2], cell_start[(s0 * n1 + r1) * n2 + hi2]


@overload(forward_slices, inline="always")
def _forward_slices(like, reach):
    if _length(like) == 3:
        return lambda like, reach: 1 + reach + reach * (2 * reach + 1)
    if _length(like) == 2:
        return lambda like, reach: 1 + reach
    return None


@overload(forward_slice)
def _forward_slice(c0, within, first, part, like, cell_start, reach):
    if _length(like) == 3:
        return lambda c0, within, first, part, like, cell_start, reach: _forward_slice_3d(
            c0, within, first, part, like[0], like[1], like[2], cell_start, reach)
    if _length(like) == 2:
        return lambda c0, within, first, part, like, cell_start, reach: _forward_slice_2d(
            c0, within, first, part, like[0], like[1], cell_start, reach)
    return None


def slab_cells(like):
    """Cells in one slab of the first axis (all cells with the same c0): the pair loop's strips
    are runs of slabs."""
    count = 1
    for n in like[1:]:
        count *= n
    return count


@overload(slab_cells, inline="always")
def _slab_cells(like):
    if _length(like) == 3:
        return lambda like: like[1] * like[2]
    if _length(like) == 2:
        return lambda like: like[1]
    return None


@njit(cache=True)
def count_neighbours(x, radius, cell_of, cell_start, order, counts, reach):
    """Number of particles within ``radius`` of each particle (itself excluded)."""
    n = x.shape[0]
    found = np.zeros(n, np.int64)
    r2max = radius * radius
    for i in range(n):
        x_i = row(x, i, counts)
        for part in range(block_slices(counts, reach)):
            start, stop = block_slice(cell_of[i], part, counts, cell_start, reach)
            for k in range(start, stop):
                j = order[k]
                if j == i:
                    continue
                xij = vsub(x_i, row(x, j, counts))
                if vdot(xij, xij) < r2max:
                    found[i] += 1
    return found


def cell_list_pairs(x: np.ndarray, radius: float) -> set[tuple[int, int]]:
    """All pairs (i < j) closer than ``radius``, found with the cell list (for tests)."""
    lower = x.min(axis=0) - radius
    upper = x.max(axis=0) + radius
    grid = CellGrid.covering(lower, upper, radius, x.shape[0])
    grid.build(x)
    pairs = set()
    r2max = radius * radius
    for i in range(x.shape[0]):
        for part in range(block_slices(grid.counts, grid.reach)):
            start, stop = block_slice(grid.cell_of[i], part, grid.counts, grid.cell_start, grid.reach)
            for j in grid.order[start:stop]:
                if j > i and np.sum((x[i] - x[j]) ** 2) < r2max:
                    pairs.add((i, int(j)))
    return pairs


def brute_force_pairs(x: np.ndarray, radius: float) -> set[tuple[int, int]]:
    """All pairs (i < j) closer than ``radius`` from the full distance matrix."""
    d2 = np.sum((x[:, None, :] - x[None, :, :]) ** 2, axis=-1)
    i, j = np.nonzero(np.triu(d2 < radius * radius, k=1))
    return set(zip(i.tolist(), j.tolist()))
