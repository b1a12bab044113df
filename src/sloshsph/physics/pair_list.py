"""A Verlet pair list with a skin: the pairs the production loop visits, found once and kept for
several steps (Verlet 1967; Allen & Tildesley 1987 §5.3.1).

Each particle keeps the partners of its forward half-block (each pair once) within R + skin at
the build, R the support radius; the list holds every pair within R while twice the largest
displacement since the build is below the skin.  Wall–wall pairs are left out.  The list has
its own grid, binned at the build positions, whose strips the pair loop walks
(:func:`sloshsph.physics.rates.compute_rates`), so the colouring stays race free however the
particles move.  It is a pure function of the build positions, kinds, grid and skin, so a
resumed run rebuilds it bitwise (:meth:`PairList.state`).  Why a list (the cells' candidates
in 3D): the docs' performance page.
"""

from __future__ import annotations

import numpy as np
from numba import get_num_threads, njit, prange  # get_num_threads: in Python (in a kernel it defeats the cache)

from ..neighbors import INDEX_DTYPE, CellGrid, forward_slice, forward_slices, slab_cells
from ..state import FLUID
from ..vectors import row, vdot, vsub

PAIR_LIST_SKIN = 0.1  # the skin of a 3D run's list by default, a fraction of the support radius (benchmarks/RESULTS.md)
BUILD_BLOCK = 512  # particles per block of the build's loops


@njit(cache=True, inline="always")
def _dealt_block(b, blocks, threads):
    """The block that position ``b`` of a ``prange`` over ``blocks`` blocks stands for: blocks t,
    t + T, t + 2T, … for t = 0 … T − 1 (T threads), a bijection of 0 … blocks − 1.  A prange gives
    each thread a run of consecutive positions, so each thread gets every T-th block of the sorted
    order rather than one contiguous part of it, whose cost varies with where the water is
    (measured: the docs' performance page, "Pair list").  Any bijection gives the same list.
    """
    per = blocks // threads
    extra = blocks % threads  # the groups t < extra hold one block more
    if b < extra * (per + 1):
        t, k = b // (per + 1), b % (per + 1)
    else:
        t, k = extra + (b - extra * (per + 1)) // per, (b - extra * (per + 1)) % per
    return k * threads + t


@njit(cache=True, parallel=True)
def _build_pass(x, kind, cell_of, cell_start, order, like, reach, cutoff2, counts, start, out, write, threads):
    """One pass of a build over the particles in ``order``'s blocks, dealt for ``threads``
    threads: without ``write``, ``counts[k]`` = the partners within the cutoff of the particle
    at position k of ``order``; with it, those partners stored from ``out[start[k]]`` on."""
    n = x.shape[0]
    slab = slab_cells(like)
    blocks = (n + BUILD_BLOCK - 1) // BUILD_BLOCK
    for b in prange(blocks):
        first = _dealt_block(b, blocks, threads) * BUILD_BLOCK
        for ki in range(first, min(n, first + BUILD_BLOCK)):
            i = order[ki]
            cell = cell_of[i]
            found = _partners(i, ki, cell // slab, cell % slab, x, kind, cell_start, order, like, reach, cutoff2,
                              out, start[ki] if write else 0, write)
            if not write:
                counts[ki] = found


@njit(cache=True, inline="always")
def _partners(i, ki, c0, within, x, kind, cell_start, order, like, reach, cutoff2, out, at, write):
    """Walk the forward half-block of particle ``i`` (position ``ki`` of ``order``) as the pair
    loop does, counting its partners within the cutoff and, with ``write``, storing them from
    ``out[at]`` on, in the walk's order.  Returns their number."""
    fluid_i = kind[i] == FLUID
    x_i = row(x, i, like)
    count = 0
    for part in range(forward_slices(like, reach)):
        lo, hi = forward_slice(c0, within, ki + 1, part, like, cell_start, reach)
        for kk in range(lo, hi):
            j = order[kk]
            if not fluid_i and kind[j] != FLUID:
                continue
            d = vsub(x_i, row(x, j, like))
            if vdot(d, d) < cutoff2:
                if write:
                    out[at + count] = j
                count += 1
    return count


