"""Validity checker: each kind of invalid configuration is caught and explained, and edges
are sampled finely enough that a cable cannot jump over an obstacle."""

from __future__ import annotations

import numpy as np
import pytest

from planner.model.config import Configuration
from planner.planning.validity import ValidityChecker, interpolate
from planner.scenario import load_scenario, scenario_from_dict
from planner.wrench import capacity_margin, required_wrench_set


@pytest.fixture(scope="module")
def mopick():
    sc = load_scenario("mopick_test")
    return sc, ValidityChecker(sc)


def test_start_valid_with_the_exact_margin(mopick):
    sc, v = mopick
    verdict = v.explain(sc.start)
    assert verdict.valid and v(sc.start)
    ref = capacity_margin(sc.robot, sc.start, required_wrench_set(sc.robot, sc.start, 0.0, sc.planning.rws_box))
    assert verdict.margin == pytest.approx(ref.margin, abs=1e-9)


def test_reasons(mopick):
    sc, v = mopick
    far = Configuration.of(sc.robot, [0.8, 2.0, 0.5], [[7.0, 5.0, 0], [0.0, 2.8, 0], [0.0, 1.2, 0], [1.6, 1.2, 0]])
    assert v.explain(far).reason == "cable_length" and not v(far)
    high = Configuration.of(sc.robot, [0.8, 2.0, 1.1], sc.start.bases)
    e = v.explain(high)
    assert e.reason == "margin" and "binding" in e.detail and not v(high)
    hit = Configuration.of(sc.robot, [0.8, 2.0, 0.3], sc.start.bases)
    e = v.explain(hit)
    assert e.reason == "collision" and "table-A" in e.detail and not v(hit)


def test_payload_lowers_the_margin(mopick):
    sc, v = mopick
    heavy = ValidityChecker(sc, payload=0.5)
    assert heavy.margin(sc.start) < v.margin(sc.start)


def test_interpolation_goes_the_short_way_in_yaw(mopick):
    sc, _ = mopick
    c0 = Configuration.of(sc.robot, [0, 0, 0.5], [[1, 1, 3.0], [-1, 1, 0], [-1, -1, 0], [1, -1, 0]])
    c1 = Configuration.of(sc.robot, [0, 0, 0.5], [[1, 1, -3.0], [-1, 1, 0], [-1, -1, 0], [1, -1, 0]])
    _, bases = interpolate(c0, c1, np.array([0.5]))
    assert abs(abs(bases[0, 0, 2]) - np.pi) < 1e-9


def test_thin_wall_is_not_jumped_over():
    """A 2 cm wall under the cables: the straight edge moves the platform and all bases 1 m
    sideways, sweeping a cable across the wall's top edge; the end points are both valid."""
    raw = {
        "name": "wall", "robot": "mopick",
        "floor": {"bounds": [[-3.0, -3.0], [4.0, 3.0]]},
        "obstacles": [{"shape": "box", "name": "wall", "center": [0.4, 0.0, 0.45], "size": [0.02, 1.0, 0.9]}],
        "start": {"platform": [0.0, -1.0, 0.5], "bases": [[0.8, -0.2, 0], [-0.8, -0.2, 0], [-0.8, -1.8, 0], [0.8, -1.8, 0]]},
        "waypoints": [{"platform": [0.0, 1.0, 0.5]}],
        "planning": {"margin_min": 0.0, "clearance": 0.01, "d_min": 0.6},
    }
    sc = scenario_from_dict(raw, "wall.toml")
    v = ValidityChecker(sc)
    c0 = sc.start
    shift = np.array([0.0, 2.0, 0.0])
    c1 = Configuration.of(sc.robot, c0.platform + shift, c0.bases + shift)
    # both ends are valid, and the wall stands between M1's cable positions
    assert v(c0) and v(c1)
    assert v.samples(c0, c1) >= int(2.0 / (2 * 0.01))
    mid = Configuration.of(sc.robot, c0.platform + shift / 2, c0.bases + shift / 2)
    assert v.explain(mid).reason == "collision"
    assert not v.motion(c0, c1)
