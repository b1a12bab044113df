"""The cell-linked list finds exactly the pairs of the brute-force all-pair search."""

import numpy as np
import pytest

from sloshsph.neighbors import CellGrid, brute_force_pairs, cell_list_pairs, count_neighbours


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("radius", [0.03, 0.11])
def test_cell_list_equals_all_pairs_on_random_cloud(seed, radius):
    rng = np.random.default_rng(seed)
    x = rng.uniform(0, 1, size=(700, 2))
    x[:50] = rng.uniform(0.4, 0.45, size=(50, 2))  # a dense clump
    assert cell_list_pairs(x, radius) == brute_force_pairs(x, radius)


def test_points_outside_grid_are_clamped_not_lost():
    rng = np.random.default_rng(4)
    x = rng.uniform(-0.5, 1.5, size=(400, 2))
    radius = 0.1
    grid = CellGrid.covering((0.0, 0.0), (1.0, 1.0), radius, len(x))  # smaller than the cloud
    grid.build(x)
    counts = count_neighbours(x, radius, *grid.arrays())
    pairs = brute_force_pairs(x, radius)
    expected = np.zeros(len(x), int)
    for i, j in pairs:
        expected[i] += 1
        expected[j] += 1
    assert np.array_equal(counts, expected)


def test_single_cell_grid_is_all_pairs():
    rng = np.random.default_rng(5)
    x = rng.uniform(0, 1, size=(300, 2))
    grid = CellGrid.covering((0.0, 0.0), (1.0, 1.0), 0.05, len(x), single_cell=True)
    grid.build(x)
    assert grid.counts == (1, 1)
    counts = count_neighbours(x, 0.05, *grid.arrays())
    expected = np.zeros(len(x), int)
    for i, j in brute_force_pairs(x, 0.05):
        expected[i] += 1
        expected[j] += 1
    assert np.array_equal(counts, expected)


@pytest.mark.parametrize("count", [0, 1, 5, 65535, 3 * 65536 + 7, 2_000_001])
def test_blocked_prefix_sum_equals_cumsum(count):
    """The binning's parallel prefix sum (blocks of cells) against NumPy's serial cumsum:
    integer sums, so exactly equal; sizes below, at and across the block size."""
    from sloshsph.neighbors import _inclusive_scan

    a = np.random.default_rng(count).integers(0, 5, count + 1).astype(np.int32)
    expected = np.cumsum(a[:count]).astype(np.int32)
    last = a[count]
    _inclusive_scan(a, count)
    assert np.array_equal(a[:count], expected) and a[count] == last


def test_binning_is_a_stable_counting_sort_with_unsigned_indices():
    """``build`` equals NumPy's stable argsort of the cell numbers (exact: integers), and the
    particle and cell indices are unsigned, which lets the kernels index without Numba's
    negative-index wraparound (CellGrid.order; benchmarks/RESULTS.md, change 16)."""
    rng = np.random.default_rng(7)
    x = rng.uniform(-0.1, 1.1, size=(3000, 2))  # some outside the grid: clamped to its border
    grid = CellGrid.covering((0.0, 0.0), (1.0, 0.8), 0.05, x.shape[0])
    grid.build(x)
    (x0, y0), (ncx, ncy) = grid.origin, grid.counts
    cx = np.clip(np.floor((x[:, 0] - x0) / grid.size).astype(np.int64), 0, ncx - 1)
    cy = np.clip(np.floor((x[:, 1] - y0) / grid.size).astype(np.int64), 0, ncy - 1)
    cell = cx * ncy + cy  # numbered column by column
    np.testing.assert_array_equal(grid.cell_of, cell)
    np.testing.assert_array_equal(grid.order, np.argsort(cell, kind="stable"))
    starts = np.searchsorted(cell[grid.order], np.arange(ncx * ncy + 1))
    np.testing.assert_array_equal(grid.cell_start, starts)
    assert grid.order.dtype.kind == grid.cell_of.dtype.kind == "u"


