"""The one path re-check (planner.planning.path_check): which payloads each state holds, and a
way-point state that holds the load carried in but not the one carried out is refused."""

from __future__ import annotations

import dataclasses

import pytest

from planner.planning.hybrid import validate_seed
from planner.planning.multi_segment import plan_scenario
from planner.planning.path_check import PathChecker, state_payloads
from planner.scenario import load_scenario


@pytest.fixture(scope="module")
def planar():
    sc = load_scenario("planar_2base")
    return sc, plan_scenario(sc, "RRTConnect", 2.0, 2)


def test_state_payloads_hold_both_loads_at_a_pick():
    wh = load_scenario("warehouse")
    segs = [0, 0, 0, 1, 1, 2, 3, 3]
    loads = state_payloads(wh, segs)
    carried = wh.payloads()
    at_wp = wh.waypoint_payloads()
    assert loads == [(carried[0],), (carried[0],), at_wp[0], (carried[1],), at_wp[1], at_wp[2], (carried[3],),
                     at_wp[3]]
    assert any(len(t) == 2 for t in loads)


def _heavy_last_pick(sc, kg: float):
    """``sc`` with a pick of ``kg`` at its last way-point (carried out of it, by no segment)."""
    wps = list(sc.waypoints)
    wps[-1] = dataclasses.replace(wps[-1], payload=kg)
    return dataclasses.replace(sc, waypoints=tuple(wps) if isinstance(sc.waypoints, tuple) else wps)


def test_a_last_pick_the_layout_cannot_hold_is_refused(planar):
    sc, path = planar
    assert path.ok and PathChecker(sc).first_failure(path) == ""
    heavy = _heavy_last_pick(sc, 200.0)
    # no segment carries the 200 kg: a check by segment payload alone (the benchmark's until
    # now) accepts the path; the last state stands at the way-point while it is picked
    assert all(PathChecker(heavy).segment(s.segment)(s.config) for s in path.states)
    why = PathChecker(heavy).first_failure(path)
    assert why.startswith(f"state {len(path.states) - 1} (segment {len(sc.waypoints)}) invalid with 200 kg"), why
    assert "200 kg" in validate_seed(heavy, path)


def test_dense_margins_include_every_state(planar):
    sc, path = planar
    mu = PathChecker(sc).dense_margins(path)
    assert len(mu) > len(path.states) and mu.min() >= sc.planning.margin_min - 1e-9
