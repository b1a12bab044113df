"""Small vectors of the space's dimension as tuples, for kernels written once for 2D and 3D.

A vector is a tuple of floats: ``(x, y)`` in 2D, ``(x, y, z)`` in 3D.  Inside a Numba kernel
the tuple's length is part of its type, so every function here compiles to straight-line code
for that length (no loop, no allocation): ``vdot((dx, dy), (dx, dy))`` is ``dx*dx + dy*dy``,
the same operations in the same order as the scalar code it replaces.  A kernel learns the
dimension from a tuple it is given (``like``: the grid's cell counts, one per axis, or
:func:`sloshsph.state.space`) and reads particle ``index``'s row of an (N, dim) array with
:func:`row`.

Each function is also plain Python (used outside kernels, e.g. by tests); Numba compiles the
overloads below in its place.  The arithmetic is inlined in Numba's IR; the functions that
take a row index (``row``, ``set_row``, ``add_row``, ``sub_row``) are left to LLVM to inline,
because Numba's parfor pass refuses an IR-inlined function that binds a ``prange`` index to
its parameter ("overwrite of parallel loop index").
"""

from __future__ import annotations

from numba import types
from numba.extending import overload


def row(array, index, like):
    """``array[index, :]`` as a vector of ``len(like)`` components."""
    return tuple(float(array[index, d]) for d in range(len(like)))


def vzero(like):
    """The zero vector of ``len(like)`` components."""
    return tuple(0.0 for _ in like)


def vadd(first, second):
    """first + second."""
    return tuple(p + q for p, q in zip(first, second))


def vsub(first, second):
    """first − second."""
    return tuple(p - q for p, q in zip(first, second))


def vscale(factor, vec):
    """factor·vec (the scalar first: ``factor*vec[d]`` for each component)."""
    return tuple(factor * p for p in vec)


def vdiv(vec, divisor):
    """vec/divisor (each component divided, not multiplied by 1/divisor)."""
    return tuple(p / divisor for p in vec)


def vdot(first, second):
    """first·second, summed from the first component to the last."""
    total = first[0] * second[0]
    for p, q in zip(first[1:], second[1:]):
        total = total + p * q
    return total


def add_row(array, index, vec):
    """``array[index, :] += vec`` (component by component)."""
    for d, value in enumerate(vec):
        array[index, d] += value


def sub_row(array, index, vec):
    """``array[index, :] -= vec``."""
    for d, value in enumerate(vec):
        array[index, d] -= value


def set_row(array, index, vec):
    """``array[index, :] = vec``."""
    for d, value in enumerate(vec):
        array[index, d] = value


def matvec_row(array, index, offset, vec):
    """M·vec, M the d×d matrix stored row by row in ``array[index, offset:offset + d²]``
    (d = ``len(vec)``)."""
    d = len(vec)
    return tuple(sum(float(array[index, offset + a * d + b]) * vec[b] for b in range(d)) for a in range(d))


def _count(t) -> int | None:
    return t.count if isinstance(t, types.UniTuple) else None


@overload(row)
def _row(array, index, like):
    n = _count(like)
    if n == 2:
        return lambda array, index, like: (array[index, 0], array[index, 1])
    if n == 3:
        return lambda array, index, like: (array[index, 0], array[index, 1], array[index, 2])
    return None


@overload(vzero, inline="always")
def _vzero(like):
    n = _count(like)
    if n == 2:
        return lambda like: (0.0, 0.0)
    if n == 3:
        return lambda like: (0.0, 0.0, 0.0)
    return None


@overload(vadd, inline="always")
def _vadd(first, second):
    n = _count(first)
    if n == 2 and _count(second) == 2:
        return lambda first, second: (first[0] + second[0], first[1] + second[1])
    if n == 3 and _count(second) == 3:
        return lambda first, second: (first[0] + second[0], first[1] + second[1], first[2] + second[2])
    return None


@overload(vsub, inline="always")
def _vsub(first, second):
    n = _count(first)
    if n == 2 and _count(second) == 2:
        return lambda first, second: (first[0] - second[0], first[1] - second[1])
    if n == 3 and _count(second) == 3:
        return lambda first, second: (first[0] - second[0], first[1] - second[1], first[2] - second[2])
    return None


@overload(vscale, inline="always")
def _vscale(factor, vec):
    n = _count(vec)
    if n == 2:
        return lambda factor, vec: (factor * vec[0], factor * vec[1])
    if n == 3:
        return lambda factor, vec: (factor * vec[0], factor * vec[1], factor * vec[2])
    return None


@overload(vdiv, inline="always")
def _vdiv(vec, divisor):
    n = _count(vec)
    if n == 2:
        return lambda vec, divisor: (vec[0] / divisor, vec[1] / divisor)
    if n == 3:
        return lambda vec, divisor: (vec[0] / divisor, vec[1] / divisor, vec[2] / divisor)
    return None


@overload(vdot, inline="always")
def _vdot(first, second):
    n = _count(first)
    if n == 2 and _count(second) == 2:
        return lambda first, second: first[0] * second[0] + first[1] * second[1]
    if n == 3 and _count(second) == 3:
        return lambda first, second: first[0] * second[0] + first[1] * second[1] + first[2] * second[2]
    return None


@overload(add_row)
def _add_row(array, index, vec):
    n = _count(vec)
    if n == 2:
        def add2(array, index, vec):
            array[index, 0] += vec[0]
            array[index, 1] += vec[1]
        return add2
    if n == 3:
        def add3(array, index, vec):
            array[index, 0] += vec[0]
            array[index, 1] += vec[1]
            array[index, 2] += vec[2]
        return add3
    return None


@overload(sub_row)
def _sub_row(array, index, vec):
    n = _count(vec)
    if n == 2:
        def sub2(array, index, vec):
            array[index, 0] -= vec[0]
            array[index, 1] -= vec[1]
        return sub2
    if n == 3:
        def sub3(array, index, vec):
            array[index, 0] -= vec[0]
            array[index, 1] -= vec[1]
            array[index, 2] -= vec[2]
        return sub3
    return None


@overload(set_row)
def _set_row(array, index, vec):
    n = _count(vec)
    if n == 2:
        def set2(array, index, vec):
            array[index, 0] = vec[0]
            array[index, 1] = vec[1]
        return set2
    if n == 3:
        def set3(array, index, vec):
            array[index, 0] = vec[0]
            array[index, 1] = vec[1]
            array[index, 2] = vec[2]
        return set3
    return None



@overload(matvec_row)
def _matvec_row(array, index, offset, vec):
    n = _count(vec)
    if n == 2:
        def mv2(array, index, offset, vec):
            return (array[index, offset] * vec[0] + array[index, offset + 1] * vec[1],
                    array[index, offset + 2] * vec[0] + array[index, offset + 3] * vec[1])
        return mv2
    if n == 3:
        def mv3(array, index, offset, vec):
            o = offset
            return (array[index, o] * vec[0] + array[index, o + 1] * vec[1] + array[index, o + 2] * vec[2],
                    array[index, o + 3] * vec[0] + array[index, o + 4] * vec[1] + array[index, o + 5] * vec[2],
                    array[index, o + 6] * vec[0] + array[index, o + 7] * vec[1] + array[index, o + 8] * vec[2])
        return mv3
    return None
