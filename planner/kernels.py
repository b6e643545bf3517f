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
"""

from __future__ import annotations

import atexit
import os
import sys
import time
from typing import TextIO

#: first-run time [s] per CLI command measured by scripts/bench_first_run.py (rounded up:
#: plan mopick_experiment 25.8 s, tda mopick 10.8 s, run warehouse_shift 63.2 s)
FIRST_RUN_SECONDS = {"plan": 30, "tda": 12, "run": 65}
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
