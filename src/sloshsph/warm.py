"""``python -m sloshsph.warm CASE.toml``: compile the time loop's kernels for a case into
Numba's cache and exit (0 done, 1 failed).  :func:`sloshsph.simulation.ready` starts it when a
kernel is not in the cache, so that its own process loads them as every later run does."""

from __future__ import annotations

import sys

from .errors import CaseError
from .setup import resolve_case
from .simulation import build_parts, warm_up


def main(argv: list[str]) -> int:
    if len(argv) != 1:
        print("usage: python -m sloshsph.warm CASE.toml", file=sys.stderr)
        return 1
    try:
        case = resolve_case(argv[0], [])
    except CaseError as err:
        print(f"error: {err}", file=sys.stderr)
        return 1
    warm_up(build_parts(case))  # builds the case and compiles or loads its kernels
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
