"""Smooth base curves of diff-drive bases (issue 17): corner blends stay close to the
planned polyline with bounded curvature, the bases follow the unicycle constraint along
them (heading along the travel, turning on the spot only where they stand), toppra keeps
their wheel rims within the base speed, reversals are stops, and robots without aligned
diff-drive bases are timed exactly as before."""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np
from hypothesis import assume, given
from hypothesis import strategies as st

from conftest import examples
from planner.model.variants import mobility_variant
from planner.timing.geometric import build_geometric_path, smooth_run_pieces
from planner.timing.headings import blend_corners, heading_profile, reversal_indices
from planner.timing.joint_space import pack, unpack, wheel_rims
from planner.timing.limits import default_limits
from planner.timing.report import limit_use
from planner.timing.toppra_param import solve_refined
from planner.timing.trajectory import Trajectory

sys.path.insert(0, str(Path(__file__).resolve().parent))
from timing_cases import rrt_path, scenario  # noqa: E402


def _polyline(rng, k: int, d: int, still: float = 0.0):
    """k random vertices in d columns and their largest-displacement parameter s; with
    probability ``still`` a column stands still on an edge."""
    X = np.cumsum(rng.uniform(-1.0, 1.0, size=(k, d)), axis=0)
    for i in range(1, k):
        for c in range(d):
            if rng.random() < still:
                X[i, c] = X[i - 1, c]
    s = np.concatenate([[0.0], np.cumsum(np.abs(np.diff(X, axis=0)).max(axis=1))])
    keep = np.r_[True, np.diff(s) > 1e-6]
    return s[keep], X[keep]


@examples(30)
@given(seed=st.integers(0, 10_000), k=st.integers(2, 8), width=st.floats(0.05, 0.6))
def test_blend_keeps_the_ends_and_stays_within_its_width(seed, k, width):
    s, X = _polyline(np.random.default_rng(seed), k, 4, still=0.3)
    assume(len(s) >= 2)
    h = 0.01
    su, Xu = blend_corners(s, X, width, h)
    np.testing.assert_array_equal(Xu[0], X[0])
    np.testing.assert_array_equal(Xu[-1], X[-1])
    assert su[0] == 0.0 and su[-1] == s[-1] and np.all(np.diff(su) > 0)
    ref = np.stack([np.interp(su, s, X[:, c]) for c in range(X.shape[1])], axis=1)
    # every column is 1-Lipschitz in s, so an average over [s - w, s + w] is within w
    assert np.abs(Xu - ref).max() <= width + 2 * h


@examples(30)
@given(seed=st.integers(0, 10_000), width=st.floats(0.1, 0.5), turn=st.floats(0.05, np.pi / 2))
def test_blended_corner_is_curvature_bounded_and_straight_elsewhere(seed, width, turn):
    """A corner turning by up to 90 deg between edges longer than the blend: curvature at
    most 4 / width (the cubic B-spline kernel's peak 4 / (3 w) times a derivative jump
    2 sin(turn / 2) over a speed of at least cos(turn / 2)), continuous, and the edges are
    followed exactly away from the corner."""
    rng = np.random.default_rng(seed)
    a = rng.uniform(-np.pi, np.pi)
    L1, L2 = rng.uniform(2.2, 4.0, 2) * width
    e1 = np.array([np.cos(a), np.sin(a)])
    e2 = np.array([np.cos(a + turn), np.sin(a + turn)])
    P = np.array([[0.0, 0.0], L1 * e1, L1 * e1 + L2 * e2])
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(P, axis=0), axis=1))])
    h = width / 100
    su, Q = blend_corners(s, P, width, h)
    d1 = np.gradient(Q, su, axis=0)
    d2 = np.gradient(d1, su, axis=0)
    inner = slice(3, -3)
    kappa = np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / np.linalg.norm(d1, axis=1) ** 3
    assert kappa[inner].max() * width <= 4.0 + 0.05
    assert np.abs(np.diff(kappa[inner])).max() * width <= 50 * h / width + 1e-9  # no jump
    far = (su < L1 - 1.01 * width) | (su > L1 + 1.01 * width)
    ref = np.stack([np.interp(su, s, P[:, c]) for c in range(2)], axis=1)
    assert np.abs(Q - ref)[far].max() < 1e-9


