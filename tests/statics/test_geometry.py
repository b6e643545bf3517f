"""Cable geometry, wrench matrix and required wrench against an independent numpy/scipy
computation from the robot's fields and the pose."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import planner
from planner.model.loader import robot_from_dict
from planner.statics.frames import base_point, platform_frame, rotation_rpy
from planner.statics.required_wrench import static_wrench
from planner.statics.snapshot import statics_at
from planner.tensions.distribute import required_wrench

from conftest import (MODELS, WRENCH_ROWS, examples, make_case, planar3_r5_cases,
                      platform_position, platform_rotation, reference_geometry,
                      reference_wrench, robot_cases)


@examples(60)
@given(case=st.one_of(robot_cases(r_values=(0, 1, 2, 3)), planar3_r5_cases()))
def test_lengths_units_exits_anchors(case):
    s = statics_at(case.robot, case.config)
    a, b, u, L = reference_geometry(case)
    np.testing.assert_allclose(s.exits, a, atol=1e-12)
    np.testing.assert_allclose(s.anchors, b, atol=1e-12)
    np.testing.assert_allclose(s.lengths, L, rtol=1e-12)
    np.testing.assert_allclose(s.lengths, np.linalg.norm(s.exits - s.anchors, axis=1), rtol=1e-12)
    np.testing.assert_allclose(s.units, u, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(s.units, axis=1), 1.0, rtol=1e-12)


@examples(60)
@given(case=robot_cases())
def test_wrench_matrix_columns(case):
    """Column i of W is [u_i; (b_i - p) x u_i], restricted to the model's wrench rows."""
    s = statics_at(case.robot, case.config)
    a, b, u, L = reference_geometry(case)
    p = platform_position(case.model, case.platform)
    W6 = np.vstack([u.T, np.cross(b - p, u).T])
    assert s.W.shape == (case.robot.n, case.robot.m)
    np.testing.assert_allclose(s.W, W6[WRENCH_ROWS[case.model]], atol=1e-12)
    # with_bases only changes G, h
    s2 = statics_at(case.robot, case.config, with_bases=False)
    np.testing.assert_array_equal(s2.W, s.W)
    np.testing.assert_array_equal(s2.G, s.G[: 2 * case.robot.m])


@examples(60)
@given(case=robot_cases(), payload=st.floats(0, 20),
       ext=st.lists(st.floats(-50, 50), min_size=6, max_size=6))
def test_required_wrench(case, payload, ext):
    w = required_wrench(case.robot, case.config, payload=payload, external=np.array(ext))
    np.testing.assert_allclose(w, reference_wrench(case, payload, np.array(ext)), atol=1e-10)


@examples(100)
@given(angles=st.lists(st.floats(-np.pi, np.pi), min_size=3, max_size=3))
def test_rotation_rpy_is_rz_ry_rx(angles):
    roll, pitch, yaw = angles
    R = (Rotation.from_euler("z", yaw) * Rotation.from_euler("y", pitch)
         * Rotation.from_euler("x", roll)).as_matrix()
    np.testing.assert_allclose(rotation_rpy(roll, pitch, yaw), R, atol=1e-14)
    # the same as scipy's intrinsic z-y'-x'' convention
    np.testing.assert_allclose(Rotation.from_euler("ZYX", [yaw, pitch, roll]).as_matrix(), R, atol=1e-14)


@examples(50)
@given(pose=st.lists(st.floats(-3, 3), min_size=6, max_size=6), model=st.sampled_from(MODELS))
def test_platform_frame(pose, model):
    k = {"point2": 2, "planar3": 3, "point3": 3, "spatial6": 6}[model]
    pl = np.array(pose[:k])
    code = planner.PLATFORM_MODELS[model].code
    pos, R = platform_frame(code, pl)
    np.testing.assert_allclose(pos, platform_position(model, pl), atol=1e-14)
    np.testing.assert_allclose(R, platform_rotation(model, pl), atol=1e-14)


@examples(50)
@given(pose=st.lists(st.floats(-5, 5), min_size=3, max_size=3),
       local=st.lists(st.floats(-2, 2), min_size=3, max_size=3))
def test_base_point(pose, local):
    pose = np.array(pose)
    expect = np.r_[pose[:2], 0.0] + Rotation.from_euler("z", pose[2]).apply(local)
    np.testing.assert_allclose(base_point(pose, np.array(local)), expect, atol=1e-13)
    # a 2-D point (a wheel contact) lies on the floor
    c, s = np.cos(pose[2]), np.sin(pose[2])
    xy = pose[:2] + np.array([[c, -s], [s, c]]) @ np.array(local[:2])
    np.testing.assert_allclose(base_point(pose, np.array(local[:2])), np.r_[xy, 0.0], atol=1e-13)


