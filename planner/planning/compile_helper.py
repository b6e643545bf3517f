"""The second process of :func:`planner.kernels.compile_margin_in_background`: compiles the
capacity-margin kernel (stage 1, then prints :data:`planner.kernels.MARGIN_DONE`) and the
edge checks' kernel (stage 2) into numba's on-disk cache.

Usage: ``python -m planner.planning.compile_helper margin [checks]``.
"""

from __future__ import annotations

import sys
import time

from planner.kernels import MARGIN_DONE, in_cache


def compile_margin() -> None:
    """Stage 1: the zonotope-path kernel, for any zonotope-path robot (the compiled code
    depends on the argument types only, the same for every such robot)."""
    from planner.model.loader import load_robot
    from planner.wrench.fast_margin import MarginEvaluator

    MarginEvaluator(load_robot("mopick")).warm_up(batch=False)


def example_checker():
    """The validity checker stage 2 compiles with, and its start configuration (the
    argument types, which are what numba specialises on, are the same for every scenario
    of a zonotope-path robot; tests/test_kernels.py checks this on generated rooms)."""
    from planner.planning.validity import ValidityChecker
    from planner.scenario import load_scenario

    sc = load_scenario("mopick_experiment")
    return ValidityChecker(sc, 0.0, sc.planning.margin_min), sc.start


def compile_checks(wait_s: float = 30.0) -> None:
    """Stage 2: ``classify_configs`` (through a one-configuration check), after waiting up
    to ``wait_s`` for the planner's process to cache the collision kernel it calls (that
    process compiles it first; compiling it here as well would only make this stage late)."""
    from planner.collision.broad_phase import may_collide_at

    deadline = time.monotonic() + wait_s
    while not in_cache(may_collide_at) and time.monotonic() < deadline:
        time.sleep(0.05)
    checker, start = example_checker()
    checker(start)


if __name__ == "__main__":
    stages = sys.argv[1:]
    if stages not in (["margin"], ["margin", "checks"]):
        raise SystemExit("usage: python -m planner.planning.compile_helper margin [checks]")
    compile_margin()
    print(MARGIN_DONE, flush=True)
    if "checks" in stages:
        compile_checks()
