"""How many threads a run's kernels use: all free cores, and no more.

Numba's OpenMP threads spin at the end of every parallel loop, so a run whose thread has been
descheduled by other work crawls, while passive waiting (``OMP_WAIT_POLICY=passive``) slows an
idle machine.  So the count adapts (:class:`ThreadGovernor`): every second it measures the CPU
the other processes took and sets Numba's thread count to the cores they leave free (at least
one, at most the count asked for), lowering at once and raising only after two free intervals,
so that two adaptive runs settle.  Results do not depend on the thread count (the pair loop sums
in a fixed order).  The measurements behind this: the docs' performance page.
"""

from __future__ import annotations

import math
import os
import time

import numba
import psutil


def _busy(times) -> float:
    """Seconds of one CPU spent on anything but idling (``psutil.cpu_times`` fields; guest time
    is already counted in user time)."""
    idle = getattr(times, "idle", 0.0) + getattr(times, "iowait", 0.0)
    return sum(times) - idle - getattr(times, "guest", 0.0) - getattr(times, "guest_nice", 0.0)


def _cpus() -> list[int]:
    """The CPUs this process may run on (all, where the platform does not say)."""
    if hasattr(os, "sched_getaffinity"):
        return sorted(os.sched_getaffinity(0))
    return list(range(os.cpu_count() or 1))


class ThreadGovernor:
    """Adapts Numba's thread count to the free cores (module docstring).

    ``most``: the largest count (default: Numba's pool).  Call :meth:`start` before the run's
    loop (it sets the first count from the load since the governor was made) and :meth:`tick`
    once per step; :attr:`steps_at` counts the steps taken at each count."""

    def __init__(self, most: int | None = None, interval: float = 1.0):
        pool = numba.config.NUMBA_NUM_THREADS
        self.most = max(1, min(int(most or pool), pool))
        self.cpus = _cpus()
        self.cores = len(self.cpus)
        self.interval = interval
        self.process = psutil.Process()
        self.threads = numba.get_num_threads()
        self.steps_at: dict[int, int] = {}
        self._rising = 0
        self._mark()

    def _machine(self) -> float:
        """Busy seconds of this process's CPUs (only those: a container sees the host's)."""
        per_cpu = psutil.cpu_times(percpu=True)
        return sum(_busy(per_cpu[c]) for c in self.cpus if c < len(per_cpu))

    def _mark(self) -> None:
        self._wall = time.perf_counter()
        self._busy = self._machine()
        own = self.process.cpu_times()
        self._own = own.user + own.system

    def others(self) -> float:
        """Cores the other processes kept busy since the last measurement."""
        wall = time.perf_counter() - self._wall
        busy = self._machine() - self._busy
        own = self.process.cpu_times()
        mine = own.user + own.system - self._own
        self._mark()
        if wall <= 0.0:
            return 0.0
        return max(0.0, (busy - mine) / wall)

    def _set(self, threads: int) -> None:
        threads = max(1, min(self.most, threads))
        if threads != numba.get_num_threads():
            numba.set_num_threads(threads)
        self.threads = threads

    def choose(self, others: float) -> int:
        """The count for ``others`` busy cores: the free cores, rounded (half a busy core
        leaves the other half free to share), with the hysteresis of the module docstring."""
        free = max(1, int(math.floor(self.cores - others + 0.5)))
        wanted = min(self.most, free)
        if wanted < self.threads:
            self._rising = 0
            return wanted
        if wanted > self.threads:
            self._rising += 1
            return wanted if self._rising >= 2 else self.threads
        self._rising = 0
        return self.threads

    def start(self) -> int:
        """Set the first count from the load measured since the governor was made (the run's
        set-up); returns it."""
        free = max(1, int(math.floor(self.cores - self.others() + 0.5)))
        self._set(min(self.most, free))
        return self.threads

    def tick(self) -> None:
        """Once per step: count it; every ``interval`` seconds, measure and adapt."""
        self.steps_at[self.threads] = self.steps_at.get(self.threads, 0) + 1
        if time.perf_counter() - self._wall >= self.interval:
            self._set(self.choose(self.others()))
