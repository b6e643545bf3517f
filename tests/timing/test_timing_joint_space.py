"""Joint space, dynamics and limits: checked against the project's geometry kernel, the
static TDA wrench, finite differences and closed-form cases."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from conftest import MODELS, examples, make_case, reference_geometry
from planner.errors import InputError
from planner.model.config import Configuration
from planner.tensions.distribute import required_wrench
from planner.timing.dynamics import inertial_wrench6, required_wrenches
from planner.timing.joint_space import base_kinematics, cable_kinematics, joint_names, joint_vector, pack, winch_angles
from planner.timing.limits import JointLimits, default_limits


@examples(12)
@given(model=st.sampled_from(MODELS), seed=st.integers(0, 10_000))
def test_cable_kinematics_match_geometry_and_finite_differences(model, seed):
    case = make_case(model, 1, seed)
    X0 = pack(case.platform[None], case.bases[None])[0]
    rng = np.random.default_rng(seed)
    V, A = rng.normal(size=X0.shape), rng.normal(size=X0.shape)

    def X(s):
        return X0 + V * s + 0.5 * A * s * s

    ck = cable_kinematics(case.robot, X(0.0)[None], V[None], A[None])
    _, _, _, L = reference_geometry(case)
    np.testing.assert_allclose(ck.length[0], L, atol=1e-12)
    h = 1e-4
    Lp = cable_kinematics(case.robot, X(h)[None]).length[0]
    Lm = cable_kinematics(case.robot, X(-h)[None]).length[0]
    np.testing.assert_allclose(ck.rate[0], (Lp - Lm) / (2 * h), atol=1e-6 * (1 + np.abs(ck.rate).max()))
    np.testing.assert_allclose(ck.accel[0], (Lp - 2 * L + Lm) / h ** 2, atol=1e-4 * (1 + np.abs(ck.accel).max()))


def test_joint_vector_layout_and_winch():
    from timing_cases import scenario

    r = scenario().robot
    X = pack(scenario().start.platform[None], scenario().start.bases[None])
    J, dJ, ddJ = joint_vector(r, X)
    names = joint_names(r)
    assert len(names) == J.shape[1] == r.m + 3 * r.p
    assert names[:4] == ["cable.c1", "cable.c2", "cable.c3", "cable.c4"] and names[4] == "base.M1.x"
    np.testing.assert_allclose(J[0, 4:], np.asarray(scenario().start.bases).ravel())
    np.testing.assert_allclose(winch_angles(r, J[:, :4]), J[:, :4] / 0.1)  # MoPICK drum radius 0.1 m


def test_diff_drive_wheel_speeds():
    from timing_cases import scenario

    r = scenario().robot  # Kobuki wheels: radius 0.035 m, track 0.23 m
    B = np.zeros((2, r.p, 3))
    B[:, :, 2] = np.pi / 2  # facing +y
    dB = np.zeros((2, r.p, 3))
    dB[0, :, 1] = 0.2  # forward 0.2 m/s
    dB[1, :, 2] = 1.0  # turning on the spot at 1 rad/s
    bk = base_kinematics(r, B, dB)
    np.testing.assert_allclose(bk.forward[0], 0.2)
    np.testing.assert_allclose(bk.lateral[0], 0.0, atol=1e-15)
    np.testing.assert_allclose(bk.wheels[0], 0.2 / 0.035)
    np.testing.assert_allclose(bk.wheels[1, :, 0], -0.115 / 0.035)
    np.testing.assert_allclose(bk.wheels[1, :, 1], 0.115 / 0.035)


@examples(10)
@given(model=st.sampled_from(MODELS), seed=st.integers(0, 10_000), payload=st.floats(0.0, 3.0))
def test_static_required_wrench_is_the_tda_wrench(model, seed, payload):
    case = make_case(model, 1, seed)
    X = pack(case.platform[None], case.bases[None])
    np.testing.assert_allclose(required_wrenches(case.robot, X, payload=payload)[0],
                               required_wrench(case.robot, case.config, payload), atol=1e-12)
    z = np.zeros_like(X)
    np.testing.assert_allclose(inertial_wrench6(case.robot, X, z, z, payload), 0.0, atol=1e-12)


def test_inertial_wrench_closed_forms():
    from timing_cases import scenario

    r = scenario().robot  # point mass 1 kg
    X = pack(scenario().start.platform[None], scenario().start.bases[None])
    ddX = np.zeros_like(X)
    ddX[0, :3] = [0.5, -0.2, 1.0]
    w = inertial_wrench6(r, X, np.zeros_like(X), ddX, payload=0.5)
    np.testing.assert_allclose(w[0, :3], 1.5 * np.array([0.5, -0.2, 1.0]))
    np.testing.assert_allclose(w[0, 3:], 0.0, atol=1e-15)
    # spatial platform spinning at constant yaw rate with an offset com: centripetal force
    case = make_case("spatial6", 1, 5)
    rb = case.robot
    P = np.zeros((1, 6))
    dP = np.zeros((1, 6))
    dP[0, 5] = 2.0
    Xs = pack(P, case.bases[None])
    dX = pack(dP, np.zeros((1, rb.p, 3)))
    w6 = inertial_wrench6(rb, Xs, dX, np.zeros_like(Xs))
    com = np.asarray(rb.platform.com)
    expect = -rb.platform.mass * 4.0 * np.array([com[0], com[1], 0.0])
    np.testing.assert_allclose(w6[0, :3], expect, atol=1e-12)


def test_default_limits_mopick_and_roundtrip():
    from timing_cases import scenario

    r = scenario().robot
    lim = default_limits(r)
    np.testing.assert_allclose(lim.cable_speed, 0.5)
    np.testing.assert_allclose(lim.cable_accel, 1.0)
    np.testing.assert_allclose(lim.cable_jerk, 4.0)
    np.testing.assert_allclose([lim.base_speed, lim.base_accel, lim.base_jerk], [[0.3] * 4, [0.6] * 4, [2.4] * 4])
    np.testing.assert_allclose([lim.yaw_rate, lim.yaw_accel, lim.yaw_jerk], [[1.0] * 4, [2.0] * 4, [8.0] * 4])
    back = JointLimits.from_dict(lim.to_dict(), r)
    np.testing.assert_allclose(back.base_accel, lim.base_accel)
    bad = lim.to_dict()
    bad["cable_accel"] = [1.0, 2.0]
    with pytest.raises(InputError, match="limits.cable_accel"):
        JointLimits.from_dict(bad, r)
    with pytest.raises(InputError, match="accel_time"):
        default_limits(r, accel_time=0.0)


def test_fixed_bases_have_zero_limits():
    from timing_cases import scenario

    lim = default_limits(scenario("fastkit_shelf").robot)
    assert lim.base_speed[0] == 0.0 and lim.yaw_rate[0] == 0.0  # the passive base is fixed
    assert lim.base_speed[1] == pytest.approx(0.2)


def test_pack_follows_the_configuration_layout():
    c = Configuration(np.array([1.0, 2.0, 3.0]), np.arange(12.0).reshape(4, 3))
    X = pack(c.platform[None], c.bases[None])
    assert X.shape == (1, 15) and X[0, 3] == 0.0 and X[0, -1] == 11.0
