"""The three parametrizations: within their limits, faster than the physical lower bound
allows no method to be, toppra fastest, cubic reuses the transcription's motion_profile,
ruckig moves on the planned straight edges, the dynamic constraint and the online mode."""

from __future__ import annotations

import numpy as np
import pytest

from planner.errors import InputError
from planner.planning.transcription.profile import motion_profile
from planner.timing import time_path
from planner.timing.geometric import build_geometric_path
from planner.timing.joint_space import pack
from planner.timing.limits import default_limits
from planner.timing.report import limit_use
from planner.timing.ruckig_param import OnlineStreamer, edge_trajectory, sigma_limits
from planner.timing.samples import sample_trajectory
from planner.timing.toppra_param import toppra_trajectory
from timing_cases import rrt_path, scenario


@pytest.fixture(scope="module")
def timed():
    return {m: time_path(scenario(), rrt_path(), m) for m in ("cubic", "toppra", "ruckig")}


def _lower_bound(path, robot) -> float:
    """No trajectory can be faster than the longest base path at its top speed."""
    B = np.array([s.bases for s in path.states])
    dist = np.linalg.norm(np.diff(B[:, :, :2], axis=0), axis=2).sum(axis=0)
    return float(np.max(dist / np.array([b.speed for b in robot.bases])))


@pytest.mark.parametrize("method", ["cubic", "toppra", "ruckig"])
def test_within_limits_and_above_the_lower_bound(timed, method):
    traj, rep, _ = timed[method]
    r = scenario().robot
    assert rep.within_limits, rep.summary()
    assert rep.duration == pytest.approx(traj.duration)
    assert rep.duration > _lower_bound(rrt_path(), r)
    # independently sampled, with the default limits
    v, a, j = limit_use(r, default_limits(r), traj.evaluate(np.linspace(0, traj.duration, 20001)), with_jerk=True)
    assert v.ratio <= 1.001 and a.ratio <= 1.001
    assert v.ratio > 0.99  # time-optimal or scaled to the limit: something is at its limit
    if method == "ruckig":
        assert rep.jerk is not None and rep.jerk.ratio <= 1.001
    else:
        assert rep.jerk is None


def test_toppra_is_fastest(timed):
    d = {m: timed[m][1].duration for m in timed}
    assert d["toppra"] < d["ruckig"] < d["cubic"]


def test_cubic_is_the_motion_profile_and_scales_with_duration(timed):
    traj, rep, geo = timed["cubic"]
    piece = traj.pieces[1]
    t, X, V = piece.profile(50.0)
    ref_t, ref_X, ref_V = motion_profile(piece.X, piece.times, 50.0)
    np.testing.assert_array_equal(t, ref_t)
    Xe, Ve, _, _, _ = piece.evaluate(t)
    np.testing.assert_allclose(Xe, ref_X, atol=1e-12)
    np.testing.assert_allclose(Ve, ref_V, atol=1e-12)
    np.testing.assert_allclose(Ve[[0, -1]], 0.0, atol=1e-12)  # clamped: at rest at both ends
    half, rep2, _ = time_path(scenario(), rrt_path(), "cubic", duration=rep.duration / 2)
    assert half.duration == pytest.approx(rep.duration / 2)
    assert rep2.velocity.ratio == pytest.approx(2 * rep.velocity.ratio, rel=1e-3)
    assert rep2.acceleration.ratio == pytest.approx(4 * rep.acceleration.ratio, rel=1e-3)
    assert not rep2.within_limits


def test_toppra_duration_slows_down_uniformly(timed):
    traj, rep, _ = timed["toppra"]
    slow, rep2, _ = time_path(scenario(), rrt_path(), "toppra", duration=2 * rep.duration)
    assert slow.duration == pytest.approx(2 * rep.duration)
    assert rep2.velocity.ratio == pytest.approx(rep.velocity.ratio / 2, rel=1e-3)
    with pytest.raises(InputError, match="shorter than the fastest"):
        time_path(scenario(), rrt_path(), "toppra", duration=0.5 * rep.duration)


