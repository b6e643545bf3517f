"""The hybrid planner never fails when its seed path is valid (issue 13, deliverable 4):
when IPOPT fails from the seed and from the straight-line retry, the validated seed path is
returned, marked ``not_optimized`` with IPOPT's reason; the retry respects the time limit.
And the transcription from a seed starts feasible (deliverable 5): the seed's timing is
fitted so that it meets the speed limits at the steps, every seed state is a step, and the
NLP's rows hold at the start point."""

from __future__ import annotations

import time

import numpy as np
import pytest

from planner.planning.hybrid import RETRY_SHARE, plan_hybrid, validate_seed
from planner.planning.multi_segment import plan_scenario
from planner.planning.path import Path, PathState
from planner.planning.transcription import plan_transcription
from planner.planning.validity import ValidityChecker
from planner.scenario import load_scenario


@pytest.fixture(scope="module")
def experiment():
    sc = load_scenario("mopick_experiment")
    seed = plan_scenario(sc, "RRTConnect", 5.0, 3)
    assert seed.ok, seed.reason
    return sc, seed


def _edges_valid(sc, path) -> bool:
    pay = sc.payloads()
    cf = path.configurations()
    return all(ValidityChecker(sc, pay[path.states[e + 1].segment]).motion(cf[e], cf[e + 1])
               for e in range(len(cf) - 1))


def test_ipopt_failing_everywhere_returns_the_validated_seed(monkeypatch):
    import planner.planning.transcription.planner as tp

    real = tp.plan_transcription
    calls = []

    def always_fails(scenario, initial=None, **kw):  # a real IPOPT failure: one iteration only
        calls.append(initial is not None)  # (its last iterate not accepted: see test_transcription_accept.py)
        return real(scenario, initial=initial, **{**kw, "max_iter": 1, "accept_iterate": False})

    monkeypatch.setattr(tp, "plan_transcription", always_fails)
    sc = load_scenario("mopick_experiment")
    p = plan_hybrid(sc, seed=3)
    assert calls == [True, False]
    assert p.status == "exact" and p.ok and p.planner == "hybrid" and p.reason == ""
    assert "Maximum_Iterations_Exceeded" in p.extra["not_optimized"], p.extra["not_optimized"]
    assert p.extra["seed_path"]["status"] == "exact" and "retry" in p.extra["seed_path"]
    assert p.extra["transcription"]["ipopt_status"] == "Maximum_Iterations_Exceeded"
    # it is the seed planner's path, and it is valid
    again = plan_scenario(sc, "RRTConnect", 5.0, 3)
    assert len(p.states) == len(again.states)
    assert all(np.array_equal(a.platform, b.platform) for a, b in zip(p.states, again.states))
    for k, wp in enumerate(sc.waypoints):
        assert np.allclose([s for s in p.states if s.segment == k][-1].platform, wp.platform)
    assert validate_seed(sc, p) == "" and _edges_valid(sc, p)


def test_no_retry_without_time_left(monkeypatch):
    import planner.planning.transcription.planner as tp

    real = tp.plan_transcription
    calls = []

    def slow_failure(scenario, initial=None, deadline=None, **kw):
        calls.append(initial is not None)
        out = real(scenario, initial=initial, deadline=deadline, **{**kw, "max_iter": 1, "accept_iterate": False})
        time.sleep(max(0.0, deadline - time.perf_counter()) + 0.01)  # as if IPOPT had used the budget
        return out

    monkeypatch.setattr(tp, "plan_transcription", slow_failure)
    limit = 4.0
    t0 = time.perf_counter()
    p = plan_hybrid(load_scenario("mopick_experiment"), seed=3, time_limit=limit)
    assert calls == [True]  # less than RETRY_SHARE of the limit was left: no retry
    assert RETRY_SHARE > 0 and "no retry" in p.extra["seed_path"]["retry"]
    assert p.ok and "not_optimized" in p.extra
    assert time.perf_counter() - t0 < limit + 3.0  # the budget, plus the checks after it


def test_validate_seed_rejects_a_bad_path(experiment):
    sc, seed = experiment
    assert validate_seed(sc, seed) == ""
    states = list(seed.states)
    crate = sc.obstacles[0]
    s = states[1]
    bases = np.array(s.bases)
    bases[0, :2] = crate.center[:2]  # a base inside the crate
    states[1] = PathState(s.platform, bases, s.margin, s.binding, s.segment)
    bad = Path(seed.robot, seed.scenario, seed.planner, seed.seed, 0.0, states=states)
    assert validate_seed(sc, bad).startswith("state 1 (segment 1) invalid")  # states[1], 0-based as in the bench
    short = Path(seed.robot, seed.scenario, seed.planner, seed.seed, 0.0,
                 states=[t for t in seed.states if t.segment == 0])
    assert "every way-point" in validate_seed(sc, short)


