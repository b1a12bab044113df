"""The compiled-kernel cache lives in one folder per version of the sources (see
sloshsph/__init__.py: Numba alone would keep a kernel whose inlined helper changed)."""

import os
import subprocess
import sys


def _cache_dir(env_extra):
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env.update(env_extra)
    out = subprocess.run([sys.executable, "-c", "import sloshsph, numba; print(numba.config.CACHE_DIR)"],
                         env=env, capture_output=True, text=True, check=True)
    return out.stdout.strip()


def test_cache_folder_is_named_by_the_source_hash(tmp_path):
    folder = _cache_dir({"SLOSHSPH_CACHE_DIR": str(tmp_path)})
    assert folder.startswith(str(tmp_path)) and os.path.basename(folder).startswith("numba-")
    assert os.path.isdir(folder)
    assert _cache_dir({"SLOSHSPH_CACHE_DIR": str(tmp_path)}) == folder  # same sources, same folder


def test_user_numba_cache_dir_wins(tmp_path):
    assert _cache_dir({"NUMBA_CACHE_DIR": str(tmp_path / "mine")}) == str(tmp_path / "mine")


def test_refuse_compiling_stops_a_compile_and_lets_loaded_kernels_run():
    # the guard run() uses to find kernels missing from the cache before its time loop
    import pytest
    from numba import njit

    from sloshsph.kernel_cache import WouldCompile, refuse_compiling

    @njit
    def twice(x):
        return 2.0 * x

    with pytest.raises(WouldCompile, match="twice"):
        with refuse_compiling():
            twice(1.5)
    assert twice(1.5) == 3.0  # outside the guard it compiles
    with refuse_compiling():
        assert twice(2.5) == 5.0  # compiled for float64: runs inside the guard
        with pytest.raises(WouldCompile):
            twice(3)  # a new signature (int64) would compile


def _fake_parts_run(monkeypatch, child):
    """``simulation.ready`` on a small case whose warm-up's only 'kernel' is a fresh, uncached
    njit function, with ``child`` standing in for the compiling child process."""
    import io

    from numba import njit
    from rich.console import Console

    from sloshsph import kernel_cache, simulation
    from sloshsph.setup import resolve_case

    @njit
    def kernel(x):
        return x + 1.0

    case = resolve_case("hydrostatic", [], dx=0.05)
    simulation.build_parts(case)  # the set-up's kernels compiled or loaded: only `kernel` is missing
    engines = []

    def warm_up(parts):
        engines.append(parts.engine)
        kernel(1.0)
        return parts

    monkeypatch.setattr(simulation, "warm_up", warm_up)
    monkeypatch.setattr(kernel_cache, "compile_in_child", lambda case: child(kernel))
    buffer = io.StringIO()
    ready, seconds = simulation.ready(case, Console(file=buffer, width=200))
    return ready, engines, buffer.getvalue()


def test_ready_compiles_missing_kernels_elsewhere_then_loads_them(monkeypatch):
    def child(kernel):  # the child fills the cache: here, the function's compiled overload
        kernel(0.0)

    ready, engines, text = _fake_parts_run(monkeypatch, child)
    assert "compiling the kernels (not in the cache yet" in text and "itself" not in text, text
    # warmed three times: the first attempt stopped at the missing kernel, so did the second
    # (once the compile lock was held: no other process had compiled it), the third, after
    # the child, on a fresh state
    assert len(engines) == 3 and ready.engine is engines[2] and len({id(e) for e in engines}) == 3


def test_ready_compiles_here_and_says_so_when_the_child_fails(monkeypatch):
    ready, engines, text = _fake_parts_run(monkeypatch, lambda kernel: "the compiling process failed: boom")
    assert "this run compiles the kernels itself (the compiling process failed: boom)" in text, text
    assert len(engines) == 4 and ready.engine is engines[3]


def test_one_process_at_a_time_compiles_into_the_cache(tmp_path):
    """compile_lock: while another process holds the cache's lock, a second one is told it waits
    and enters only once the first lets go (a study's workers into an empty cache compile once)."""
    import subprocess
    import sys
    import time

    import numba

    from sloshsph.kernel_cache import compile_lock

    holder = subprocess.Popen([sys.executable, "-c", (
        "import fcntl, sys, time\n"
        f"f = open({str(tmp_path / 'compile.lock')!r}, 'a'); fcntl.flock(f, fcntl.LOCK_EX)\n"
        "print('held', flush=True); time.sleep(1.5)\n")], stdout=subprocess.PIPE, text=True)
    assert holder.stdout.readline().strip() == "held"
    told = []
    previous = numba.config.CACHE_DIR
    numba.config.CACHE_DIR = str(tmp_path)
    try:
        start = time.perf_counter()
        with compile_lock(lambda: told.append(True)):
            waited = time.perf_counter() - start
    finally:
        numba.config.CACHE_DIR = previous
    holder.wait(timeout=30)
    assert told == [True] and waited > 0.5
    with compile_lock(lambda: told.append(False)):  # free now: no waiting
        pass
    assert told == [True]
