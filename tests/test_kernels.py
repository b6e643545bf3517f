"""The first-run compile notices: one line when numba starts compiling, one per finished
top-level kernel (nested compilations are not counted), a summary, nothing for loads."""

from __future__ import annotations

import io
import subprocess
import sys

import numpy as np
from numba import njit
from numba.core import event

from planner.kernels import HELPER, CompileAnnouncer


def test_notices_for_top_level_compiles_only():
    out = io.StringIO()
    ann = CompileAnnouncer(out, estimate_s=12)

    class Listener(event.Listener):
        def on_start(self, ev):
            ann.on_start(ev.data)

        def on_end(self, ev):
            ann.on_end(ev.data)

    @njit  # not cached: compiled in this test
    def inner(x):
        return x * 2.0

    @njit
    def outer(x):
        return inner(x) + np.sum(np.ones(3))

    listener = Listener()
    event.register("numba:compile", listener)
    try:
        assert outer(1.5) == 6.0
        outer(2.5)  # already compiled: silent
    finally:
        event.unregister("numba:compile", listener)
    ann.summary()
    lines = out.getvalue().splitlines()
    assert lines[0].startswith("mcdpr: compiling numba kernels, first run on this machine only, about 12 s")
    done = [ln for ln in lines if ln.startswith("mcdpr:   compiled ")]
    assert len(done) == 1 and "outer" in done[0], lines
    assert lines[-1] == "mcdpr: compiled 1 kernels; later runs load them from the cache"


def test_silenced_by_the_environment():
    code = "import planner.kernels as k; print(k.announce_compiles('plan'))"
    r = subprocess.run([sys.executable, "-c", code], env={"MCDPR_COMPILE_NOTICE": "0", "PATH": "/usr/bin"},
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and r.stdout.strip() == "None", r.stderr


def test_no_background_compile_when_cached_or_disabled(monkeypatch):
    from planner.kernels import compile_margin_in_background, wait_for
    from planner.model.loader import load_robot
    from planner.wrench.fast_margin import evaluator

    evaluator(load_robot("mopick")).warm_up(batch=False)  # compiled or loaded: in numba's cache now
    assert compile_margin_in_background() is None
    monkeypatch.setattr("planner.kernels.in_cache", lambda d: False)
    monkeypatch.setenv("MCDPR_PARALLEL_COMPILE", "0")
    assert compile_margin_in_background() is None
    assert wait_for(None) is False


def test_background_compile_helper_runs(tmp_path):
    """The helper process itself (python -m planner.planning.compile_helper margin) compiles into the cache
    it is given and exits 0."""
    import os

    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    r = subprocess.run([sys.executable, "-m", HELPER, "margin"], env=env, capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    assert any(p.suffix == ".nbi" and "zono_single" in p.name for p in tmp_path.rglob("*")), list(tmp_path.rglob("*"))


def _kernel_types(checker, start) -> tuple:
    from numba import typeof

    poses = np.array(start.platform, dtype=np.float64).reshape(1, -1)
    bases = np.array(start.bases, dtype=np.float64).reshape((1, -1, 3))
    return tuple(typeof(a) for a in (poses, bases, *checker.kernel_args))


def test_the_helpers_second_stage_compiles_the_specialisation_planners_use():
    """The helper compiles classify_configs with the shipped experiment's checker; numba
    reuses that compiled code only for the same argument types, so they must be what a
    planner's checker passes on other scenarios and on generated rooms, payload or not."""
    from planner.planning.compile_helper import example_checker
    from planner.planning.validity import ValidityChecker
    from planner.rooms import RoomRequest, generate_rooms
    from planner.scenario import load_scenario

    want = _kernel_types(*example_checker())
    scenarios = [load_scenario(n) for n in ("mopick_test", "mopick_iterative", "warehouse")]
    scenarios += [room.scenario for room in generate_rooms(RoomRequest("mopick", count=2, seed=11))]
    for sc in scenarios:
        for payload in (0.0, 0.4):
            got = _kernel_types(ValidityChecker(sc, payload, sc.planning.margin_min), sc.start)
            assert got == want, (sc.name, payload, [(i, g, w) for i, (g, w) in enumerate(zip(got, want)) if g != w])
