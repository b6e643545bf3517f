"""First-order model A t = B_b q_dot_b + l_dot against finite differences of the cable
lengths (independent geometry from the robot dict), and the joints each mobility keeps."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.linalg import expm
from scipy.spatial.transform import Rotation

import planner
from planner.kinematics import first_order_model
from planner.kinematics.first_order import MOBILITY_JOINTS, active_base_joints, twist_names
from planner.statics.snapshot import statics_at

from conftest import examples, planar3_r5_cases, reference_geometry, robot_cases
from kinematics_helpers import MOBILITIES, with_mobilities

def hat(w):
    return np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])


def moved_pose(model: str, pose: np.ndarray, t: np.ndarray, eps: float) -> np.ndarray:
    """Platform pose after moving with the twist ``t`` (model components) for ``eps`` s."""
    pose = np.asarray(pose, dtype=float)
    if model in ("point2", "planar3", "point3"):
        return pose + eps * t  # planar3: w_y is d theta_y / dt
    R0 = Rotation.from_euler("ZYX", pose[[5, 4, 3]]).as_matrix()
    R = expm(hat(t[3:]) * eps) @ R0
    yaw, pitch, roll = Rotation.from_matrix(R).as_euler("ZYX")
    return np.r_[pose[:3] + eps * t[:3], roll, pitch, yaw]


def moved_bases(bases: np.ndarray, model, q_dot_b: np.ndarray, eps: float) -> np.ndarray:
    """Base poses after the RPP joints moved with ``q_dot_b`` for ``eps`` s (first order)."""
    out = np.array(bases, dtype=float)
    for g, name in enumerate(model.base_joints):
        j = model.joint_base[g]
        kind = name.rsplit(":", 1)[1]
        c, s = np.cos(bases[j][2]), np.sin(bases[j][2])
        if kind == "yaw":
            out[j, 2] += eps * q_dot_b[g]
        elif kind == "x":
            out[j, :2] += eps * q_dot_b[g] * np.array([c, s])
        else:
            out[j, :2] += eps * q_dot_b[g] * np.array([-s, c])
    return out


def lengths_at(case, pose, bases):
    return reference_geometry(dataclasses.replace(case, platform=pose, bases=bases))[3]


@examples(60)
@given(case=st.one_of(robot_cases(r_values=(0, 1, 2)), planar3_r5_cases()),
       mob=st.lists(st.sampled_from(MOBILITIES), min_size=1, max_size=4), seed=st.integers(0, 2**31))
def test_cable_rates_match_finite_differences(case, mob, seed):
    """l_dot = A t - B_b q_dot_b equals the central difference of the cable lengths when
    the platform moves with twist t and each base along its active RPP joints."""
    case = with_mobilities(case, mob)
    fm = first_order_model(case.robot, case.config)
    rng = np.random.default_rng(seed)
    t = rng.uniform(-1, 1, fm.n)
    q = rng.uniform(-1, 1, fm.k)
    eps = 1e-6
    Lp = lengths_at(case, moved_pose(case.model, case.platform, t, eps), moved_bases(case.bases, fm, q, eps))
    Lm = lengths_at(case, moved_pose(case.model, case.platform, t, -eps), moved_bases(case.bases, fm, q, -eps))
    fd = (Lp - Lm) / (2 * eps)
    np.testing.assert_allclose(fm.cable_rates(t, q), fd, atol=1e-6)
    # and the two halves separately: the platform alone, the bases alone
    np.testing.assert_allclose(fm.cable_rates(t), fm.A @ t)
    np.testing.assert_allclose(fm.A, -statics_at(case.robot, case.config).W.T)


@examples(30)
@given(case=robot_cases(r_values=(0, 1)), mob=st.lists(st.sampled_from(MOBILITIES), min_size=1, max_size=4))
def test_joints_follow_mobility(case, mob):
    case = with_mobilities(case, mob)
    fm = first_order_model(case.robot, case.config)
    expect = [f"{b.name}:{k}" for b in case.robot.bases for k in MOBILITY_JOINTS[b.mobility]]
    assert list(fm.base_joints) == expect
    assert fm.B.shape == (fm.m, fm.k + fm.m)
    np.testing.assert_array_equal(fm.B[:, fm.k:], np.eye(fm.m))
    for g, name in enumerate(fm.base_joints):
        assert fm.base_limits[g] == (0.7 if name.endswith(":yaw") else 0.4)
        # a base joint only moves the cables of its own base
        other = case.robot.arrays.cable_base != fm.joint_base[g]
        assert np.all(fm.B_b[other, g] == 0)
    locked = first_order_model(case.robot, case.config, moving_bases=False)
    assert locked.k == 0 and locked.B_b.shape == (fm.m, 0)
    np.testing.assert_array_equal(locked.A, fm.A)


def test_zero_limits_lock_joints_and_shipped_mobilities():
    fk = planner.load_robot("fastkit")
    cfg = planner.Configuration.of(fk, [1.7, 0, 1.2, 0, 0, 0], [[0, 0, 0], [3.4, 0, np.pi]])
    fm = first_order_model(fk, cfg)
    assert fm.base_joints == ("active:x",) and fm.base_limits.tolist() == [0.2]
    planar = planner.load_robot("planar_2base_4cable")  # x-only, yaw_rate 0
    assert [j for _, j, _ in active_base_joints(planar)] == ["x", "x"]
    holo = dataclasses.replace(planar, bases=tuple(dataclasses.replace(b, mobility="holonomic")
                                                   for b in planar.bases))
    assert [j for _, j, _ in active_base_joints(holo)] == ["x", "y", "x", "y"]  # yaw_rate 0: locked


def test_mopick_yaw_does_not_move_cables():
    """MoPICK's exits sit on each base's yaw axis: the yaw columns of B_b vanish."""
    mp = planner.load_robot("mopick")
    L = 1.5
    cfg = planner.Configuration.of(mp, [0.3, -0.2, 0.5], [[L, L, 0.3], [-L, L, 1], [-L, -L, 2], [L, -L, -1]])
    fm = first_order_model(mp, cfg)
    yaw = [g for g, n in enumerate(fm.base_joints) if n.endswith(":yaw")]
    assert len(yaw) == 4
    np.testing.assert_allclose(fm.B_b[:, yaw], 0.0, atol=1e-15)


def test_planar_x_only_columns_by_hand():
    """Planar robot, bases facing each other: moving base j along its own x axis changes
    cable i by -u_i . (cos yaw_j, sin yaw_j, 0)."""
    r = planner.load_robot("planar_2base_4cable")
    cfg = planner.Configuration.of(r, [2.0, 1.2], [[0, 0, 0], [6, 0, np.pi]])
    fm = first_order_model(r, cfg)
    s = statics_at(r, cfg)
    expect = np.zeros((4, 2))
    expect[:2, 0] = -s.units[:2, 0]
    expect[2:, 1] = s.units[2:, 0]
    np.testing.assert_allclose(fm.B_b, expect, atol=1e-15)
    # base M1 moving towards the platform (+x) shortens its cables
    assert np.all(fm.cable_rates(np.zeros(2), np.array([0.5, 0.0]))[:2] < 0)


def test_twist_names():
    for name, expect in [("planar_2base_4cable", ("vx", "vz")), ("planar_4base_8cable", ("vx", "vz", "wy")),
                         ("mopick", ("vx", "vy", "vz")),
                         ("fastkit", ("vx", "vy", "vz", "wx", "wy", "wz"))]:
        assert twist_names(planner.load_robot(name)) == expect


if __name__ == "__main__":  # pragma: no cover
    pytest.main([__file__])
