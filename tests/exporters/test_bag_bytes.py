"""The bag writer (numpy CDR, per-sample messages written at once) writes the files
rosbags writes one message object at a time: the CDR of every message type byte for byte
(random sizes and names), and whole bags (the .mcap file and metadata.yaml), including
ones whose messages span several MCAP chunks."""

from __future__ import annotations

import itertools
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from planner.exporters import cdr
from planner.exporters.bag import BAG_VERSION, NAMESPACE, typestore, write_bag
from planner.exporters.ros import controller_groups, header, joint_arrays, ros_joint_names, stamp, trajectory_message
from planner.model.loader import load_robot


def reference_bag(robot, samples, target, effort="none", frame_id="world"):
    """The bag as the exporter wrote it before issue 18: rosbags' message objects,
    ``serialize_cdr`` and one ``Writer.write`` per message."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    ts = typestore()
    T = ts.types
    names = ros_joint_names(robot)
    P, V, A, E = joint_arrays(robot, samples, effort)
    t = np.asarray(samples.t, dtype=float)
    cables = [f"cable_{c.name}" for c in robot.cables]
    with Writer(target, version=BAG_VERSION, storage_plugin=StoragePlugin.MCAP) as w:
        for name, idx in controller_groups(robot):
            conn = w.add_connection(f"{NAMESPACE}/{name}/joint_trajectory", "trajectory_msgs/msg/JointTrajectory",
                                    typestore=ts)
            msg = trajectory_message(T, [names[i] for i in idx], t, P[:, idx], V[:, idx], A[:, idx],
                                     None if E is None else E[:, idx], frame_id)
            w.write(conn, 0, ts.serialize_cdr(msg, conn.msgtype))
        c_t = w.add_connection(f"{NAMESPACE}/tensions", "sensor_msgs/msg/JointState", typestore=ts)
        c_m = w.add_connection(f"{NAMESPACE}/margin", "std_msgs/msg/Float64", typestore=ts)
        JointState, Float64 = T["sensor_msgs/msg/JointState"], T["std_msgs/msg/Float64"]
        L, dL, Tn = (np.asarray(x, dtype=float) for x in (samples.cable_length, samples.cable_speed, samples.tension))
        mu = np.asarray(samples.margin, dtype=float)
        for k in range(len(t)):
            sec, ns = stamp(t[k])
            t_ns = sec * 1_000_000_000 + ns
            js = JointState(header=header(T, t[k], frame_id), name=cables, position=L[k].copy(),
                            velocity=dL[k].copy(), effort=Tn[k].copy())
            w.write(c_t, t_ns, ts.serialize_cdr(js, c_t.msgtype))
            w.write(c_m, t_ns, ts.serialize_cdr(Float64(data=float(mu[k])), c_m.msgtype))
    return Path(target)


def _samples(robot, K, rng, dt=0.001):
    m, p = robot.m, robot.p
    t = np.arange(K) * dt
    tension = rng.uniform(0, 100, (K, m))
    tension[rng.random((K, m)) < 0.05] = np.nan
    margin = rng.normal(size=K)
    margin[rng.random(K) < 0.05] = -np.inf
    return SimpleNamespace(t=t, cable_length=rng.uniform(0, 5, (K, m)), cable_speed=rng.normal(size=(K, m)),
                           cable_accel=rng.normal(size=(K, m)), bases=rng.normal(size=(K, p, 3)),
                           base_rate=rng.normal(size=(K, p, 3)), base_accel=rng.normal(size=(K, p, 3)),
                           tension=tension, margin=margin)


def _files(d: Path) -> dict[str, bytes]:
    return {f.name: f.read_bytes() for f in sorted(d.iterdir())}


@pytest.mark.parametrize(("robot_name", "K", "effort"), [("mopick", 1, "none"), ("mopick", 7, "tensions"),
                                                         ("fastkit", 25, "none"), ("mopick", 6000, "none"),
                                                         ("fastkit", 9000, "tensions")])
def test_bag_files_equal_rosbags_message_by_message(tmp_path, robot_name, K, effort):
    robot = load_robot(robot_name)
    s = _samples(robot, K, np.random.default_rng(K))
    got = write_bag(robot, s, tmp_path / "fast", effort=effort)
    # the .mcap file is named after the directory it was written in (for the exporter, the
    # temporary one beside the target; its name is also in the bag's metadata)
    (mcap,) = [n for n in _files(got) if n.endswith(".mcap")]
    (tmp_path / "ref").mkdir()
    want = reference_bag(robot, s, tmp_path / "ref" / mcap.removesuffix(".mcap"), effort=effort)
    a, b = _files(got), _files(want)
    assert set(a) == set(b) == {mcap, "metadata.yaml"}
    assert a[mcap] == b[mcap]
    assert a["metadata.yaml"] == b["metadata.yaml"]


def test_message_serialisation_equals_rosbags():
    ts = typestore()
    T = ts.types
    rng = np.random.default_rng(3)
    for n, K, with_effort, frame in itertools.product([1, 2, 3, 4, 5, 7], [0, 1, 2, 3, 6], [False, True],
                                                      ["world", "w", "abcdefg", "ünï"]):
        names = [f"j{'x' * k}" for k in range(n)]
        t = np.sort(rng.uniform(0, 100, K))
        P, V, A, E = (rng.normal(size=(K, n)) for _ in range(4))
        msg = trajectory_message(T, names, t, P, V, A, E if with_effort else None, frame)
        assert cdr.joint_trajectory(names, t, P, V, A, E if with_effort else None, frame) == \
            bytes(ts.serialize_cdr(msg, "trajectory_msgs/msg/JointTrajectory")), (n, K, with_effort, frame)
    JointState, Float64 = T["sensor_msgs/msg/JointState"], T["std_msgs/msg/Float64"]
    for n, frame in itertools.product([1, 2, 3, 4, 8], ["world", "ab"]):
        names = [f"cable_c{k}{'y' * k}" for k in range(n)]
        t = rng.uniform(0, 100, 5)
        X = rng.normal(size=(3, 5, n))
        rows = cdr.joint_states(names, t, X[0], X[1], X[2], frame)
        for k in range(5):
            js = JointState(header=header(T, t[k], frame), name=names, position=X[0][k].copy(),
                            velocity=X[1][k].copy(), effort=X[2][k].copy())
            assert rows[k:k + 1].view(np.uint8).tobytes() == bytes(ts.serialize_cdr(js, "sensor_msgs/msg/JointState"))
    values = [1.5, -np.inf, np.nan, 0.0]
    rows = cdr.float64s(values)
    for k, v in enumerate(values):
        assert rows[k:k + 1].view(np.uint8).tobytes() == bytes(ts.serialize_cdr(Float64(data=v), "std_msgs/msg/Float64"))


def test_stamps_round_as_the_scalar_stamp():
    t = np.concatenate([np.arange(2000) * 0.001, np.random.default_rng(0).uniform(0, 1e4, 2000), [0.5e-9, 1.5e-9]])
    sec, ns = cdr.stamps(t)
    assert [(int(a), int(b)) for a, b in zip(sec, ns)] == [stamp(x) for x in t]
