"""The geometric path: passes through every planned state, diff-drive headings follow the
travel direction, every piece is valid under the planner's own ValidityChecker (with the
real obstacles), stops where the scenario says, bad paths are refused."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from planner.collision.world import CollisionWorld
from planner.errors import InputError
from planner.model.config import Configuration
from planner.planning.validity import ValidityChecker
from planner.timing.geometric import build_geometric_path, default_blend, heading_splits, polyline_path
from planner.timing.joint_space import base_kinematics, pack, unpack
from timing_cases import rrt_path, scenario


@pytest.fixture(scope="module")
def geo():
    return build_geometric_path(scenario(), rrt_path())


def _all_samples(piece, k=400):
    s = np.linspace(0.0, piece.length, k)
    return s, piece(s), piece(s, 1)


def _closest_to_planned_states(g):
    """Per planned state, the least largest-coordinate distance of the curve's knots to it
    (platform and base x, y: the yaw of aligned bases is their heading)."""
    n = 3
    X = pack(np.array([s.platform for s in rrt_path().states]), np.array([s.bases for s in rrt_path().states]))
    pts = np.vstack([pc(pc.knots()) for pc in g.pieces])
    cols = np.r_[np.arange(n), n + np.ravel([[3 * j, 3 * j + 1] for j in range(4)])]
    return np.array([np.min(np.abs(pts[:, cols] - x[cols]).max(axis=1)) for x in X])


def test_stop_and_turn_passes_through_every_planned_state():
    assert _closest_to_planned_states(build_geometric_path(scenario(), rrt_path(), drive="stop")).max() < 1e-9


def test_smooth_runs_pass_through_every_stop_and_near_every_planned_state(geo):
    d = _closest_to_planned_states(geo)
    assert d[geo.splits].max() < 1e-9  # the robot rests exactly where it stops
    assert d.max() <= default_blend(scenario().robot, geo.aligned)  # corners are cut by less than the blend's half-width
    assert d.max() > 1e-3  # (and they are cut: the curve does not stop at every corner)


def test_pieces_are_continuous_and_start_at_the_start(geo):
    start = pack(scenario().start.platform[None], scenario().start.bases[None])[0]
    np.testing.assert_allclose(geo.pieces[0].start, start, atol=1e-12)
    for a, b in zip(geo.pieces[:-1], geo.pieces[1:]):
        np.testing.assert_allclose(a.end, b.start, atol=1e-9)


def test_diff_drive_bases_move_along_their_heading(geo):
    r = scenario().robot
    assert geo.aligned == (0, 1, 2, 3)
    for pc in geo.pieces:
        s, X, dX = _all_samples(pc)
        _, B = unpack(X, 3)
        _, dB = unpack(dX, 3)
        bk = base_kinematics(r, B, dB)
        if pc.kind == "turn":  # only yaws move
            assert np.abs(dX[:, :3]).max() < 1e-12 and np.abs(dB[..., :2]).max() < 1e-12
        else:
            assert np.abs(bk.lateral).max() <= 1e-3 * max(1e-9, np.abs(bk.forward).max())


def test_every_piece_is_valid_for_the_planners_checker(geo):
    sc = scenario()
    world = CollisionWorld(sc.robot, sc.obstacles, 0.0, sc.planning.d_min)  # real obstacles
    ch = ValidityChecker(sc, 0.0, world=world)
    for pc in geo.pieces:
        s, X, _ = _all_samples(pc, 300)
        P, B = unpack(X, 3)
        assert all(ch(Configuration(P[k], B[k])) for k in range(len(s))), pc.kind


def test_stops_at_a_waypoint_with_an_action():
    sc = scenario()
    # P2 becomes a pick: the robot must rest at the last state of segment 0
    wps = list(sc.waypoints)
    wps[0] = dataclasses.replace(wps[0], action="pick")
    sc2 = dataclasses.replace(sc, waypoints=tuple(wps))
    g = build_geometric_path(sc2, rrt_path(), align_heading=False)
    seg = np.array([s.segment for s in rrt_path().states])
    assert int(np.where(seg == 0)[0][-1]) in g.splits
    ends = [pc.end for pc in g.pieces]
    P2 = np.asarray(sc.waypoints[0].platform)
    assert min(np.abs(e[:3] - P2).max() for e in ends) < 1e-9


def test_heading_splits_at_reversal_and_sharp_turn():
    r = scenario().robot
    X = np.zeros((5, 15))
    X[:, 3] = [0.0, 1.0, 0.5, 0.5, 0.5]  # base M1 goes +x, comes back, stops
    X[:, 4] = [0.0, 0.0, 0.0, 0.0, 1.0]  # then drives +y
    assert heading_splits(r, X, (0,), np.radians(15)) == [1, 2, 3]


def test_polyline_turns_then_drives_straight():
    g = polyline_path(scenario(), rrt_path())
    kinds = [p.kind for p in g.pieces]
    assert set(kinds) <= {"turn", "edge"} and kinds.count("edge") == len(rrt_path().states) - 1
    for pc in g.pieces:
        assert len(pc.s) == 2


def test_bad_paths_are_refused():
    p = rrt_path()
    failed = dataclasses.replace(p, status="failed", reason="no solution")
    with pytest.raises(InputError, match="status"):
        build_geometric_path(scenario(), failed)
    other = dataclasses.replace(p, robot="FASTKIT")
    with pytest.raises(InputError, match="robot"):
        build_geometric_path(scenario(), other)
    short = dataclasses.replace(p, states=p.states[:1])
    with pytest.raises(InputError, match="at least 2"):
        build_geometric_path(scenario(), short)
