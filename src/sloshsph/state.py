"""Particle state: flat arrays, one per property.

Fluid and wall particles share the arrays; ``kind`` tells them apart.  Arrays are permuted
together, in place, when the particles are re-sorted by cell (see :meth:`Particles.permute`),
and ``pid`` keeps each particle's original index so outputs can be written in a stable order.
An array of length 0 stands for one the case does not need (``v_slide`` without a sliding
lid, the engine's XSPH correction without XSPH, …): permutations pass it by.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from enum import IntEnum

import numpy as np
from numba import njit


class Kind(IntEnum):
    FLUID = 0
    WALL = 1


FLUID = int(Kind.FLUID)
WALL = int(Kind.WALL)


def space(dim: int) -> tuple:
    """A tuple of ``dim`` zeros: kernels written for any dimension take it (or the grid's cell
    counts) to learn the dimension at compile time (:mod:`sloshsph.vectors`)."""
    return (0,) * int(dim)


@dataclass
class Particles:
    """All particles of a simulation: N particles in ``dim`` dimensions (SI units).

    Attributes
    ----------
    x : (N, dim) float64
        Position [m] in the inertial (laboratory) frame.
    v : (N, dim) float64
        Velocity [m/s]; for wall particles the prescribed wall velocity.
    rho : (N,) float64
        Density [kg/m³].
    p : (N,) float64
        Pressure [Pa] from the equation of state.
    m : (N,) float64
        Mass [kg] (in 2D per metre of depth).
    h : (N,) float64
        Smoothing length [m].
    kind : (N,) int8
        :class:`Kind` of each particle.
    x_tank : (N, dim) or (0, dim) float64
        Position in the tank frame at t = 0 [m], from which wall particles are placed (emptied
        after t = 0 when the tank does not move).
    pid : (N,) int32
        Original index, unchanged by re-sorting.
    body : (N,) int16
        Solid a wall particle belongs to: 0 the tank, k + 1 baffle k; −1 for fluid.
    v_slide : (N, dim) or (0, dim) float64
        Velocity relative to the tank, tank frame [m/s]: a sliding lid's, or a fluid particle's
        initial velocity (used at t = 0; emptied after it when no wall slides).
    ghost : (N, dim) or (0, dim) float64
        Offset x_g − x of each wall particle's ghost node across the wall surface, tank frame [m]
        (zero for fluid); only for ``sph.boundary = "mdbc"`` (:mod:`sloshsph.boundaries.mdbc`).
    """

    x: np.ndarray
    v: np.ndarray
    rho: np.ndarray
    p: np.ndarray
    m: np.ndarray
    h: np.ndarray
    kind: np.ndarray
    x_tank: np.ndarray
    pid: np.ndarray
    body: np.ndarray
    v_slide: np.ndarray
    ghost: np.ndarray

    @property
    def n(self) -> int:
        return self.rho.size

    @property
    def dim(self) -> int:
        """Dimension of the space (2 or 3), read from the positions."""
        return int(self.x.shape[1])

    @property
    def n_fluid(self) -> int:
        return int(np.count_nonzero(self.kind == FLUID))

    @property
    def n_wall(self) -> int:
        return int(np.count_nonzero(self.kind == WALL))

    def arrays(self) -> list[np.ndarray]:
        return [getattr(self, f.name) for f in fields(self)]

    def keep(self, indices: np.ndarray) -> None:
        """Keep only the particles ``indices`` (sorted), in that order (new arrays)."""
        for f in fields(self):
            a = getattr(self, f.name)
            if len(a):
                setattr(self, f.name, np.ascontiguousarray(a[indices]))

    def in_original_order(self, array: np.ndarray) -> np.ndarray:
        """``array`` (per particle, current order) rearranged by original index."""
        out = np.empty_like(array)
        out[self.pid] = array
        return out


def permute_in_place(arrays: list[np.ndarray], order: np.ndarray) -> None:
    """Reorder every array of ``arrays`` (first axis N, C-contiguous) so that ``new[k] =
    old[order[k]]``, in place: no copy of any array, one byte per particle of bookkeeping.
    Length-0 arrays (absent ones, see the module docstring) are passed by.

    The permutation is split into its cycles once (:func:`_cycle_leaders`); each array is
    then moved along every cycle with one element in hand (:func:`_permute_rows`).  After
    the first sort a re-sort moves particles only a few places, so the cycles are short and
    the accesses local."""
    n = order.size
    mark = np.empty(n, np.uint8)
    if not _cycle_leaders(order, mark):
        raise ValueError("permute_in_place: order is not a permutation of 0 … N − 1")
    for a in arrays:
        if not len(a):
            continue
        if a.shape[0] != n or not a.flags.c_contiguous:
            raise ValueError(f"permute_in_place: array of shape {a.shape} for {n} particles")
        _permute_rows(a.reshape(n, -1), order, mark)


@njit(cache=True)
def _cycle_leaders(order, mark):
    """mark[k] = 2 for the first element of each cycle of ``order``, 1 for the others; False
    when ``order`` is not a permutation (an index out of range, or one seen twice)."""
    n = order.size
    mark[:] = 0
    for k in range(n):
        if mark[k]:
            continue
        mark[k] = 2
        j = order[k]
        while j != k:
            if j < 0 or j >= n or mark[j]:
                return False
            mark[j] = 1
            j = order[j]
    return True


@njit(cache=True)
def _permute_rows(a, order, mark):
    """``a[k] = a_old[order[k]]`` along each cycle (leaders in ``mark``), column by column."""
    for col in range(a.shape[1]):
        for k in range(order.size):
            if mark[k] != 2:
                continue
            held = a[k, col]
            j = k
            src = order[j]
            while src != k:
                a[j, col] = a[src, col]
                j = src
                src = order[j]
            a[j, col] = held
