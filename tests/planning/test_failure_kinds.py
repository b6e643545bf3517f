"""Planners report the kind of their failure where it happens (``Path.failure``); the
result's status and the benchmark's failure category come from it, not from the reason's
wording. Old path files without the field are classified from their reason."""

from __future__ import annotations

import dataclasses

import pytest

import planner
from planner.bench.metrics import FAILURES, failure_category
from planner.planning.failure import Failure, ipopt_failure
from planner.planning.path import Path
from planner.planning.result import PlanResult, Status
from planner.scenario import load_scenario


def _path(**kw) -> Path:
    return Path(robot="r", scenario="s", planner="p", seed=1, planning_time=0.0, **kw)


def test_every_kind_is_a_benchmark_category():
    assert {f.value for f in Failure} <= set(FAILURES)


def test_status_comes_from_the_kind_not_the_text():
    # a reason that reads like a time limit, reported as a layout failure, is a failure
    p = _path(status="failed", reason="found no path in 3 s (time limit)", failure="no valid goal layout")
    assert PlanResult.of(p).status is Status.FAILED
    assert failure_category("failed", p.failure, None) == "no valid goal layout"
    # and a time limit whose reason says nothing of time is a timeout
    q = _path(status="failed", reason="stopped", failure="time limit")
    assert PlanResult.of(q).status is Status.TIMEOUT
    approx = _path(status="failed", reason="stopped", failure="time limit",
                   extra={"segments": [{"segment": 0, "status": "failed", "failure": "time limit", "approximate": True}]})
    res = PlanResult.of(approx)
    assert res.status is Status.APPROXIMATE and res.segments[0].status is Status.APPROXIMATE


def test_a_failed_path_without_a_kind_is_other_and_bad_kinds_are_refused():
    assert _path(status="failed", reason="time limit").failure == "other"
    with pytest.raises(ValueError):
        _path(status="failed", failure="tired")
    with pytest.raises(ValueError):
        _path(status="exact", failure="time limit")


def test_old_path_files_are_classified_from_their_reason():
    d = _path(status="failed", reason="segment 1 of 2: RRTConnect found no path in 1 s (Timeout)").to_dict()
    del d["failure"]
    assert Path.from_dict(d).failure == "time limit"
    d["reason"] = "way-point 1: no valid layout: the greedy base search ended"
    assert Path.from_dict(d).failure == "no valid goal layout"
    assert Path.from_dict(_path().to_dict()).failure == ""


def test_ipopt_statuses():
    assert ipopt_failure("User_Requested_Stop") is Failure.TIME_LIMIT
    assert ipopt_failure("Infeasible_Problem_Detected") is Failure.NOT_CONVERGED


@pytest.fixture(scope="module")
def test_scenario():
    return load_scenario("mopick_test")


def test_ompl_timeout_and_invalid_start_are_reported_as_such(test_scenario):
    sc = test_scenario
    res = planner.plan(sc, "RRTConnect", seed=1, time_limit=1e-3)
    if not res.ok:  # 1 ms may be enough on a fast machine; then this case says nothing
        assert res.path.failure == "time limit" and res.status in (Status.TIMEOUT, Status.APPROXIMATE)
    # a margin no layout reaches: the start is invalid
    high = dataclasses.replace(sc, planning=dataclasses.replace(sc.planning, margin_min=1e6))
    res = planner.plan(high, "RRTConnect", seed=1, time_limit=1.0)
    assert not res.ok and res.path.failure == "invalid start", res.reason
    assert res.status is Status.FAILED


def test_results_carry_their_planners_typed_extras(test_scenario):
    from planner.planning.extras import (HybridExtras, OmplExtras, PlannerExtras, SegmentExtras, TranscriptionExtras,
                                         extras_of)

    res = planner.plan(test_scenario, "RRTConnect", seed=1, time_limit=5)
    assert res.ok and isinstance(res.extras, OmplExtras) and res.extras.wall_time > 0
    assert "segments" not in res.extras.record and len(res.segments) == len(test_scenario.waypoints)
    for seg, written in zip(res.segments, res.path.extra["segments"]):  # typed fields, read from what was written
        ex = seg.extras
        assert isinstance(ex, SegmentExtras) and ex.graph_states >= 2 and ex.full_checks >= ex.state_checks > 0
        assert ex.solve_time == written["solve_time"] and ex.approximate is False and ex.raw_states >= 2
        assert ex.record["space"] == written["space"]
    tx = extras_of("transcription", {"ipopt_status": "Solve_Succeeded", "iterations": 12, "steps": 47, "dt": 0.5,
                                     "accepted_iterate": None, "new_field": 1})
    assert isinstance(tx, TranscriptionExtras) and (tx.ipopt_status, tx.iterations, tx.steps, tx.dt) == (
        "Solve_Succeeded", 12, 47, 0.5)
    assert tx.record["new_field"] == 1  # nothing the planner wrote is lost
    # a hybrid that returns its seed path reports the failed IPOPT attempt's statistics
    hy = extras_of("hybrid", {"not_optimized": "IPOPT: Infeasible_Problem_Detected",
                              "transcription": {"ipopt_status": "Infeasible_Problem_Detected", "iterations": 30},
                              "seed_path": {"planner": "RRTConnect"}})
    assert isinstance(hy, HybridExtras) and hy.ipopt_status == "Infeasible_Problem_Detected"
    assert hy.not_optimized.startswith("IPOPT") and hy.seed_path["planner"] == "RRTConnect"
    assert type(extras_of("my_planner", {"x": 1})) is PlannerExtras
    with pytest.raises(TypeError):
        PlanResult(Status.EXACT, res.path, extras={"x": 1})
