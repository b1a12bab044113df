"""Shared helpers of the validation cases."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402,F401  (re-exported for the case modules)
import numpy as np  # noqa: E402

from ..setup import resolve_case  # noqa: E402
from ..api import run  # noqa: E402
from . import Check  # noqa: E402


def simulate(ctx, name: str, overrides: list[str] = (), dx: float | None = None,
             end: float | None = None, label: str | None = None):
    """Run a built-in case (no snapshots, no plots) into ``ctx.work/label``; return
    (case, result)."""
    case = resolve_case(name, ["output.snapshots=false", "output.plots=false", *overrides], dx=dx,
                        end_time=end)
    out = ctx.work / (label or name)
    result = run(case, out, progress=ctx.progress, overwrite=True)  # the suite owns its work folders
    if result.summary["status"] == "interrupted":  # Ctrl-C or SIGTERM stops the suite, not one run
        raise KeyboardInterrupt(f"validation stopped: {name} {result.summary.get('error', '')}")
    return case, result


def attempt(runner, ctx, overrides, dx: float, label: str, checks: list):
    """``runner(ctx, overrides, dx)`` for a side-by-side table: its result, or None and the
    error's text when the run fails — a variant that blows up is a result, not a crash: it adds
    a failed "<label>: completed" check to ``checks``."""
    try:
        return runner(ctx, overrides, dx), ""
    except Exception as err:
        checks.append(Check(f"{label}: completed", 0.0, 1.0, "-", "runs to the end", False))
        return None, str(err)


def moving_average(signal: np.ndarray, samples: int) -> np.ndarray:
    if samples <= 1:
        return signal
    return np.convolve(signal, np.ones(samples) / samples, mode="same")


def relative(value: float, reference: float) -> float:
    return (value - reference) / reference


def finish(ax, xlabel: str, ylabel: str, legend: bool = True) -> None:
    """Axis labels, legend and grid as every validation figure has them."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if legend:
        ax.legend(fontsize=8)
    ax.grid(alpha=0.3)


def save_figure(fig, ctx, name: str) -> str:
    """Write ``figures/<name>.png`` (``<name>-quick.png`` for the CI-sized suite, which must
    never overwrite the committed figures of the full one) and return its path relative to
    the results folder."""
    file = f"{name}-quick.png" if ctx.quick else f"{name}.png"
    fig.savefig(ctx.figures / file, dpi=120)
    plt.close(fig)
    return f"figures/{file}"
