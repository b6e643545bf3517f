"""Edges are checked as they are driven: a diff-drive base with a free yaw turns to its
heading, drives and turns back (planner.planning.drive); the planners' check, the timing and
the verifier agree on rooms the project did not write."""

from __future__ import annotations

import numpy as np
import pytest

from planner.model.config import Configuration
from planner.planning.drive import aligned_bases, edge_phases
from planner.planning.multi_segment import plan_scenario
from planner.planning.validity import ValidityChecker, bases_keep_apart
from planner.rooms import RoomRequest, generate_rooms
from planner.scenario import load_scenario
from planner.pipeline import time_and_export


@pytest.fixture(scope="module")
def rooms():
    return generate_rooms(RoomRequest("mopick", count=3, seed=1))


def test_edge_phases_turn_drive_turn():
    sc = load_scenario("mopick_test")
    al = aligned_bases(sc.robot)
    assert al == (0, 1, 2, 3)
    c0 = sc.start
    b1 = np.array(c0.bases, dtype=float)
    b1[0, :2] += [0.0, 0.3]  # base M1 drives along +y: heading pi/2 (or -pi/2 backwards)
    c1 = Configuration(c0.platform, b1)
    phases = edge_phases(al, c0, c1)
    assert [k for k, _, _ in phases] == ["turn", "drive", "turn"]
    turned = np.asarray(phases[0][2].bases)
    assert abs(abs(turned[0, 2]) - np.pi / 2) < 1e-12
    np.testing.assert_array_equal(turned[1:, 2], np.asarray(c0.bases)[1:, 2])
    np.testing.assert_array_equal(np.asarray(phases[2][2].bases), b1)
    assert edge_phases(al, c0, c0) == [("drive", c0, c0)]


def test_recorded_edge_valid_at_held_yaw_is_rejected_at_its_heading(rooms):
    """Recorded case (room seed 1, an RRTConnect path of the old checker): the edge passes
    with the yaws held, but the bases' heading turns their octagonal contacts and the margin
    falls below margin_min; the timing then failed verification."""
    sc = rooms[0].scenario
    c0 = Configuration(np.array([2.2102122902075103, 3.426549478411335, 0.560919328989823]),
                       np.array([[2.920992619166916, 4.024210311624267, 0.0], [1.230399476889467, 4.272050956837549, 0.0],
                                 [1.4005362094662204, 2.633856357251127, 0.0], [3.107302527303217, 2.6273869095359728, 0.0]]))
    c1 = Configuration(np.array([2.2565, 3.3242, 0.5787]),
                       np.array([[3.080241686227221, 3.9105961639216225, 0.0], [1.2430778735653476, 4.229930723207687, 0.0],
                                 [1.4993836778991176, 2.550709209176643, 0.0], [3.1183034348593486, 2.509152579178368, 0.0]]))
    chk = ValidityChecker(sc, sc.payloads()[2])
    assert chk(c0) and chk(c1)
    assert chk.straight(c0, c1)  # what the planners checked before: yaws held
    assert not chk.motion(c0, c1)
    reason, text = chk.explain_motion(c0, c1)
    assert reason == "margin" and "of the" in text


def test_bases_keep_apart_finds_the_closest_approach_between_samples():
    b0 = np.array([[0.0, 0.0, 0.0], [2.0, 0.05, 0.0]])
    b1 = np.array([[2.0, 0.0, 0.0], [0.0, 0.05, 0.0]])  # they cross 5 cm apart at s = 0.5
    assert not bases_keep_apart(b0, b1, 0.1)
    assert bases_keep_apart(b0, b1, 0.049)
    assert bases_keep_apart(b0, b0, 2.0)


@pytest.mark.parametrize("method", ["cubic", "toppra", "ruckig"])
def test_paths_planned_valid_in_generated_rooms_time_and_verify(rooms, method, tmp_path):
    for room in rooms[:2]:
        path = plan_scenario(room.scenario, "RRTConnect", 10.0, 1)
        assert path.ok, (room.name, path.reason)
        rep = time_and_export(room.scenario, path, method, tmp_path / f"{room.name}_{method}")
        assert rep.ok, (room.name, method, rep.message)
