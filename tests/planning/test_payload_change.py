"""Way-points where the payload changes: the configuration there holds the payload carried
in and the one carried out, at the same pose (issue 13, deliverable 1).

The case: the MoPICK experiment scenario with a 1 kg pick at way-point 1 and a place at
way-point 2. At way-point 1 the start layout translated with the platform (the goal
search's first candidate) holds the empty platform (margin 6.2 N) but not the 1 kg part
(-0.5 N < margin_min 0.5 N), while other layouts hold both (about 4 % of random ones).
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from planner.model.config import Configuration
from planner.model.loader import read_toml
from planner.planning.multi_segment import plan_scenario
from planner.planning.problem import PlanningProblem
from planner.planning.validity import ValidityChecker
from planner.scenario import scenario_from_dict
from planner.shipped import SCENARIOS_DIR


def scenario(pick_kg: float):
    raw = copy.deepcopy(read_toml(SCENARIOS_DIR / "mopick_experiment.toml"))
    raw["waypoints"][0].update(payload=pick_kg, action="pick")
    raw["waypoints"][1].update(payload=0.0, action="place")
    return scenario_from_dict(raw, "pick.toml", SCENARIOS_DIR)


def test_goal_payloads():
    sc = scenario(1.0)
    assert PlanningProblem.of(sc, 0).goal_payloads == (0.0, 1.0)
    assert PlanningProblem.of(sc, 1).goal_payloads == (1.0, 0.0)
    plain = scenario_from_dict(read_toml(SCENARIOS_DIR / "mopick_experiment.toml"), "p.toml", SCENARIOS_DIR)
    assert PlanningProblem.of(plain, 0).goal_payloads == (0.0,)


def test_the_first_candidate_layout_holds_only_the_empty_platform():
    """The premise of the case (so the next test can fail on a planner that ignores the
    payload carried out)."""
    sc = scenario(1.0)
    target = np.asarray(sc.waypoints[0].platform)
    b = np.array(sc.start.bases, dtype=float)
    b[:, :2] += target[:2] - np.asarray(sc.start.platform)[:2]
    cfg = Configuration(target, b)
    assert ValidityChecker(sc, 0.0)(cfg) and not ValidityChecker(sc, 1.0)(cfg)


@pytest.mark.parametrize("planner_name", ["RRTConnect", "RRTstar", "iterative"])
def test_way_points_hold_both_payloads(planner_name):
    sc = scenario(1.0)
    path = plan_scenario(sc, planner_name, 5.0, 1)
    assert path.status == "exact", path.reason
    for k, wp in enumerate(sc.waypoints):
        end = [s for s in path.states if s.segment == k][-1]
        assert np.allclose(end.platform, wp.platform)
        cfg = Configuration(end.platform, end.bases)
        for kg in PlanningProblem.of(sc, k).goal_payloads:
            chk = ValidityChecker(sc, kg)
            assert chk(cfg), f"way-point {k + 1} does not hold {kg} kg: {chk.explain(cfg)}"


def test_a_payload_no_layout_holds_says_so():
    path = plan_scenario(scenario(40.0), "RRTConnect", 2.0, 1)
    assert path.status == "failed"
    assert "no base layout holds 40 kg at way-point 1" in path.reason, path.reason
    assert "largest margin" in path.reason and "try" in path.reason, path.reason