def test_ruckig_moves_on_the_planned_edges(timed):
    traj, rep, geo = timed["ruckig"]
    for tp in traj.pieces:
        X0, X1 = tp.piece.X[0], tp.piece.X[-1]
        X, _, _, _, _ = tp.evaluate(np.linspace(0, tp.duration, 50))
        D = X1 - X0
        sig = (X - X0) @ D / (D @ D)
        assert np.abs(X - (X0 + sig[:, None] * D)).max() < 1e-9  # on the straight edge
        assert sig.min() > -1e-9 and sig.max() < 1 + 1e-9
    calc = traj.info["segment_calc_median_s"]
    assert calc < 2e-3  # a segment is computed in microseconds (tens on this machine)


def test_dynamic_constraint_keeps_the_required_wrench_feasible():
    sc = scenario()
    r = sc.robot
    # actuators 5 times faster (25 times the accelerations): the 1 kg platform then needs
    # more than its cables and bases can give while accelerating
    lim = default_limits(r).scaled(velocity=5.0, accel=25.0)
    geo = build_geometric_path(sc, rrt_path())
    geo.pieces = geo.pieces[:2]  # the first turn and the first run
    free, _ = toppra_trajectory(geo, lim, sc.payloads())
    dyn, _ = toppra_trajectory(geo, lim, sc.payloads(), dynamic=True, dynamic_margin=0.05)
    sf = sample_trajectory(sc, free, 1000.0)
    sd = sample_trajectory(sc, dyn, 1000.0)
    assert not sf.tda_feasible.all()  # without it some required wrenches leave the AWS
    assert sd.tda_feasible.all()
    assert dyn.duration > free.duration


def test_online_streamer_reaches_each_target_within_limits():
    sc = scenario()
    r = sc.robot
    lim = default_limits(r)
    states = rrt_path().states[:3]
    targets = [pack(np.asarray(s.platform)[None], np.asarray(s.bases)[None])[0] for s in states]
    st = OnlineStreamer(r, lim, rate=100.0)
    out = list(st.stream(targets))
    t = np.array([o[0] for o in out])
    X = np.array([o[1] for o in out])
    np.testing.assert_allclose(np.diff(t), 0.01)
    # ends at the last target at rest, passes through the middle one
    np.testing.assert_allclose(X[-1], targets[-1], atol=1e-9)
    np.testing.assert_allclose(out[-1][2], 0.0, atol=1e-9)
    assert np.min(np.abs(X - targets[1]).max(axis=1)) < 1e-9
    from planner.timing.trajectory import State

    s = State(t, X, np.array([o[2] for o in out]), np.array([o[3] for o in out]), None, np.zeros(len(t), int),
              np.zeros(len(t)))
    v, a, _ = limit_use(r, lim, s)
    assert v.ratio <= 1.001 and a.ratio <= 1.001
    # the same edge offline gives the same duration (within one control period)
    sl = sigma_limits(r, lim, targets[0], targets[1])
    off = edge_trajectory(targets[0], targets[1], sl)
    k = int(np.argmin(np.abs(X - targets[1]).max(axis=1)))
    assert abs(t[k] - off.duration) <= 0.0101
    # from a moving state (an initial push) it still converges to the target at rest
    push = np.zeros_like(targets[0])
    push[0] = 0.05
    st2 = OnlineStreamer(r, lim, rate=100.0)
    out2 = list(st2.stream(targets[1:2], start=(targets[0], push, np.zeros_like(push))))
    np.testing.assert_allclose(out2[-1][1], targets[1], atol=1e-9)
    assert np.median(st2.update_times) < 1e-3


def test_unknown_method_and_bad_options():
    with pytest.raises(InputError, match="unknown parametrization"):
        time_path(scenario(), rrt_path(), "linear")
    with pytest.raises(InputError, match="^dynamic: "):
        time_path(scenario(), rrt_path(), "cubic", dynamic=True)
    with pytest.raises(InputError, match="^duration: "):
        time_path(scenario(), rrt_path(), "cubic", duration=-1.0)


def test_times_at_inverts_the_path_state(timed):
    """The times at which a toppra piece reaches given path parameters (the knots' times
    the dense limit check adds) are those its path_state maps back."""
    traj = timed["toppra"][0]
    for tp in traj.pieces:
        tau = np.linspace(0.0, tp.duration, 300)
        s = tp.path_state(tau)[0]
        moving = np.r_[True, np.diff(s) > 1e-9]  # (where s stands still, any time of the rest)
        np.testing.assert_allclose(tp.times_at(s)[moving], tau[moving], atol=1e-6 * max(1.0, tp.duration))
