"""The export as a rosbag2 bag (MCAP storage, written with ``rosbags``), for ``ros2 bag
play`` and Foxglove. Topics (``<ns>`` = ``/mcdpr``), bag times [ns] from 0 = the start:

* ``<ns>/<base>/joint_trajectory`` (``trajectory_msgs/msg/JointTrajectory``, one message at
  time 0): the base's controller group (:func:`planner.exporters.ros.controller_groups`);
* ``<ns>/tensions`` (``sensor_msgs/msg/JointState``, one per sample at its time; header
  stamp = the sample time): ``name`` the cable joints, ``position`` lengths [m],
  ``velocity`` speeds [m/s], ``effort`` tensions [N] (NaN where the TDA has no solution);
* ``<ns>/margin`` (``std_msgs/msg/Float64``, one per sample at its time): the capacity margin.

The bag directory is built beside its target and moved into place."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import numpy as np

from planner.exporters.ros import controller_groups, header, joint_arrays, ros_joint_names, stamp, trajectory_message
from planner.model.robot import Robot

NAMESPACE = "/mcdpr"
#: rosbag2 metadata version. 8, not rosbags' latest 9: version 9 writes
#: ``offered_qos_profiles`` as a YAML list, which ROS 2 Humble's reader
#: (rosbag2_storage/metadata_io.cpp, ``as<std::string>()``) rejects with "bad conversion";
#: version 8 writes it as a string, which Humble, Iron and Jazzy read
BAG_VERSION = 8


def typestore():
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_HUMBLE)


def bag_topics(robot: Robot) -> dict[str, str]:
    """Topic -> message type of the bag of ``robot``."""
    out = {f"{NAMESPACE}/{name}/joint_trajectory": "trajectory_msgs/msg/JointTrajectory"
           for name, _ in controller_groups(robot)}
    out[f"{NAMESPACE}/tensions"] = "sensor_msgs/msg/JointState"
    out[f"{NAMESPACE}/margin"] = "std_msgs/msg/Float64"
    return out


def write_bag(robot: Robot, samples, target, effort: str = "none", frame_id: str = "world") -> Path:
    """Write the bag directory ``target`` (replaced) of ``samples``
    (:class:`planner.timing.samples.TrajectorySamples`)."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    target = Path(target)
    # rosbags names the storage file after the bag directory: build the bag as
    # <hidden dir>/<target name> so the file is <target name>.mcap once moved
    work = target.with_name(f".{target.name}.tmp{os.getpid()}")
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    tmp = work / target.name
    ts = typestore()
    T = ts.types
    names = ros_joint_names(robot)
    P, V, A, E = joint_arrays(robot, samples, effort)
    t = np.asarray(samples.t, dtype=float)
    cables = [f"cable_{c.name}" for c in robot.cables]
    try:
        with Writer(tmp, version=BAG_VERSION, storage_plugin=StoragePlugin.MCAP) as w:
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
        old = target.with_name(f".{target.name}.old{os.getpid()}")
        if target.exists():
            os.replace(target, old)
        os.replace(tmp, target)
        shutil.rmtree(old, ignore_errors=True)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return target


def read_bag(path) -> dict[str, list[tuple[int, object]]]:
    """Topic -> [(bag time ns, message)] of a bag (rosbags' reader)."""
    from rosbags.rosbag2 import Reader

    ts = typestore()
    out: dict[str, list] = {}
    with Reader(path) as r:
        for conn, t_ns, raw in r.messages():
            out.setdefault(conn.topic, []).append((t_ns, ts.deserialize_cdr(raw, conn.msgtype)))
    return out