@examples(30)
@given(seed=st.integers(0, 10_000), k=st.integers(2, 7), yaw0=st.floats(-3.0, 3.0))
def test_heading_profile_is_the_unicycle_heading_where_the_base_moves(seed, k, yaw0):
    """Base x, y (columns 0, 1) stand still on some edges while another column moves."""
    rng = np.random.default_rng(seed)
    s, X = _polyline(rng, k, 3, still=0.4)
    assume(len(s) >= 2)
    su, Xu = blend_corners(s, X, 0.3, 0.01)
    dxy = np.gradient(Xu[:, :2], su, axis=0)
    out = heading_profile(su, dxy, yaw0)
    moves = np.hypot(*np.diff(X[:, :2], axis=0).T).max() > 1e-9
    assert (out is not None) == moves
    if out is None:
        return
    yaw, turned = out
    sp = np.hypot(dxy[:, 0], dxy[:, 1])
    mov = sp > 1e-3 * sp.max()
    lateral = -dxy[:, 0] * np.sin(yaw) + dxy[:, 1] * np.cos(yaw)
    assert np.abs(lateral[mov]).max() <= 1e-12 * max(1.0, sp.max())  # the unicycle constraint
    assert np.abs(np.diff(yaw)).max() < np.pi / 2  # continuous: never flips by pi
    if turned:  # moves from s = 0: yaw[0] is its heading, not yaw0
        assert mov[0]
    else:
        assert abs(yaw[0] - yaw0) < 1e-9


def test_reversal_indices_skip_standing_edges():
    P = np.array([[0, 0], [1, 0], [1, 0], [0.5, 0.1], [0.5, 1.0], [1.5, 1.0]], dtype=float)
    # +x, stands, back (reversal at 1), then a 90-deg-ish turn (no reversal), then 90 deg right
    assert reversal_indices(P) == [1]


def _random_run(rng, robot, k):
    """Planned MoPICK configurations (k, 15): a point-mass platform and four bases, each
    base standing still on some edges, corners of at most 90 deg (no reversal)."""
    n = 3
    V = np.zeros((k, n + 3 * robot.p))
    V[0, :3] = [2.0, 2.0, 0.6]
    V[1:, :3] = V[0, :3] + np.cumsum(rng.uniform(-0.3, 0.3, size=(k - 1, 3)), axis=0)
    for j in range(robot.p):
        a = rng.uniform(-np.pi, np.pi)
        p = np.array([rng.uniform(0, 4), rng.uniform(0, 4)])
        V[0, n + 3 * j:n + 3 * j + 2] = p
        for i in range(1, k):
            if rng.random() < 0.3:
                step = np.zeros(2)
            else:
                a += rng.uniform(-np.pi / 2, np.pi / 2)
                step = rng.uniform(0.2, 0.8) * np.array([np.cos(a), np.sin(a)])
            p = p + step
            V[i, n + 3 * j:n + 3 * j + 2] = p
        V[:, n + 3 * j + 2] = rng.uniform(-np.pi, np.pi)  # the rest yaw the planner held
    return V


@examples(6)
@given(seed=st.integers(0, 10_000), k=st.integers(3, 6))
def test_smooth_run_follows_the_unicycle_and_toppra_keeps_the_wheel_rims(seed, k):
    rng = np.random.default_rng(seed)
    sc = scenario()
    robot = sc.robot
    V = _random_run(rng, robot, k)
    yaws = V[0, 5::3].copy()
    pieces, out_yaws = smooth_run_pieces(robot, V, np.zeros(k, dtype=int), 0.05, (0, 1, 2, 3), yaws,
                                         [0.0], 0.3)
    run = pieces[-1]
    assert [p.kind for p in pieces[:-1]] in ([], ["turn"])
    np.testing.assert_allclose(pieces[0].start[:3], V[0, :3], atol=1e-12)
    np.testing.assert_allclose(run.end[:3], V[-1, :3], atol=1e-9)
    s = np.linspace(0.0, run.length, 3000)
    _, B = unpack(run(s), 3)
    _, dB = unpack(run(s, 1), 3)
    sp = np.hypot(dB[..., 0], dB[..., 1])
    lat = np.abs(-dB[..., 0] * np.sin(B[..., 2]) + dB[..., 1] * np.cos(B[..., 2]))
    assert lat.max() <= 2e-3 * sp.max()  # sideways at most 0.2 % of the top speed (verifier: 1 %)
    np.testing.assert_allclose(out_yaws, B[-1, :, 2], atol=1e-9)
    lim = default_limits(robot)
    tp = solve_refined(robot, run, lim, [0.0])
    one = Trajectory(robot, "toppra", [tp], [0.0], lim)
    st_ = one.evaluate(one.dense_times())
    v, a, _ = limit_use(robot, lim, st_)
    assert v.ratio <= 1.0 and a.ratio <= 1.0
    _, Bt = unpack(st_.X, 3)
    _, dBt = unpack(st_.dX, 3)
    assert wheel_rims(robot, Bt, dBt).max() <= lim.base_speed.max() * (1 + 1e-9)


