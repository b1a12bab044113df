"""Motion tables the tests write."""

import math
from pathlib import Path

import numpy as np


def accelerating_table(path: Path, a: float, ramp: float, end: float) -> Path:
    """A table (t, x) of a tank that accelerates smoothly (half-cosine) to ``a`` [m/s²] over
    ``ramp`` [s], then holds it, to ``end`` + 0.5 s; velocity and position integrated by the
    trapezoidal rule at 1 ms."""
    t = np.linspace(0.0, end + 0.5, int((end + 0.5) / 1e-3) + 1)
    acc = a * np.where(t < ramp, 0.5 * (1.0 - np.cos(math.pi * np.minimum(t, ramp) / ramp)), 1.0)
    vel = np.concatenate([[0.0], np.cumsum(0.5 * (acc[1:] + acc[:-1]) * np.diff(t))])
    pos = np.concatenate([[0.0], np.cumsum(0.5 * (vel[1:] + vel[:-1]) * np.diff(t))])
    np.savetxt(path, np.column_stack([t, pos]), delimiter=",", header="t,x", comments="")
    return path
