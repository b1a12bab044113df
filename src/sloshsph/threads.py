"""How many threads a run's kernels use: all free cores, and no more.

Numba's OpenMP threads wait for each other at the end of every parallel loop (a step has about
ten) by spinning.  When other work holds a core, one of a run's threads is descheduled and the
other spins at every barrier until it comes back: beside two busy processes on a 2-core machine
a 0.3 s Kishev run took 30 s with two threads and 1.0 s with one (benchmarks/RESULTS.md,
"Under load").  Letting the threads sleep instead (``OMP_WAIT_POLICY=passive``) cures that but
made the same run 5× slower on an idle machine, where the threads must wake in microseconds.

So the count adapts (:class:`ThreadGovernor`): every second of wall time it measures how much
CPU the *other* processes took over the last interval (the machine's busy time less this
process's own, which includes its spinning threads) and sets Numba's thread count to the cores
they leave free — at least one, at most the count asked for.  It lowers the count at once and
raises it only when a core has been free for two intervals in a row, so that two adaptive runs
beside each other settle instead of taking turns.  A run's results do not depend on its thread
count (the pair loop sums in a fixed order), so this changes how fast a run is, never what it
computes.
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
