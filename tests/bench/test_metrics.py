"""Per-run measurements against hand-computed values and independent checks: polyline
lengths, the re-check catching a broken path, dense margins never above the margins at the
states, failure categories, the toppra hook."""

from __future__ import annotations

import numpy as np
import pytest

from planner.bench import metrics
from planner.bench.timing_hook import duration_after_toppra, timed_trajectory
from planner.errors import InputError
from planner.planning.multi_segment import plan_scenario
from planner.planning.path import Path, PathState
from planner.planning.path_check import PathChecker
from planner.scenario import load_scenario


@pytest.fixture(scope="module")
def planar():
    sc = load_scenario("planar_2base")
    return sc, plan_scenario(sc, "RRTConnect", 1.0, 2)


def test_lengths_by_hand():
    sc = load_scenario("planar_2base")  # point2 platform: coordinates x, z
    b0 = np.array([[0.0, 0.0, 0.0], [6.0, 0.0, np.pi]])
    b1 = b0 + [[3.0, 4.0, 0.0], [0.0, 0.0, 0.0]]
    states = [PathState(np.array([1.0, 1.0]), b0, 1.0, "", 0), PathState(np.array([4.0, 5.0]), b0, 1.0, "", 0),
              PathState(np.array([4.0, 5.0]), b1, 1.0, "", 1)]
    L = metrics.path_lengths(sc, Path("r", "s", "p", 1, 0.0, states=states))
    assert L.platform == pytest.approx(5.0) and L.bases == pytest.approx(5.0) and L.platform_rotation is None


def test_solved_path_passes_and_broken_path_fails(planar):
    sc, path = planar
    assert path.ok
    assert PathChecker(sc).first_failure(path) == ""
    # drag one base of a middle state into the crate (x = 3 +- 0.4): the re-check must object
    bad_states = [PathState(s.platform.copy(), s.bases.copy(), s.margin, s.binding, s.segment) for s in path.states]
    k = len(bad_states) // 2
    bad_states[k].bases[0, :2] = [3.0, 0.0]
    bad = Path(path.robot, path.scenario, path.planner, path.seed, 0.0, states=bad_states)
    assert PathChecker(sc).first_failure(bad) != ""
    # a path that stops short of the last way-point is not a solution
    short = Path(path.robot, path.scenario, path.planner, path.seed, 0.0,
                 states=[s for s in path.states if s.segment == 0])
    assert "way-point 2" in PathChecker(sc).first_failure(short)


def test_dense_margins(planar):
    sc, path = planar
    mu = PathChecker(sc).dense_margins(path)
    assert len(mu) >= len(path.states)
    assert mu.min() <= path.margins.min() + 1e-9  # the states are among the samples
    assert mu.min() >= sc.planning.margin_min - 1e-9  # a verified path keeps the margin everywhere sampled
    # the first sample is the start state's margin by the fast evaluator
    chk = PathChecker(sc).segment(0)
    assert mu[0] == pytest.approx(chk.margin(path.states[0].config))


_CATEGORIES = [  # (status, failure kind, verified, expected[, trajectory_verified, timing_failed])
    ("exact", "", True, "none"),
    ("exact", "", False, "failed verification"),
    ("exact", "", True, "none", True, False),
    ("exact", "", True, "trajectory failed verification", False, False),
    ("exact", "", True, "timing failed", None, True),
    ("exact", "", False, "failed verification", False, True),  # the first failure is named
    ("failed", "time limit", None, "time limit"),
    ("failed", "invalid start", None, "invalid start"),
    ("failed", "no valid goal layout", None, "no valid goal layout"),
    ("failed", "not converged", None, "not converged"),
    ("failed", "other", None, "other"),
    ("failed", "", None, "other"),
    ("error", "", None, "planner error"),
    ("unsupported", "", None, "unsupported"),
]


@pytest.mark.parametrize("status, failure, verified, expected, trajectory_verified, timing_failed",
                         [(*c, *(None, False)[len(c) - 4:]) for c in _CATEGORIES])
def test_failure_categories(status, failure, verified, expected, trajectory_verified, timing_failed):
    assert metrics.failure_category(status, failure, verified, trajectory_verified, timing_failed) == expected


def test_timing_hook_with_planner_timing(planar):
    """The real planner.timing: a verified trajectory with a duration of at least the slowest
    joint's distance over its speed limit (the platform moves ~4.5 m; cable speeds are limited)."""
    sc, path = planar
    r = timed_trajectory(sc, path, "toppra")
    assert r.duration is not None and r.verified is True and r.ok, r.problem
    assert r.failure == r.problem == "" and r.violations == 0
    assert duration_after_toppra(sc, path) == r.duration  # deterministic
    bases = np.array([s.bases for s in path.states])
    base_speed = min(b.speed for b in sc.robot.bases)
    moved = float(np.linalg.norm(np.diff(bases[:, :, :2], axis=0), axis=2).sum(axis=0).max())
    assert r.duration >= moved / base_speed - 1e-9


def test_timing_hook_failures(planar, monkeypatch):
    """A path that cannot be timed is a result with its reason, not an exception."""
    import planner.pipeline.timed as timed

    sc, path = planar

    def boom(*args, **kwargs):
        raise RuntimeError("infeasible")

    monkeypatch.setattr(timed, "time_path", boom)
    r = timed_trajectory(sc, path, "cubic")
    assert r.duration is None and r.verified is None and not r.ok
    assert r.failure == "timing failed: RuntimeError: infeasible" and r.problem == "RuntimeError: infeasible"
    unsolved = Path(path.robot, path.scenario, path.planner, 1, 0.0, status="failed")
    assert timed_trajectory(sc, unsolved).problem == "no solved path"
    with pytest.raises(InputError, match="unknown parametrization"):
        timed_trajectory(sc, path, "quintic")