def test_a_seeded_transcription_starts_feasible(experiment):
    """mopick_experiment's RRTConnect path needs the bases faster than 0.3 m/s at the
    default dt of 0.5 s; the fitted dt makes every speed meet its limit, every seed state is
    a step, and the NLP's rows hold at its start point."""
    sc, seed = experiment
    p = plan_transcription(sc, initial=seed)
    assert p.ok, p.reason
    fit = p.extra["seed_fit"]
    assert fit["vertices_kept"] and fit["speed_ratio"] <= 1.0
    assert p.extra["start_violation"]["max"] < 1e-9, p.extra["start_violation"]
    # independently: the resampled seed (every seed state is a step) meets the speed limits
    dt, ws = fit["dt"], fit["waypoint_steps"]
    assert dt == p.extra["dt"] and ws == p.extra["waypoint_steps"]
    from planner.planning.transcription.seed import resample, seed_states, step_durations
    from planner.planning.transcription.settings import resolve

    st = resolve(sc)
    Y, seg = seed_states(seed)
    X = resample(Y, seg, step_durations(sc, st, Y), ws)
    for y in Y:
        assert np.min(np.abs(X - np.r_[y]).max(axis=1)) < 1e-12  # a step
    V = np.diff(X, axis=0) / dt
    assert np.linalg.norm(V[:, :3], axis=1).max() <= st.platform_speed
    for j in range(sc.robot.p):
        assert np.linalg.norm(V[:, 3 + 2 * j:5 + 2 * j], axis=1).max() <= sc.robot.bases[j].speed


def test_failures_say_what_to_try():
    sc = load_scenario("mopick_experiment")
    p = plan_transcription(sc, margin_min=8.0)
    assert p.status == "failed" and "try" in p.reason and "--margin-min" in p.reason, p.reason
    p = plan_transcription(sc, time_limit=0.0, accept_iterate=False)
    assert "User_Requested_Stop" in p.reason and "more time" in p.reason, p.reason


def test_pairs_left_out_come_back_when_the_solution_nears_them(monkeypatch):
    """With part-obstacle pairs constrained only within 0.3 m of the straight-line guess,
    the solution (whose bases spread out by more) is re-solved with the pairs it came near,
    and the result passes the independent check against every obstacle."""
    import planner.planning.transcription.planner as tp

    monkeypatch.setattr(tp, "PRUNE_SHARE", 1.0)  # leave pairs out however few
    sc = load_scenario("mopick_test")
    p = plan_transcription(sc, active_distance=0.3)
    pairs = p.extra["clearance_pairs"]
    assert pairs["active"] < pairs["of"], pairs
    assert p.extra["active_pairs"], "the solution came near no pair left out"
    assert all(a["pairs"] > 0 and a["status"] == "Solve_Succeeded" for a in p.extra["active_pairs"])
    assert p.ok, p.reason
    assert p.extra["edges_invalid"] == 0 and _edges_valid(sc, p)


def test_max_margin_direction_is_the_hull_distance():
    """In the plane the least row value of the direction is the distance from the origin
    of the rows' convex hull (shapely), and no grid direction does better; where the
    origin is inside the hull there is none."""
    from shapely.geometry import MultiPoint, Point

    from planner.planning.transcription.clearance import direction_grid, max_margin_direction

    rng = np.random.default_rng(11)
    grid = direction_grid(2)
    for _ in range(50):
        D = rng.normal(size=(int(rng.integers(1, 9)), 2)) * 0.5 + rng.normal(size=2) * 2.0
        n = max_margin_direction(D)
        hull = MultiPoint([tuple(d) for d in D]).convex_hull
        if hull.contains(Point(0, 0)) or hull.distance(Point(0, 0)) < 1e-9:
            assert n is None
            continue
        assert n is not None and abs(np.linalg.norm(n) - 1.0) < 1e-12
        assert (D @ n).min() == pytest.approx(hull.distance(Point(0, 0)), abs=1e-9)
        assert (grid @ D.T).min(axis=1).max() <= (D @ n).min() + 1e-12