def test_holonomic_and_fixed_bases_are_timed_as_before():
    sc = scenario()
    for mob in ("holonomic", "fixed"):
        r = mobility_variant(sc.robot, mob)
        sc2 = dataclasses.replace(sc, robot=r)
        a = build_geometric_path(sc2, rrt_path(), validate=False, drive="smooth")
        b = build_geometric_path(sc2, rrt_path(), validate=False, drive="stop")
        assert a.aligned == () and a.splits == b.splits and len(a.pieces) == len(b.pieces)
        for p, q in zip(a.pieces, b.pieces):
            np.testing.assert_array_equal(p.s, q.s)
            np.testing.assert_array_equal(p.X, q.X)


def test_smooth_drive_stops_only_at_task_stops_and_reversals():
    sc = scenario()
    g = build_geometric_path(sc, rrt_path(), validate=False)
    X = pack(np.array([s.platform for s in rrt_path().states]), np.array([s.bases for s in rrt_path().states]))
    rev = {i for j in range(4) for i in reversal_indices(X[:, 3 + 3 * j:5 + 3 * j])}
    assert set(g.splits) == {0, len(X) - 1} | rev
    assert len(build_geometric_path(sc, rrt_path(), validate=False, drive="stop").splits) > len(g.splits)


def test_cli_time_drive_stop_is_the_old_method_and_recorded(tmp_path):
    import json

    from planner.cli import time_cmd
    from timing_cases import cli, exported, path_file

    rc, out, err = cli(time_cmd, ["time", str(path_file()), "--method", "toppra", "--drive", "stop", "--rate", "50",
                                  "--out", str(tmp_path / "stop")])
    assert rc == 0, out + err
    stop = json.loads((tmp_path / "stop" / "trajectory.json").read_text())["metadata"]
    smooth = json.loads(Path(exported("toppra").files["json"]).read_text())["metadata"]
    assert (stop["parametrization"]["drive"], smooth["parametrization"]["drive"]) == ("stop", "smooth")
    assert stop["parametrization"]["pieces"] > smooth["parametrization"]["pieces"]
    assert stop["duration"] > smooth["duration"]


def test_straighten_bases_removes_a_reversal_with_valid_edges_only():
    """A base that drives +x, backs up and drives on: the partial shortcut straightens it;
    the stops, the other bases, the platform and every yaw stay as planned, and every edge
    passes the planners' own edge check."""
    from planner.model.config import Configuration
    from planner.planning.validity import ValidityChecker
    from planner.timing.base_shortcut import straighten_bases
    from planner.timing.geometric import displacement

    sc = scenario()
    x0 = pack(np.asarray(sc.start.platform)[None], np.asarray(sc.start.bases)[None])[0]
    X = np.repeat(x0[None], 5, axis=0)
    X[:, 3] += [0.0, 0.3, 0.2, 0.5, 0.6]  # base M1: forward, back, forward (reversals at 1 and 2)
    X[:, 0] += np.linspace(0.0, 0.2, 5)  # the platform moves along
    seg = np.zeros(5, dtype=int)
    s = np.concatenate([[0.0], np.cumsum(displacement(sc.robot, np.diff(X, axis=0)))])
    assert reversal_indices(X[:, 3:5]) == [1, 2]
    Y = straighten_bases(sc, X, seg, [0, 4], (0, 1, 2, 3), s)
    assert reversal_indices(Y[:, 3:5]) == []
    np.testing.assert_array_equal(Y[[0, 4]], X[[0, 4]])
    other = np.setdiff1d(np.arange(X.shape[1]), [3, 4])
    np.testing.assert_array_equal(Y[:, other], X[:, other])
    ch = ValidityChecker(sc, 0.0)

    def c(x):
        return Configuration(x[:3], x[3:].reshape(-1, 3))

    assert all(ch.motion(c(Y[i]), c(Y[i + 1])) for i in range(4))
