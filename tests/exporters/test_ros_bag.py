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


# ROS 2 Humble's rosbag2 reads metadata.yaml with yaml-cpp as in
# rosbag2_storage/src/rosbag2_storage/metadata_io.cpp on the humble branch (checked at
# ros2/rosbag2 0.15.x): each field is read with ``as<T>()``, which throws "bad conversion"
# on a node of another kind. The rules below are those reads, field by field.
def _humble_reads(meta: dict) -> list[str]:
    problems = []

    def scalar(node, what, kind):
        if isinstance(node, (dict, list)) or node is None:
            problems.append(f"{what}: as<{kind}>() of a {type(node).__name__}")
        elif kind == "int" and not isinstance(node, int):
            problems.append(f"{what}: as<int>() of {node!r}")
        elif kind == "string" and not isinstance(node, (str, int, float, bool)):
            problems.append(f"{what}: as<string>() of {node!r}")

    info = meta.get("rosbag2_bagfile_information")
    if not isinstance(info, dict):
        return ["no rosbag2_bagfile_information map"]
    version = info.get("version")
    scalar(version, "version", "int")
    scalar(info.get("storage_identifier"), "storage_identifier", "string")
    for key in ("duration",):
        scalar((info.get(key) or {}).get("nanoseconds"), f"{key}.nanoseconds", "int")
    scalar((info.get("starting_time") or {}).get("nanoseconds_since_epoch"), "starting_time", "int")
    scalar(info.get("message_count"), "message_count", "int")
    for k, t in enumerate(info.get("topics_with_message_count") or []):
        tm = t.get("topic_metadata") or {}
        for f in ("name", "type", "serialization_format"):
            scalar(tm.get(f), f"topics[{k}].{f}", "string")
        if isinstance(version, int) and version >= 4:
            scalar(tm.get("offered_qos_profiles"), f"topics[{k}].offered_qos_profiles", "string")
        scalar(t.get("message_count"), f"topics[{k}].message_count", "int")
    if not isinstance(info.get("relative_file_paths"), list):
        problems.append("relative_file_paths: not a sequence")
    if isinstance(version, int) and version >= 3:
        scalar(info.get("compression_format"), "compression_format", "string")
        scalar(info.get("compression_mode"), "compression_mode", "string")
    if isinstance(version, int) and version >= 5:
        for k, f in enumerate(info.get("files") or []):
            scalar(f.get("path"), f"files[{k}].path", "string")
            scalar(f.get("message_count"), f"files[{k}].message_count", "int")
    return problems


def test_bag_metadata_reads_in_ros2_humble(files):
    import yaml

    meta = yaml.safe_load((files["bag"] / "metadata.yaml").read_text())
    assert _humble_reads(meta) == []
    info = meta["rosbag2_bagfile_information"]
    assert info["storage_identifier"] == "mcap"
    # the storage file is named after the bag and is where the metadata says
    assert info["relative_file_paths"] == [f"{files['bag'].name}.mcap"]
    assert (files["bag"] / info["relative_file_paths"][0]).is_file()
    # the check itself rejects what rosbags' metadata version 9 writes (a QoS list)
    bad = {"rosbag2_bagfile_information": dict(info, version=9, topics_with_message_count=[
        {"message_count": 1, "topic_metadata": dict(info["topics_with_message_count"][0]["topic_metadata"],
                                                   offered_qos_profiles=[])}])}
    assert any("offered_qos_profiles" in p for p in _humble_reads(bad))


def test_bag_decodes_with_foxglove_mcap_reader(files):
    """Foxglove's own MCAP reader and ROS 2 decoder (``mcap``, ``mcap-ros2-support``) read
    every message from the schemas in the file, equal to what rosbags reads."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    (mcap_file,) = files["bag"].glob("*.mcap")
    bag = read_bag(files["bag"])
    seen: dict[str, list] = {}
    with mcap_file.open("rb") as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        assert reader.get_header().profile == "ros2"
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            assert schema.encoding == "ros2msg" and channel.message_encoding == "cdr"
            assert isinstance(channel.metadata.get("offered_qos_profiles"), str)
            seen.setdefault(channel.topic, []).append((message.log_time, decoded))
    assert {k: len(v) for k, v in seen.items()} == {k: len(v) for k, v in bag.items()}
    for (t1, js1), (t2, js2) in zip(seen["/mcdpr/tensions"], bag["/mcdpr/tensions"]):
        assert t1 == t2
        assert list(js1.name) == list(js2.name)
        np.testing.assert_array_equal(js1.effort, js2.effort)
    for (_, m1), (_, m2) in zip(seen["/mcdpr/margin"], bag["/mcdpr/margin"]):
        assert m1.data == m2.data
    for topic in bag_topics(scenario().robot):
        if topic.endswith("joint_trajectory"):
            (_, a), = seen[topic]
            (_, b), = bag[topic]
            assert list(a.joint_names) == list(b.joint_names) and len(a.points) == len(b.points)
            np.testing.assert_array_equal(a.points[-1].positions, b.points[-1].positions)
