"""The rosbag2 export read back with rosbags: every message equals the CSV (and the JSON's
accelerations); the FollowJointTrajectory goal of scripts/send_trajectory.py built from
rosbags' types."""

from __future__ import annotations

import csv
import importlib.util
import json
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "timing"))
from timing_cases import exported, scenario  # noqa: E402

from planner.exporters.bag import bag_topics, read_bag, typestore  # noqa: E402
from planner.exporters.ros import controller_groups, follow_joint_trajectory_goal, ros_joint_names  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def files():
    rep = exported("toppra")
    assert rep.ok, rep.message
    return {k: Path(v) for k, v in rep.files.items()}


def _csv(path):
    with path.open() as fh:
        rows = list(csv.reader(fh))
    M = np.array(rows[1:], dtype=float)
    return {c: M[:, k] for k, c in enumerate(rows[0])}


def test_bag_messages_equal_the_csv(files):
    r = scenario().robot
    col = _csv(files["csv"])
    acc = json.loads(files["json"].read_text())["accelerations"]
    bag = read_bag(files["bag"])
    assert set(bag) == set(bag_topics(r))
    assert (files["bag"] / "metadata.yaml").is_file() and list(files["bag"].glob("*.mcap"))
    t = col["t"]
    K = len(t)
    # one JointTrajectory per controller group (a base: its cables, then x, y, yaw)
    for name, idx in controller_groups(r):
        (t_ns, msg), = bag[f"/mcdpr/{name}/joint_trajectory"]
        assert t_ns == 0 and msg.header.stamp.sec == 0
        joints = [ros_joint_names(r)[i] for i in idx]
        assert msg.joint_names == joints
        cables = [j[len("cable_"):] for j in joints if j.startswith("cable_")]
        assert len(cables) == 1 and joints[1:] == [f"{name}_x", f"{name}_y", f"{name}_yaw"]
        assert len(msg.points) == K
        pos = [col[f"cable.{c}.length"] for c in cables] + [col[f"base.{name}.{k}"] for k in ("x", "y", "yaw")]
        vel = [col[f"cable.{c}.speed"] for c in cables] + [col[f"base.{name}.{k}"] for k in ("vx", "vy", "yaw_rate")]
        a = [acc[f"cable.{c}.length"] for c in cables] + [acc[f"base.{name}.{k}"] for k in ("x", "y", "yaw")]
        for k, pt in enumerate(msg.points):
            np.testing.assert_array_equal(pt.positions, [p[k] for p in pos])
            np.testing.assert_array_equal(pt.velocities, [v[k] for v in vel])
            np.testing.assert_array_equal(pt.accelerations, [x[k] for x in a])
            assert pt.effort.size == 0
            assert pt.time_from_start.sec + 1e-9 * pt.time_from_start.nanosec == pytest.approx(t[k], abs=1e-9)
    # tensions and margin: one time-stamped message per sample
    tens, marg = bag["/mcdpr/tensions"], bag["/mcdpr/margin"]
    assert len(tens) == len(marg) == K
    cable_names = [c.name for c in r.cables]
    for k in range(K):
        (tn, js), (tm, mu) = tens[k], marg[k]
        assert tn == tm == int(round(t[k] * 1e9))
        assert js.header.stamp.sec * 10 ** 9 + js.header.stamp.nanosec == tn
        assert js.name == [f"cable_{c}" for c in cable_names]
        np.testing.assert_array_equal(js.effort, [col[f"cable.{c}.tension"][k] for c in cable_names])
        np.testing.assert_array_equal(js.position, [col[f"cable.{c}.length"][k] for c in cable_names])
        np.testing.assert_array_equal(js.velocity, [col[f"cable.{c}.speed"][k] for c in cable_names])
        assert mu.data == col["margin"][k]


def _script():
    spec = importlib.util.spec_from_file_location("send_trajectory", ROOT / "scripts" / "send_trajectory.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)  # must not need rclpy to import
    return mod


#: control_msgs/action/FollowJointTrajectory's goal as ROS 2 Humble defines it
GOAL_MSG = """trajectory_msgs/JointTrajectory trajectory
trajectory_msgs/MultiDOFJointTrajectory multi_dof_trajectory
control_msgs/JointTolerance[] path_tolerance
control_msgs/JointComponentTolerance[] component_path_tolerance
control_msgs/JointTolerance[] goal_tolerance
control_msgs/JointComponentTolerance[] component_goal_tolerance
builtin_interfaces/Duration goal_time_tolerance
"""
TOLERANCE_MSG = "string name\nfloat64 position\nfloat64 velocity\nfloat64 acceleration\n"
COMPONENT_MSG = "string joint_name\nuint16 component\nfloat64 position\nfloat64 velocity\nfloat64 acceleration\n"


def test_send_trajectory_builds_the_goal_with_rosbags_types(files):
    from rosbags.typesys import get_types_from_msg

    mod = _script()
    assert "rclpy" not in sys.modules
    ts = typestore()
    types = {}
    for name, text in (("control_msgs/msg/JointTolerance", TOLERANCE_MSG),
                       ("control_msgs/msg/JointComponentTolerance", COMPONENT_MSG),
                       ("control_msgs/action/FollowJointTrajectory_Goal", GOAL_MSG)):
        types.update(get_types_from_msg(text, name))
    ts.register(types)
    Goal = ts.types["control_msgs/action/FollowJointTrajectory_Goal"]
    goals = mod.goals_from_bag(files["bag"], Goal, ts.types, seq=np.asarray)
    r = scenario().robot
    assert sorted(goals) == sorted(f"/mcdpr/{b.name}/joint_trajectory" for b in r.bases)
    bag = read_bag(files["bag"])
    for topic, goal in goals.items():
        sent = bag[topic][0][1]
        raw = ts.serialize_cdr(goal, "control_msgs/action/FollowJointTrajectory_Goal")  # a well-formed message
        back = ts.deserialize_cdr(raw, "control_msgs/action/FollowJointTrajectory_Goal")
        assert back.trajectory.joint_names == sent.joint_names and len(back.trajectory.points) == len(sent.points)
        for a, b in zip(back.trajectory.points, sent.points):
            np.testing.assert_array_equal(a.positions, b.positions)
            np.testing.assert_array_equal(a.velocities, b.velocities)
            np.testing.assert_array_equal(a.accelerations, b.accelerations)
            assert a.time_from_start == b.time_from_start and a.effort.size == 0
        assert back.goal_time_tolerance.sec * 1e9 + back.goal_time_tolerance.nanosec == 0.5e9
    # the rclpy-side call (lists for sequences) builds the same goal
    goal = follow_joint_trajectory_goal(bag[topic][0][1], Goal, ts.types, seq=list)
    assert goal.trajectory.points[0].positions == list(sent.points[0].positions)