@pytest.mark.parametrize("dim, radius", [(2, 0.1), (3, 0.1), (3, 0.018)], ids=["2d", "3d", "3d-large-grid"])
def test_the_binning_of_one_kind_is_the_full_binning_filtered(dim, radius):
    """``of_kind`` (what the walls' fluid reads walk) lists in each cell exactly the particles of
    that kind, in the full binning's order (exact: integers), and is rebuilt after each build;
    radius 0.018: 1.4·10⁶ cells, past PARALLEL_CELLS (the blocked prefix sum)."""
    rng = np.random.default_rng(dim)
    x = rng.uniform(-0.05, 1.05, size=(4000, dim))
    kind = rng.integers(0, 3, x.shape[0]).astype(np.int8)
    grid = CellGrid.covering((0.0,) * dim, (1.0,) * dim, radius, x.shape[0])
    for _ in range(2):
        grid.build(x)
        start, order = grid.of_kind(kind, 1)
        keep = kind[grid.order] == 1
        np.testing.assert_array_equal(order[:np.count_nonzero(kind == 1)], grid.order[keep])
        # each cell's count of that kind: the full binning's cells, counted
        cell_of_sorted = np.repeat(np.arange(grid.cell_start.shape[0] - 1), np.diff(grid.cell_start))
        counts = np.bincount(cell_of_sorted[keep], minlength=grid.cell_start.shape[0] - 1)
        np.testing.assert_array_equal(start, np.concatenate([[0], np.cumsum(counts)]))
        assert start.dtype == grid.cell_start.dtype and order.dtype == grid.order.dtype
        x = rng.uniform(-0.05, 1.05, size=x.shape)


def test_cell_numbering_in_three_dimensions():
    """The numbering is written for any dimension: in 3D cell (cx, cy, cz) is
    (cx·ny + cy)·nz + cz, the first axis slowest, and the binning still sorts stably."""
    rng = np.random.default_rng(8)
    x = rng.uniform(0.0, 1.0, size=(2000, 3))
    grid = CellGrid.covering((0.0, 0.0, 0.0), (1.0, 0.7, 0.5), 0.1, x.shape[0])
    grid.build(x)
    n = grid.counts
    c = np.clip(np.floor((x - np.array(grid.origin)) / grid.size).astype(np.int64), 0, np.array(n) - 1)
    cell = (c[:, 0] * n[1] + c[:, 1]) * n[2] + c[:, 2]
    np.testing.assert_array_equal(grid.cell_of, cell)
    np.testing.assert_array_equal(grid.order, np.argsort(cell, kind="stable"))
    assert grid.dim == 3 and len(grid.cell_start) == n[0] * n[1] * n[2] + 1


@pytest.mark.parametrize("seed", [0, 1])
@pytest.mark.parametrize("radius", [0.06, 0.17])
def test_cell_list_equals_all_pairs_in_three_dimensions(seed, radius):
    """The block traversal in 3D ((2·reach + 1)² slices along the last axis,
    ``neighbors.block_slice``) finds exactly the brute-force pairs, a dense clump included; and
    every particle's neighbour count agrees."""
    rng = np.random.default_rng(seed)
    x = rng.uniform(0, 1, size=(1500, 3)) * np.array([1.0, 0.6, 0.8])
    x[:80] = rng.uniform(0.3, 0.36, size=(80, 3))
    pairs = cell_list_pairs(x, radius)
    assert pairs == brute_force_pairs(x, radius) and len(pairs) > 1000
    grid = CellGrid.covering(x.min(0) - radius, x.max(0) + radius, radius, len(x))
    grid.build(x)
    counts = count_neighbours(x, radius, grid.cell_of, grid.cell_start, grid.order, grid.counts, grid.reach)
    expected = np.zeros(len(x), int)
    for i, j in pairs:
        expected[i] += 1
        expected[j] += 1
    np.testing.assert_array_equal(counts, expected)
