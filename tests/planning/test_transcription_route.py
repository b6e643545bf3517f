"""The transcription's floor-routed initial guess (:mod:`planner.planning.transcription.route`):
every base's route stays outside every obstacle inflated by its radius and the clearance,
the platform reaches each way-point, and the planner starts from the routes when the
independent check finds them nearer to valid than the straight lines (on mopick_test the
straight lines drive the bases through the boxes; the routes do not), keeping the straight
lines on a tie; ``guess="straight"`` (mopick_test's own ``[transcription]`` setting, the
thesis' reproduction) is the thesis' guess alone."""

from __future__ import annotations

import numpy as np
import pytest
from shapely.geometry import LineString

from planner.collision.floor_plan import inflated
from planner.errors import InputError
from planner.planning.transcription import plan_transcription
from planner.planning.transcription.route import routed_guess
from planner.scenario import load_scenario


def test_routes_keep_every_base_clear_of_the_obstacles():
    sc = load_scenario("mopick_test")
    path, info = routed_guess(sc)
    assert sum(s["detours"] for s in info["segments"]) > 0  # the straight lines are blocked here
    c = sc.planning.clearance
    B = np.array([s.bases for s in path.states])
    for j, b in enumerate(sc.robot.bases):
        track = LineString(B[:, j, :2])
        for o in sc.obstacles:
            if o.top + c > 0:
                assert not track.intersects(inflated(o, b.radius, c)), (b.name, o.name)
    assert np.allclose(B[:, :, 2], sc.start.bases[:, 2])  # yaws held
    seg = np.array([s.segment for s in path.states])
    for k, wp in enumerate(sc.waypoints):
        assert np.allclose(path.states[int(np.where(seg == k)[0][-1])].platform, wp.platform)


def test_the_planner_starts_from_the_routes_when_they_are_nearer_to_valid():
    """Stopped before its first iteration, the start point shows the guess: from the routes
    no row or bound is violated by more than IPOPT's push into the bounds; from the straight
    lines (the old start) the clearance rows are violated by decimetres."""
    sc = load_scenario("mopick_test")
    assert sc.transcription.guess == "straight"
    routed = plan_transcription(sc, time_limit=0.0, accept_iterate=False, guess="best")
    straight = plan_transcription(sc, time_limit=0.0, accept_iterate=False)  # the scenario's setting
    g = routed.extra["guess"]
    assert g["chosen"] == "floor routes" == routed.extra["initial"]
    assert g["scores"]["floor routes"] < g["scores"]["straight lines"]
    assert straight.extra["guess"] is None and straight.extra["initial"] == "straight lines"
    assert straight.extra["start_violation"]["max"] > 0.1
    assert routed.extra["start_violation"]["max"] < 0.1 * straight.extra["start_violation"]["max"]
    assert g["seed_fit"]["speed_ratio"] <= 1.0  # dt fitted to the routes' speeds


def test_a_tie_keeps_the_straight_lines():
    """Without obstacles the routes are the straight lines: both guesses score the same."""
    from dataclasses import replace

    sc = load_scenario("mopick_test")
    free = replace(sc, obstacles=())
    p = plan_transcription(free, time_limit=0.0, accept_iterate=False, guess="best")
    g = p.extra["guess"]
    assert g["scores"]["straight lines"] == pytest.approx(g["scores"]["floor routes"], abs=1e-9)
    assert g["chosen"] == "straight lines" and p.extra["waypoint_steps"] == list(sc.transcription.waypoint_steps)


def test_guess_is_validated():
    with pytest.raises(InputError, match="guess"):
        plan_transcription(load_scenario("mopick_experiment"), guess="curved")