def _one_cable_robot(model: str, com, n_cables: int):
    base = {"name": "B", "mass": 50.0, "com": [0, 0, 0.3],
            "contacts": [[-0.3, -0.3], [0.3, -0.3], [0.3, 0.3], [-0.3, 0.3]],
            "friction": 0.5, "radius": 0.4, "height": 1.0, "mobility": "fixed"}
    return robot_from_dict({
        "name": "com-test", "gravity": 10.0,
        "platform": {"model": model, "mass": 2.0, "com": list(com)},
        "defaults": {"cable": {"tension": [0.0, 100.0], "speed": 1.0}},
        "bases": [base],
        "cables": [{"base": "B", "exit": [0.1 * i, 0.0, 2.0]} for i in range(n_cables)]})


def test_off_origin_com_moment_spatial6():
    """A 2 kg platform (g = 10) with its com 0.1 m along its own x axis: the cables must
    supply a moment -r_G x F with F = (0, 0, -20) N."""
    robot = _one_cable_robot("spatial6", [0.1, 0.0, 0.0], 6)
    cfg = planner.Configuration.of(robot, [0, 0, 1, 0, 0, 0], [[0, 0, 0]])
    np.testing.assert_allclose(required_wrench(robot, cfg), [0, 0, 20, 0, -2, 0], atol=1e-12)
    # yaw by 90 degrees: the com now sits on the world y axis
    cfg = planner.Configuration.of(robot, [0, 0, 1, 0, 0, np.pi / 2], [[0, 0, 0]])
    np.testing.assert_allclose(required_wrench(robot, cfg), [0, 0, 20, 2, 0, 0], atol=1e-12)
    # pitch by 90 degrees: the com is straight below the origin, no moment
    cfg = planner.Configuration.of(robot, [0, 0, 1, 0, np.pi / 2, 0], [[0, 0, 0]])
    np.testing.assert_allclose(required_wrench(robot, cfg), [0, 0, 20, 0, 0, 0], atol=1e-12)
    # a 3 kg payload at the com, and an external push of 5 N along +x at the origin
    cfg = planner.Configuration.of(robot, [0, 0, 1, 0, 0, 0], [[0, 0, 0]])
    np.testing.assert_allclose(required_wrench(robot, cfg, payload=3.0, external=[5, 0, 0, 0, 0, 0]),
                               [-5, 0, 50, 0, -5, 0], atol=1e-12)


def test_off_origin_com_moment_planar3():
    robot = _one_cable_robot("planar3", [0.1, 0.0, 0.0], 3)
    for theta in (0.0, 0.3, -1.0):
        cfg = planner.Configuration.of(robot, [0, 1, theta], [[0, 0, 0]])
        # m_y the cables supply: r_x F_z with r = Ry(theta) (0.1, 0, 0)
        np.testing.assert_allclose(required_wrench(robot, cfg), [0, 20, -2 * np.cos(theta)], atol=1e-12)


@pytest.mark.parametrize("model", ["point2", "point3"])
def test_point_models_ignore_the_com(model):
    robot = _one_cable_robot(model, [0.3, 0.0, -0.2], 3)
    pose = [0, 1] if model == "point2" else [0, 0, 1]
    cfg = planner.Configuration.of(robot, pose, [[0, 0, 0]])
    expect = [0, 20] if model == "point2" else [0, 0, 20]
    np.testing.assert_allclose(required_wrench(robot, cfg), expect, atol=1e-12)


def test_static_wrench_rejects_negative_payload():
    robot = _one_cable_robot("point3", [0, 0, 0], 3)
    with pytest.raises(ValueError, match="payload"):
        static_wrench(robot, np.array([0.0, 0.0, 1.0]), payload=-1.0)


def test_platform_moment_from_forces_matches_w_for_random_tensions():
    """For any tensions, W t equals the wrench of the cable forces u_i t_i at the anchors
    about the platform origin (the physical meaning of W)."""
    rng = np.random.default_rng(7)
    for model in MODELS:
        for seed in range(10):
            case = make_case(model, 2, seed)
            s = statics_at(case.robot, case.config)
            t = rng.uniform(0, 100, case.robot.m)
            a, b, u, L = reference_geometry(case)
            p = platform_position(case.model, case.platform)
            f = u * t[:, None]
            wrench = np.r_[f.sum(axis=0), np.cross(b - p, f).sum(axis=0)]
            np.testing.assert_allclose(s.W @ t, wrench[WRENCH_ROWS[model]], atol=1e-10)
