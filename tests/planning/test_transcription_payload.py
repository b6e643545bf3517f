"""Way-points where the payload changes, in the direct transcription (issue 13,
deliverable 1): the state at a way-point step holds the payload carried into the way-point
and the one carried out of it, the last way-point included, and the independent check
checks both.

The case: the MoPICK experiment scenario whose last way-point picks 1 kg. The layout the
transcription chose there before (holding only the empty platform it carries in) has a
margin of about -2 N for the 1 kg part, below margin_min = 0.5 N; layouts that hold both
exist (the planner finds one with about 5 N).
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from planner.model.loader import read_toml
from planner.planning.transcription import plan_transcription
from planner.planning.transcription.check import check_states
from planner.planning.transcription.settings import resolve
from planner.planning.transcription.tables import step_payloads, step_rws
from planner.planning.validity import ValidityChecker
from planner.scenario import load_scenario, scenario_from_dict
from planner.shipped import SCENARIOS_DIR

PICK_KG = 1.0


def picking_at_the_end(kg: float):
    raw = copy.deepcopy(read_toml(SCENARIOS_DIR / "mopick_experiment.toml"))
    raw["waypoints"][-1].update(payload=kg, action="pick")
    return scenario_from_dict(raw, "pick_last.toml", SCENARIOS_DIR)


@pytest.fixture(scope="module")
def plain_and_pick():
    plain = load_scenario("mopick_experiment")
    return plain, plan_transcription(plain), picking_at_the_end(PICK_KG)


def test_waypoint_payloads():
    wh = load_scenario("warehouse")  # picks 0.5, places, picks 0.3, places at the last way-point
    assert wh.waypoint_payloads() == [(0.0, 0.5), (0.5, 0.0), (0.0, 0.3), (0.3, 0.0)]
    assert load_scenario("mopick_experiment").waypoint_payloads() == [(0.0,), (0.0,)]
    sc = picking_at_the_end(PICK_KG)
    st = resolve(sc)
    loads = step_payloads(sc, st.segment_of_step(), st.waypoint_steps)
    assert loads[-1] == (0.0, PICK_KG) and all(v == (0.0,) for v in loads[:-1])


def test_the_plain_solution_cannot_hold_the_pick(plain_and_pick):
    """The premise (so the next tests can fail): the layout chosen without the pick does not
    hold the part, and the independent check of the pick scenario says so."""
    _, plain_path, sc = plain_and_pick
    assert plain_path.ok, plain_path.reason
    last = plain_path.states[-1].config
    assert ValidityChecker(sc, 0.0)(last) and not ValidityChecker(sc, PICK_KG)(last)
    st = resolve(sc)
    P = np.array([s.platform for s in plain_path.states])
    B = np.array([s.bases for s in plain_path.states])
    rep = check_states(sc, st, P, B, step_rws(sc, st.segment_of_step(), st.waypoint_steps), tol=st.tol)
    assert not rep.ok
    assert {e for e, _, _ in rep.violations} == {st.steps}, rep.summary(10)
    assert any("validity checker: margin" in what for _, what, _ in rep.violations), rep.summary(10)
    assert rep.margins[-1] < sc.planning.margin_min


def test_the_last_way_point_holds_both_payloads(plain_and_pick):
    _, _, sc = plain_and_pick
    path = plan_transcription(sc)
    assert path.ok, path.reason
    last = path.states[-1].config
    np.testing.assert_allclose(last.platform, sc.waypoints[-1].platform, atol=1e-9)
    for kg in (0.0, PICK_KG):
        chk = ValidityChecker(sc, kg)
        assert chk(last), f"the last way-point does not hold {kg} kg: {chk.explain(last)}"
        assert chk.margin(last) >= sc.planning.margin_min