@njit(cache=True, parallel=True, fastmath=True)
def _largest_move2(x, x0):
    """max_i |x_i − x0_i|² (0 for no particles)."""
    n = x.shape[0]
    dim = x.shape[1]
    best = 0.0
    for i in prange(n):
        s = 0.0
        for d in range(dim):
            e = x[i, d] - x0[i, d]
            s += e * e
        best = max(best, s)
    return best


class PairList:
    """The production loop's pairs within ``radius + skin`` [m] at the last build.

    Attributes
    ----------
    grid : CellGrid
        The list's own grid (cells of edge (radius + skin)/reach), binned at ``x_build``; the pair
        loop walks its strips and its ``order``.
    start : (N + 1,) int64
        ``pairs[start[k]:start[k+1]]`` are the partners of particle ``grid.order[k]``.
    pairs : (M,) uint32
        Partner indices.
    x_build : (N, dim) float
        Positions at the build.
    builds : int
        Builds so far (a diagnostic: the benchmark reports the steps per build).
    """

    def __init__(self, radius: float, skin: float):
        self.radius = float(radius)
        self.skin = float(skin)
        self.grid: CellGrid | None = None
        self.start = np.zeros(1, np.int64)
        self.pairs = np.zeros(0, INDEX_DTYPE)
        self._buffer = self.pairs
        self.x_build = np.zeros((0, 0))
        self.box = ([], [])
        self.builds = 0

    def invalidate(self) -> None:
        """Drop the list (the particles were permuted or replaced): the next
        :meth:`valid_for` is False."""
        self.grid = None

    def valid_for(self, x: np.ndarray) -> bool:
        """Whether the list still holds every pair within ``radius`` of the positions ``x``: the
        same particles, and no two closer by more than the skin since the build (each moved by
        less than half of it)."""
        if self.grid is None or self.x_build.shape != x.shape:
            return False
        return 4.0 * _largest_move2(x, self.x_build) < self.skin * self.skin

    def build(self, x: np.ndarray, kind: np.ndarray, lower, upper, reach: int) -> None:
        """Find the pairs at the positions ``x`` on a grid over the box ``lower``–``upper``."""
        cutoff = self.radius + self.skin
        grid = CellGrid.covering(lower, upper, cutoff, x.shape[0], reach=reach)
        grid.build(x)
        cell_of, cell_start, order, like, reach = grid.arrays()
        counts = np.empty(x.shape[0], np.int64)
        threads = get_num_threads()
        # the counting pass: neither start nor out is read or written (counts stands in for both)
        _build_pass(x, kind, cell_of, cell_start, order, like, reach, cutoff * cutoff, counts, counts, counts,
                    False, threads)
        start = np.zeros(x.shape[0] + 1, np.int64)
        np.cumsum(counts, out=start[1:])
        total = int(start[-1])
        if self._buffer.shape[0] < total:  # room for a list 10 % longer: no new array at every build
            self._buffer = np.empty(total + total // 10, INDEX_DTYPE)
        pairs = self._buffer[:total]
        _build_pass(x, kind, cell_of, cell_start, order, like, reach, cutoff * cutoff, counts, start, pairs, True,
                    threads)
        self.grid, self.start, self.pairs = grid, start, pairs
        self.box = ([float(v) for v in lower], [float(v) for v in upper])
        if self.x_build.shape == x.shape:
            self.x_build[:] = x
        else:
            self.x_build = x.copy()
        self.builds += 1

    def state(self) -> tuple[dict, np.ndarray]:
        """What a checkpoint keeps to rebuild this list (:meth:`build` with them gives it to
        the last bit): the grid's box and reach, and the build positions."""
        return {"lower": self.box[0], "upper": self.box[1], "reach": self.grid.reach}, self.x_build
