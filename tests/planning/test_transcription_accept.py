"""Accepting IPOPT's last iterate when it stops without converging
(:mod:`planner.planning.transcription.accept`): a valid path that only moves faster than the
speed limits at the NLP's dt is returned with dt raised to meet them, checked again in full;
an iterate with any other violation is still a failure; ``accept_iterate=False`` keeps the
old behaviour."""

from __future__ import annotations

import numpy as np
import pytest

from planner.planning.multi_segment import plan_scenario
from planner.planning.transcription import plan_transcription
from planner.planning.validity import ValidityChecker
from planner.scenario import load_scenario


@pytest.fixture(scope="module")
def experiment():
    sc = load_scenario("mopick_experiment")
    seed = plan_scenario(sc, "RRTConnect", 5.0, 3)
    assert seed.ok, seed.reason
    return sc, seed


def test_a_stopped_iterate_too_fast_at_dt_is_accepted_with_dt_raised(experiment):
    """The RRTConnect seed resampled to the default steps (not fitted) needs the bases
    faster than 0.3 m/s at dt = 0.5 s; IPOPT stopped before its first iteration leaves it
    as it is. The old behaviour fails on the speeds; accepted, dt is raised until every
    speed meets its limit and the path is valid state by state and edge by edge."""
    sc, seed = experiment
    old = plan_transcription(sc, initial=seed, fit_seed=False, time_limit=0.0, accept_iterate=False)
    assert old.status == "failed" and "speed" in old.reason and old.extra["accepted_iterate"] is None
    p = plan_transcription(sc, initial=seed, fit_seed=False, time_limit=0.0)
    assert p.ok and p.reason == "", p.reason
    acc = p.extra["accepted_iterate"]
    assert acc["ipopt_status"] == p.extra["ipopt_status"] == "User_Requested_Stop"
    assert acc["dt_from"] == 0.5 and acc["dt_to"] == p.extra["dt"] > 0.5 and acc["speed_ratio"] > 1.0
    assert p.extra["profile_time"] == sc.transcription.profile_time == 40.0  # set by the scenario: kept
    # independently: the speeds at the new dt, every state and every edge
    P = np.array([s.platform for s in p.states])
    B = np.array([s.bases for s in p.states])
    dt = p.extra["dt"]
    assert np.linalg.norm(np.diff(P, axis=0), axis=1).max() / dt <= min(c.speed for c in sc.robot.cables)
    for j, b in enumerate(sc.robot.bases):
        assert np.linalg.norm(np.diff(B[:, j, :2], axis=0), axis=1).max() / dt <= b.speed
    pay = sc.payloads()
    cf = p.configurations()
    for e in range(len(cf) - 1):
        chk = ValidityChecker(sc, pay[p.states[e + 1].segment])
        assert chk.explain(cf[e + 1]).valid and chk.motion(cf[e], cf[e + 1]), e
    assert min(s.margin for s in p.states) >= sc.planning.margin_min


def test_an_iterate_with_other_violations_is_not_accepted():
    """The straight-line guess of mopick_experiment drives a base through the crate: IPOPT
    stopped at once leaves it there, and no dt makes that valid."""
    sc = load_scenario("mopick_experiment")
    p = plan_transcription(sc, time_limit=0.0, guess="straight")
    assert p.status == "failed" and p.extra["accepted_iterate"] is None
    assert "User_Requested_Stop" in p.reason and "crate" in p.reason and "more time" in p.reason, p.reason


def test_accept_iterate_is_validated():
    from planner.errors import InputError

    with pytest.raises(InputError, match="accept_iterate"):
        plan_transcription(load_scenario("mopick_experiment"), accept_iterate="yes")
