"""Say on stderr when numba compiles this package's kernels.

The compiled kernels (validity checks, capacity margin, statics, TDA) are built by numba the
first time a machine runs them and cached on disk (``cache=True`` everywhere), so later
processes load them in about a second. :func:`announce_compiles` registers a listener on
numba's compile events: the first compilation prints one line saying what is happening and
about how long the command's first run takes, each finished top-level kernel prints a
progress line, and the process ends with a summary. Loads from the cache are silent.

The estimates are the cold times measured by ``scripts/bench_first_run.py`` on a 2-core
machine (results/first_run/); the CLI passes the command's own. ``MCDPR_COMPILE_NOTICE=0``
silences the notices (the test suite sets it: its tests compare stderr).

numba compiles one kernel at a time (a process-wide lock). On a cold cache the OMPL
planner therefore starts :func:`compile_margin_in_background` first: a second process
compiles into the shared on-disk cache, in two stages, what this process would otherwise
compile after the statics and collision kernels:

1. the single-configuration capacity-margin kernel (the largest one, about 40 % of a cold
   ``mcdpr plan``), then says so on its stdout (:func:`wait_for_margin`);
2. the batch validity kernel of the edge checks (``classify_configs``), once this process
   has put the collision kernel it calls into the cache, then exits (:func:`wait_for`).

This process loads each from the cache when it needs it. Any failure of the helper only
means this process compiles the kernel itself. ``MCDPR_PARALLEL_COMPILE=0`` turns it off.

numba's cache is keyed by each function's own source file: a cached caller is not
recompiled when only a callee's file changed. A developer who edits a kernel should clear
the cache (``find planner -name '*.nb[ic]' -delete``) before measuring; installed releases
rewrite every file, which invalidates every entry.
"""

from __future__ import annotations

import atexit
import os
import selectors
import subprocess
import sys
import time
from pathlib import Path
from typing import TextIO

#: first-run time [s] per CLI command measured by scripts/bench_first_run.py (rounded up:
#: plan mopick_experiment 21.0 s, tda mopick 12.1 s, run warehouse_shift 52.6 s)
FIRST_RUN_SECONDS = {"plan": 25, "tda": 15, "run": 55}
#: commands not measured there (they compile the statics, TDA and export kernels as run does)
DEFAULT_SECONDS = 45


def cache_location() -> str:
    """Where numba keeps the compiled kernels (NUMBA_CACHE_DIR if set)."""
    from numba.core import config

    return config.CACHE_DIR or "__pycache__ beside the package's modules (or ~/.cache/numba if read-only)"


class CompileAnnouncer:
    """A numba event listener printing compile progress to ``stream``."""

    def __init__(self, stream: TextIO | None, estimate_s: float):
        self.stream = stream  # None: sys.stderr at the time of printing
        self.estimate_s = estimate_s
        self.depth = 0
        self.first: float | None = None
        self.started = 0.0
        self.name = ""
        self.count = 0

    def _say(self, text: str) -> None:
        try:
            print(f"mcdpr: {text}", file=self.stream or sys.stderr, flush=True)
        except (OSError, ValueError):  # a closed stream must not break a compile
            pass

    def on_start(self, data: dict) -> None:
        if self.depth == 0:
            now = time.perf_counter()
            if self.first is None:
                self.first = now
                self._say(f"compiling numba kernels, first run on this machine only, about {self.estimate_s:.0f} s "
                          f"(cached in {cache_location()})")
            self.started = now
            fn = getattr(data.get("dispatcher"), "py_func", None)
            self.name = f"{fn.__module__}.{fn.__qualname__}" if fn is not None else "kernel"
        self.depth += 1

    def on_end(self, data: dict) -> None:
        self.depth -= 1
        if self.depth == 0 and self.first is not None:
            self.count += 1
            now = time.perf_counter()
            self._say(f"  compiled {self.name.removeprefix('planner.')} in {now - self.started:.1f} s "
                      f"({now - self.first:.0f} s so far)")

    def summary(self) -> None:
        if self.first is not None and self.count:
            self._say(f"compiled {self.count} kernels; later runs load them from the cache")


_installed: list[CompileAnnouncer] = []


def announce_compiles(command: str | None = None, stream: TextIO | None = None) -> CompileAnnouncer | None:
    """Register the announcer once per process (later calls return the same one); None
    when ``MCDPR_COMPILE_NOTICE=0``."""
    if _installed:
        return _installed[0]
    if os.environ.get("MCDPR_COMPILE_NOTICE", "1") == "0":
        return None
    from numba.core import event

    ann = CompileAnnouncer(stream, FIRST_RUN_SECONDS.get(command or "", DEFAULT_SECONDS))

    class _Listener(event.Listener):
        def on_start(self, ev):
            ann.on_start(ev.data or {})

        def on_end(self, ev):
            ann.on_end(ev.data or {})

    event.register("numba:compile", _Listener())
    atexit.register(ann.summary)
    _installed.append(ann)
    return ann


def in_cache(dispatcher) -> bool:
    """Whether numba's on-disk cache holds an index for ``dispatcher`` (any signature)."""
    try:
        return os.path.exists(dispatcher._cache._cache_file._index_path)
    except AttributeError:  # another numba's internals: act as if cached (compile here)
        return True


_helper: list[subprocess.Popen] = []  # at most one helper per process


#: the helper process's module (it builds a validity checker, so it lives above this module)
HELPER = "planner.planning.compile_helper"
MARGIN_DONE = "margin compiled"  # the helper's stdout line after stage 1


def compile_margin_in_background() -> subprocess.Popen | None:
    """Start a process that compiles the zonotope-path single-configuration margin kernel
    into numba's cache, when the cache lacks it; None otherwise. A helper this process
    started already and still running is returned again (callers wait for it), not a
    second one. It is started before the robot's evaluator is built (that compiles kernels
    of its own): for a robot off the zonotope path the helper's work is unused, and done
    once per machine."""
    if os.environ.get("MCDPR_PARALLEL_COMPILE", "1") == "0":
        return None
    if _helper:
        return _helper[0] if _helper[0].poll() is None else None
    from planner.wrench import fast_margin

    if in_cache(fast_margin.zono_single):
        return None
    root = str(Path(__file__).resolve().parents[1])  # the directory holding this package
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([root, *filter(None, [os.environ.get("PYTHONPATH")])]),
           "MCDPR_COMPILE_NOTICE": "0"}
    try:
        proc = subprocess.Popen([sys.executable, "-m", HELPER, "margin", "checks"], env=env,
                                stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
    except OSError:
        return None
    _helper.append(proc)
    if _installed:
        _installed[0]._say("  compiling the capacity-margin kernel in a second process meanwhile")
    return proc




def wait_for_margin(proc: subprocess.Popen | None, timeout: float = 300.0) -> bool:
    """Wait until a :func:`compile_margin_in_background` process has the margin kernel in
    the cache (its stage 1); True when it has (False: no helper, it failed, or timed out)."""
    if proc is None or proc.stdout is None:
        return False
    with selectors.DefaultSelector() as sel:
        sel.register(proc.stdout, selectors.EVENT_READ)
        if not sel.select(timeout):
            return False
    return proc.stdout.readline().decode(errors="replace").strip() == MARGIN_DONE


def wait_for(proc: subprocess.Popen | None, timeout: float = 300.0) -> bool:
    """Wait for a :func:`compile_margin_in_background` process to finish; True when it
    succeeded."""
    if proc is None:
        return False
    try:
        return proc.wait(timeout=timeout) == 0
    except subprocess.TimeoutExpired:
        proc.kill()
        return False
