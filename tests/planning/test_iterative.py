"""The iterative planner (thesis 6.3): every state and edge of its smoothed paths is valid
(checked with the validity checker at fine resolution, margins against the reference
capacity margin), Algorithm 1 behaves as the thesis says (mu drops when the platform is
moved to the next way-point, then rises at every iteration; all grid combinations of a
step in one batch), failures name the way-point and why, smoothing keeps the ends and
falls back to the raw polyline, and the vectorised geometry agrees with the project's
collision checker and cable geometry."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from planner.errors import InputError
from planner.model.config import Configuration
from planner.planning import iterative as it
from planner.planning.iterative import IterativeOptions, plan_iterative
from planner.planning.path import load_path
from planner.planning.smoothing import bspline_smooth, polyline, sample_count, smooth_until_valid
from planner.planning.validity import ValidityChecker
from planner.scenario import load_scenario
from planner.statics.geometry import cable_geometry
from planner.wrench.capacity_margin import capacity_margin

from tests.conftest import examples


# ---------------------------------------------------------------------------------------
# helpers


def assert_valid_path(sc, path, reference_every: int = 0):
    """Every state valid for its segment's payload, every edge valid at fine resolution,
    margins exact; the path starts at the scenario's start, segments come in order and
    each ends on its way-point. With ``reference_every`` > 0, every so many states the
    margin and binding constraints are recomputed with the reference capacity_margin."""
    payloads = sc.payloads()
    checkers = {k: ValidityChecker(sc, payloads[k]) for k in range(len(sc.waypoints))}
    cfgs = path.configurations()
    assert np.allclose(cfgs[0].platform, sc.start.platform) and np.allclose(cfgs[0].bases, sc.start.bases)
    segs = [s.segment for s in path.states]
    assert segs == sorted(segs)
    for i, (c, s) in enumerate(zip(cfgs, path.states)):
        ch = checkers[s.segment]
        v = ch.explain(c)
        assert v.valid, (i, v)
        assert ch(c)
        assert s.margin == pytest.approx(v.margin, abs=1e-9) and s.margin >= sc.planning.margin_min
        if i:
            assert ch.motion(cfgs[i - 1], c), f"edge {i - 1}-{i} (segment {s.segment}) invalid"
        if reference_every and i % reference_every == 0:
            ref = capacity_margin(sc.robot, c, ch.rws(c))
            assert s.margin == pytest.approx(ref.margin, abs=1e-6)
            assert s.binding == ", ".join(ref.binding)
    done = sorted(set(segs))
    for k in done:
        last = max(i for i, s in enumerate(path.states) if s.segment == k)
        assert np.allclose(path.states[last].platform, sc.waypoints[k].platform)


def with_waypoint(sc, k: int, platform):
    wps = list(sc.waypoints)
    wps[k] = dataclasses.replace(wps[k], platform=np.array(platform, dtype=float))
    return dataclasses.replace(sc, waypoints=tuple(wps))


@pytest.fixture(scope="module")
def iterative_scenario():
    return load_scenario("mopick_iterative")


@pytest.fixture(scope="module")
def experiment():
    return load_scenario("mopick_experiment")


@pytest.fixture(scope="module")
def iterative_path(iterative_scenario):
    return plan_iterative(iterative_scenario, seed=5)


# ---------------------------------------------------------------------------------------
# the planner on the shipped MoPICK scenarios


def test_mopick_iterative_every_state_and_edge_valid(iterative_scenario, iterative_path, tmp_path):
    sc, p = iterative_scenario, iterative_path
    assert p.ok, p.reason
    assert p.planner == "iterative" and p.status == "exact" and p.seed == 5 and p.planning_time > 0
    assert_valid_path(sc, p, reference_every=60)
    assert all(s.binding for s in p.states)
    assert [s["segment"] for s in p.extra["segments"]] == list(range(len(sc.waypoints)))
    for st_ in p.extra["segments"]:
        assert st_["platform_search"] in ("greedy", "lattice") and st_["samples"] >= 2
    assert p.extra["validity_checks"] > 0 and p.extra["iterations"] > 0
    # same file format as the OMPL planner
    q = load_path(p.to_json(tmp_path / "path.json"))
    assert q.planner == "iterative" and len(q.states) == len(p.states)
    assert np.allclose(q.states[-1].bases, p.states[-1].bases)


@pytest.mark.parametrize("name", ["mopick_test", "mopick_experiment"])
def test_other_mopick_scenarios_valid(name):
    sc = load_scenario(name)
    p = plan_iterative(sc, binding=False)
    assert p.ok, p.reason
    assert_valid_path(sc, p)


def test_deterministic(experiment):
    a = plan_iterative(experiment, binding=False)
    b = plan_iterative(experiment, seed=123, binding=False)
    assert a.ok and b.ok
    assert len(a.states) == len(b.states)
    assert all(np.array_equal(s.platform, t.platform) and np.array_equal(s.bases, t.bases)
               for s, t in zip(a.states, b.states))


# ---------------------------------------------------------------------------------------
# Algorithm 1


class RecordingMargins(it._Margins):
    def __init__(self, checker):
        super().__init__(checker)
        self.sizes = []

    def __call__(self, poses, bases):
        self.sizes.append(len(poses))
        return super().__call__(poses, bases)


def _search(sc, opts=None):
    ch = ValidityChecker(sc, sc.payloads()[0])
    m = RecordingMargins(ch)
    target = np.asarray(sc.waypoints[0].platform, dtype=float)
    res = it.base_search(ch, it._Floor(sc), m, target, np.array(sc.start.bases), opts or IterativeOptions(),
                         hit_filter=it._HitFilter(sc))
    return ch, m, target, res


def test_phase1_mu_drops_then_rises_with_one_batch_per_step(experiment):
    ch, m, target, res = _search(experiment)
    mu = res.scores
    assert mu[0] < experiment.planning.margin_min  # the platform moved on, the bases did not
    assert np.all(np.diff(mu) > 0) and res.stop == "mu stopped rising"
    assert mu[-1] >= experiment.planning.margin_min
    # mu recorded per iteration is the exact margin of that layout with the platform at the way-point
    for k in (1, len(res.layouts) - 1):
        assert mu[k] == pytest.approx(ch.margin(Configuration(target, res.layouts[k])), abs=1e-12)
    # one evaluator call for the start and one per iteration, holding every grid combination
    assert len(m.sizes) == 1 + len(res.layouts)
    assert min(m.sizes[1:]) > 1000  # of 7^4 = 2401 (some pairs too close are dropped)
    steps = np.linalg.norm(np.diff(res.layouts[:, :, :2], axis=0), axis=2)
    assert np.all(steps <= 0.1 + 1e-12)
    assert np.all((steps < 1e-12) | (np.abs(steps - 0.1) < 1e-9))  # stay or a full grid step
    # diff-drive grid: no sideways step in the base's frame (yaw 0: pure y moves)
    d = np.diff(res.layouts[:, :, :2], axis=0)
    assert not np.any((np.abs(d[..., 0]) < 1e-12) & (np.abs(d[..., 1]) > 1e-9))


def test_holonomic_bases_step_sideways(experiment):
    robot = experiment.robot
    holo = dataclasses.replace(robot, bases=tuple(dataclasses.replace(b, mobility="holonomic") for b in robot.bases))
    sc = dataclasses.replace(experiment, robot=holo)
    _, m, _, res = _search(sc, IterativeOptions(max_iterations=3))
    assert max(m.sizes) > 2401  # up to 9^4 = 6561 combinations
    assert res.stats["iterations"] == 3 and res.stop.startswith("iteration cap")


# ---------------------------------------------------------------------------------------
# failures


def test_unreachable_waypoint_is_no_valid_layout(experiment):
    sc = with_waypoint(experiment, 1, [3.0, 1.2, 1.15])  # just below the 1.2 m exits
    p = plan_iterative(sc, binding=False)
    assert not p.ok and p.status == "failed"
    assert p.reason.startswith("segment 2 of 2: way-point 2: no valid layout") and "mu stopped rising" in p.reason
    assert p.extra["failed_segment"] == 1
    assert p.states and {s.segment for s in p.states} == {0}  # the first segment was planned
    assert_valid_path(sc, p)


def test_iteration_cap_and_time_limit_are_reported(experiment):
    p = plan_iterative(experiment, binding=False, max_iterations=3, sampled_layouts=0, via_spacing=0)  # the thesis
    assert not p.ok and "way-point 1: no valid layout" in p.reason and "iteration cap (3) reached" in p.reason
    assert "try " in p.reason
    p = plan_iterative(experiment, binding=False, time_limit=1e-4)
    assert not p.ok and "way-point 1" in p.reason and "time limit" in p.reason


def test_sampled_layouts_rescue_a_stalled_greedy_search(experiment):
    """Departure: when the greedy base search stops at a layout that cannot serve the
    way-point, a layout from the goal search, reached round the obstacles, is used (here
    without the via points, which are tried before the sampled layouts)."""
    p = plan_iterative(experiment, binding=False, max_iterations=3, via_spacing=0)
    assert p.ok, p.reason
    sources = [s["layout_source"] for s in p.extra["segments"]]
    assert sources[0].startswith("sampled layout")


@pytest.fixture(scope="module")
def stalling_room():
    """Generated room 19 (seed 19, as in results/robustness), to its first way-point (a
    pick): the thesis' greedy base search stalls there (mu stops rising at a layout
    invalid with the platform at the way-point)."""
    from planner.rooms import RoomRequest, generate_rooms

    room = generate_rooms(RoomRequest("mopick", count=1, seed=19))[0]
    return dataclasses.replace(room.scenario, waypoints=room.scenario.waypoints[:1])


def test_via_points_rescue_a_stalled_greedy_search(stalling_room):
    """Departure (via points): where the thesis' algorithm (sampled_layouts=0,
    via_spacing=0) fails, thesis segments to via points on the way reach the way-point
    with a path that the checks and the toppra timing + verification accept."""
    from planner.pipeline import time_and_verify

    sc = stalling_room
    thesis = plan_iterative(sc, binding=False, sampled_layouts=0, via_spacing=0)
    assert not thesis.ok and "way-point 1: no valid layout" in thesis.reason, thesis.reason
    assert "--set via_spacing=0.5" in thesis.reason  # the failure names the departure to try
    p = plan_iterative(sc, binding=False, sampled_layouts=0)
    assert p.ok, p.reason
    seg = p.extra["segments"][0]
    assert seg["layout_source"] == "via points" and len(seg["via_points"]) >= 2
    assert_valid_path(sc, p)
    timed = time_and_verify(sc, p, "toppra")
    assert timed.verification.ok, timed.verification.lines(3)


def test_via_poses_follow_the_route():
    start, goal = np.array([0.0, 0.0, 0.4]), np.array([2.0, 2.0, 0.6])
    route = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]])  # 4 m round a corner
    v = it.via_poses(start, goal, 0.5, [0, 1], route)
    assert v.shape == (7, 3)  # 8 pieces of 0.5 m
    assert np.allclose(v[3], [2.0, 0.0, 0.5]) and np.allclose(v[0], [0.5, 0.0, 0.425])
    straight = it.via_poses(start, goal, 0.5, [0, 1])
    assert len(straight) == 5 and np.allclose(straight[:, 0], straight[:, 1])  # 2.83 m: 6 pieces
    assert it.via_poses(start, start + 0.1, 0.5, [0, 1]).shape == (0, 3)


def test_platform_blocked_is_reported(experiment):
    p = plan_iterative(experiment, binding=False, platform_step=1e-4, lattice=False, sampled_layouts=0,
                       via_spacing=0)
    assert not p.ok and "way-point 1: blocked" in p.reason and "cannot reach the way-point" in p.reason


def test_bad_options():
    sc = load_scenario("mopick_experiment")
    with pytest.raises(InputError, match="unknown option"):
        plan_iterative(sc, stepsize=0.1)
    with pytest.raises(InputError, match="step"):
        plan_iterative(sc, step=-1.0)
    with pytest.raises(InputError, match="time"):
        plan_iterative(sc, time_limit=0.0)


# ---------------------------------------------------------------------------------------
# smoothing


@examples(40)
@given(k=st.integers(2, 30), p=st.integers(1, 4), seed=st.integers(0, 2**31 - 1),
       level=st.sampled_from([0.0, 0.005, 0.02, 0.05, None]))
def test_smoothing_keeps_ends_and_deviation(k, p, seed, level):
    rng = np.random.default_rng(seed)
    pts = np.cumsum(rng.choice([0.0, 0.1, -0.1], size=(k, 2 * p)), axis=0)
    n = sample_count(k, 10)
    g = bspline_smooth(pts, n, level, p)
    assert g.shape == (n, 2 * p)
    assert np.array_equal(g[0], pts[0]) and np.array_equal(g[-1], pts[-1])
    at = g[::10]  # the samples at the greedy iterations
    if level is None or k <= 2:
        assert np.allclose(at, pts, atol=1e-12)
    else:
        rms = np.sqrt(np.sum((at - pts) ** 2) / (k * p))
        # the FITPACK bound plus the end blend (the ends weigh END_WEIGHT times more)
        assert rms <= level + 1e-6 + 0.05 * level


def test_smooth_until_valid_falls_back_to_the_raw_path():
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [2.0, 1.0], [2.0, 2.0]])
    n = sample_count(len(pts), 10)
    raw = polyline(pts, n)
    seen = []

    def accept(path):
        seen.append(path)
        ok = np.allclose(path, raw)  # only the raw polyline keeps to the grid lines
        return ok, "ok" if ok else "cuts a corner"

    res = smooth_until_valid(pts, n, accept, (0.05, 0.02), p=1)
    assert res.ok and res.raw and res.level is None and np.allclose(res.path, raw)
    assert [lv for lv, _ in res.rejected] == [0.05, 0.02] and all(w == "cuts a corner" for _, w in res.rejected)
    assert len(seen) == 3
    none = smooth_until_valid(pts, n, lambda path: (False, "never"), (0.05,), p=1)
    assert not none.ok and none.path is None and [lv for lv, _ in none.rejected] == [0.05, None]


# ---------------------------------------------------------------------------------------
# vectorised geometry against the project's checker


def _random_configs(sc, n, seed):
    rng = np.random.default_rng(seed)
    (x0, y0), (x1, y1) = sc.floor
    P = np.c_[rng.uniform(x0, x1, n), rng.uniform(y0, y1, n), rng.uniform(0.2, 1.1, n)]
    B = np.zeros((n, sc.robot.p, 3))
    B[:, :, :2] = P[:, None, :2] + rng.uniform(-1.5, 1.5, (n, sc.robot.p, 2))
    return P, B


@pytest.mark.parametrize("name", ["mopick_test", "mopick_iterative"])
def test_hit_filter_is_conservative(name):
    """Every contact FCL finds that involves a cable or the platform is flagged."""
    sc = load_scenario(name)
    ch = ValidityChecker(sc)
    P, B = _random_configs(sc, 1500, 7)
    flagged = it._HitFilter(sc).hits(P, B)
    relevant = 0
    for i in range(len(P)):
        cs = ch.world.contacts(Configuration(P[i], B[i]))
        if any(c.kind != "d_min" and ("cable" in c.a + c.b or "platform" in c.a + c.b) for c in cs):
            relevant += 1
            assert flagged[i], (i, cs)
    assert relevant > 100  # the sample does exercise the filter
    assert flagged.sum() <= relevant + 0.02 * len(P)  # and the filter is tight


def test_free_floor_agrees_with_the_collision_world():
    """A base centre in the free floor never touches an obstacle (FCL)."""
    sc = load_scenario("mopick_iterative")
    ch = ValidityChecker(sc)
    fl = it._Floor(sc)
    P, B = _random_configs(sc, 800, 3)
    import shapely

    free = np.array([[shapely.covers(fl.free[j], shapely.points(B[i, j, :2])) for j in range(sc.robot.p)]
                     for i in range(len(P))])
    hit_any = 0
    for i in range(len(P)):
        cs = ch.world.contacts(Configuration(P[i], B[i]))
        for c in cs:
            for j, b in enumerate(sc.robot.bases):
                if {c.a, c.b} & {f"base:{b.name}"} and ("obstacle" in c.a + c.b):
                    hit_any += 1
                    assert not free[i, j], (i, c)
    assert hit_any > 20 and free.mean() > 0.3


def test_vectorised_cable_lengths_match_the_geometry(experiment):
    ra = experiment.robot.arrays
    P, B = _random_configs(experiment, 50, 11)
    B[:, :, 2] = np.random.default_rng(2).uniform(-np.pi, np.pi, B.shape[:2])
    L = np.linalg.norm(it._exits(ra, B) - it._anchors(ra, P), axis=2)
    for i in range(len(P)):
        _, _, Lref, _ = cable_geometry(ra, P[i], B[i])
        assert np.allclose(L[i], Lref, atol=1e-12)


def test_the_path_check_catches_a_bad_state(iterative_scenario, iterative_path):
    """assert_valid_path is not vacuous: one base moved onto a table, or one state's
    margin misreported, makes it fail."""
    sc = iterative_scenario
    states = [dataclasses.replace(s) for s in iterative_path.states]
    i = len(states) // 2
    b = np.array(states[i].bases)
    b[0, :2] = [4.0, 4.6]  # table-2
    states[i] = dataclasses.replace(states[i], bases=b)
    with pytest.raises(AssertionError):
        assert_valid_path(sc, dataclasses.replace(iterative_path, states=states))
    states = [dataclasses.replace(s) for s in iterative_path.states]
    states[i] = dataclasses.replace(states[i], margin=states[i].margin + 0.1)
    with pytest.raises(AssertionError):
        assert_valid_path(sc, dataclasses.replace(iterative_path, states=states))


def test_pinned_layout_is_reached(experiment):
    """A way-point that pins the bases: phase 1 is the straight line to the pinned layout."""
    free = plan_iterative(experiment, binding=False)
    assert free.ok, free.reason
    pinned = np.array(free.states[-1].bases)
    wps = list(experiment.waypoints)
    wps[1] = dataclasses.replace(wps[1], bases=pinned)
    sc = dataclasses.replace(experiment, waypoints=tuple(wps))
    p = plan_iterative(sc, binding=False)
    assert p.ok, p.reason
    assert np.allclose(p.states[-1].bases, pinned) and p.extra["segments"][1]["stop"] == "pinned layout"
    assert_valid_path(sc, p)
