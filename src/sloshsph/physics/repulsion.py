"""The repulsive wall force of a fluid–wall pair, whichever law the wall treatment has.

    a_f += s(r)·x_fw       (x_fw = x_f − x_w, r = |x_fw|; fluid particle f, wall particle w)

A wall treatment describes its law by a ``NamedTuple`` of constants (Coulomb: K·q_f·q_w and
r0; Lennard-Jones: D, r0, p1, p2; none) and registers, with :func:`register_law`, the
``@njit`` function that turns it into ``s(r)``.  Inside the pair loops :func:`repulsion`
then compiles to that function for the law's type: one specialisation of the loop per law,
no branch on a mode number, and a new law needs no edit here (Numba selects the overload by
the argument's type; the law's module only has to be imported before the loop compiles).
"""

from __future__ import annotations

from numba.extending import overload

_LAWS: dict[type, object] = {}


def repulsion(law, r):
    """s(r) of ``law`` at distance ``r`` [1/s²]: a_f += s·x_fw.  In Python as in kernels."""
    return _LAWS[type(law)](law, r)


def register_law(law_class: type, factor) -> None:
    """Make :func:`repulsion` call ``factor(law, r)`` (an ``@njit`` function) for laws of
    type ``law_class`` (a ``NamedTuple`` class of floats and ints)."""
    if law_class in _LAWS:
        return
    _LAWS[law_class] = factor

    @overload(repulsion)  # inlined by LLVM (Numba's IR inlining of this closure warns)
    def _repulsion(law, r):
        if getattr(law, "instance_class", None) is law_class:
            return lambda law, r: factor(law, r)
        return None
