"""OMPL planning: deterministic under a seed, every returned state and edge valid, clear
errors for unknown / unsupported planners and unreachable way-points, the CLI writes its
files."""

from __future__ import annotations

import argparse
import dataclasses

import numpy as np
import pytest

from planner.errors import InputError
from planner.planning.multi_segment import plan_scenario
from planner.planning.ompl_planner import INFORMED, PlannerUnsupported, plan
from planner.planning.path import load_path
from planner.planning.problem import PlanningProblem
from planner.planning.state_space import StateSpaceMap
from planner.planning.validity import ValidityChecker
from planner.scenario import load_scenario
from planner.scenario.model import Waypoint


@pytest.fixture(scope="module")
def experiment():
    return load_scenario("mopick_experiment")


@pytest.fixture(scope="module")
def mopick():
    return load_scenario("mopick_test")


def _states(p):
    return [(np.asarray(s.platform).tolist(), np.asarray(s.bases).tolist()) for s in p.states]


def test_deterministic_under_a_seed(experiment):
    a = plan_scenario(experiment, "RRTConnect", 5.0, seed=11)
    b = plan_scenario(experiment, "RRTConnect", 5.0, seed=11)
    assert a.ok and b.ok, (a.reason, b.reason)
    assert _states(a) == _states(b)
    assert [s.segment for s in a.states] == [s.segment for s in b.states]


def test_every_state_and_edge_valid(mopick):
    p = plan_scenario(mopick, "RRTConnect", 8.0, seed=3)
    assert p.ok, p.reason
    payloads = mopick.payloads()
    checkers = {k: ValidityChecker(mopick, payloads[k]) for k in range(len(mopick.waypoints))}
    cfgs = p.configurations()
    assert np.allclose(cfgs[0].platform, mopick.start.platform) and np.allclose(cfgs[0].bases, mopick.start.bases)
    for k, wp in enumerate(mopick.waypoints):  # each segment ends at its way-point
        last = max(i for i, s in enumerate(p.states) if s.segment == k)
        assert np.allclose(p.states[last].platform, wp.platform)
    for i, (c, s) in enumerate(zip(cfgs, p.states)):
        v = checkers[s.segment].explain(c)
        assert v.valid, (i, v)
        assert s.margin == pytest.approx(v.margin, abs=1e-9) and s.margin >= mopick.planning.margin_min
        assert s.binding
    for i in range(len(cfgs) - 1):
        seg = p.states[i + 1].segment
        assert checkers[seg].motion(cfgs[i], cfgs[i + 1]), f"edge {i}"


def test_unknown_planner_is_a_clear_error(experiment):
    with pytest.raises(InputError, match="unknown planner 'RRTFoo'.*RRTConnect"):
        plan(PlanningProblem.of(experiment, 0), "RRTFoo", 1.0, seed=1)
    with pytest.raises(InputError, match="did you mean RRTConnect"):
        plan(PlanningProblem.of(experiment, 0), "rrtconnect", 1.0, seed=1)


@pytest.mark.parametrize("name", INFORMED)
def test_informed_planners_on_compound_space_fail_clearly(experiment, name):
    smap = StateSpaceMap(experiment, hold_symmetric_yaw=False)
    assert smap.is_compound
    with pytest.raises(PlannerUnsupported, match="compound"):
        plan(PlanningProblem.of(experiment, 0), name, 1.0, seed=1, hold_symmetric_yaw=False)


def test_informed_planner_runs_on_the_flat_space(experiment):
    p = plan(PlanningProblem.of(experiment, 0), "InformedRRTstar", 1.0, seed=2)
    assert p.ok, p.reason
    assert all(ValidityChecker(experiment)(c) for c in p.configurations())


def test_compound_space_plans_with_rrtconnect(experiment):
    p = plan(PlanningProblem.of(experiment, 0), "RRTConnect", 8.0, seed=4, hold_symmetric_yaw=False)
    assert p.ok, p.reason
    chk = ValidityChecker(experiment)
    cfgs = p.configurations()
    assert all(chk(c) for c in cfgs)
    assert all(chk.motion(a, b) for a, b in zip(cfgs, cfgs[1:]))


def _with_waypoint(sc, platform):
    return dataclasses.replace(sc, waypoints=(Waypoint(np.array(platform, dtype=float)),) + sc.waypoints[1:])


def test_waypoint_inside_an_obstacle_has_no_valid_layout(mopick):
    sc = _with_waypoint(mopick, [0.8, 2.0, 0.2])  # inside table-A
    p = plan(PlanningProblem.of(sc, 0), "RRTConnect", 5.0, seed=1)
    assert not p.ok
    assert "way-point 1 has no valid base layout" in p.reason and "collision" in p.reason


def test_waypoint_far_from_the_floor_is_unreachable(mopick):
    sc = _with_waypoint(mopick, [17.5, 2.0, 0.5])  # 10 m beyond the floor's edge
    # refused before any planning (planner.planning.waypoint_checks) ...
    with pytest.raises(InputError, match="way-point 1 is unreachable: x = 17.5 m lies off the floor"):
        plan_scenario(sc, "RRTConnect", 5.0, seed=1)
    # ... and a segment planned on its own still says why it fails
    p = plan(PlanningProblem.of(sc, 0), "RRTConnect", 5.0, seed=1)
    assert not p.ok and "way-point 1 is unreachable" in p.reason and "outside" in p.reason


def test_waypoint_beyond_cable_reach(mopick):
    sc = _with_waypoint(mopick, [0.8, 2.0, 1.19])  # just below the exits: no margin anywhere
    p = plan(PlanningProblem.of(sc, 0), "RRTConnect", 5.0, seed=1)
    assert not p.ok and "no valid base layout" in p.reason and "margin" in p.reason


def test_state_space_round_trip(mopick):
    smap = StateSpaceMap(mopick)
    assert not smap.is_compound and smap.dim == 3 + 2 * 4
    s = smap.alloc(mopick.start)
    c = smap.to_config(s)
    assert np.allclose(c.platform, mopick.start.platform) and np.allclose(c.bases, mopick.start.bases)
    comp = StateSpaceMap(mopick, hold_symmetric_yaw=False)
    s = comp.alloc(mopick.start)
    assert np.allclose(comp.to_config(s).bases, mopick.start.bases)


def test_cli_writes_path_and_figures(tmp_path):
    from planner.cli import plan_cmd

    ap = argparse.ArgumentParser()
    plan_cmd.register(ap.add_subparsers())
    args = ap.parse_args(["plan", "mopick_experiment", "--seed", "3", "--time", "5", "--out", str(tmp_path)])
    assert args.func(args) == 0
    p = load_path(tmp_path / "path.json")
    assert p.ok and p.seed == 3 and p.planner == "RRTConnect" and p.states
    assert (tmp_path / "plan.png").stat().st_size > 0 and (tmp_path / "margin.png").stat().st_size > 0
    bad = ap.parse_args(["plan", "mopick_experiment", "--planner", "Nope", "--out", str(tmp_path)])
    with pytest.raises(InputError):
        bad.func(bad)
