"""``python -m sloshsph.warm CASE.toml``: compile the time loop's kernels for a case into
Numba's cache and exit (0 done, 1 failed).  :func:`sloshsph.simulation.run` starts it when a
kernel is not in the cache, so that its own process loads them as every later run does."""

from __future__ import annotations

import sys


def main(argv: list[str]) -> int:
    from .config import CaseError, resolve_case
    from .simulation import _parts

    if len(argv) != 1:
        print("usage: python -m sloshsph.warm CASE.toml", file=sys.stderr)
        return 1
    try:
        case = resolve_case(argv[0], [])
    except CaseError as err:
        print(f"error: {err}", file=sys.stderr)
        return 1
    _parts(case)  # builds the case and compiles or loads its kernels
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
