"""ROS 2 messages of an exported trajectory, independent of where the message classes come
from (``rosbags``' types for the bag and the tests, ``rclpy``'s in
``scripts/send_trajectory.py``): pure functions of the sampled arrays.

Joints (positions SI: m for lengths and base x, y; rad for yaw; velocities and
accelerations their first and second time derivatives):

* ``cable_<name>``: the cable's length [m] (the winch's drum angle is length /
  ``drum_radius`` [rad], in trajectory.json's ``winch``);
* ``<base>_x``, ``<base>_y`` [m], ``<base>_yaw`` [rad, continuous]: the base pose in the
  world frame (diff-drive wheel angular velocities are in trajectory.json's ``wheels``).

Controller groups (one ``JointTrajectory`` each, :func:`controller_groups`): one per base,
holding the joints of the cables whose winch rides on it, then its x, y, yaw joints.
``effort`` is empty (what a stock ``joint_trajectory_controller`` accepts) unless
``effort="tensions"`` (cable tensions [N], 0 for the base joints).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping

import numpy as np

from planner.model.robot import Robot

EFFORTS = ("none", "tensions")


def ros_joint_names(robot: Robot) -> list[str]:
    """Every joint: ``cable_<name>`` per cable then ``<base>_x``, ``<base>_y``, ``<base>_yaw``
    per base (file order)."""
    out = [f"cable_{c.name}" for c in robot.cables]
    for b in robot.bases:
        out += [f"{b.name}_x", f"{b.name}_y", f"{b.name}_yaw"]
    return out


def joint_arrays(robot: Robot, samples, effort: str = "none"):
    """(P, V, A, E) of :func:`ros_joint_names`' joints, each (K, m + 3 p); E is None with
    ``effort="none"``, else tensions [N] (0 for base joints)."""
    if effort not in EFFORTS:
        raise ValueError(f"effort must be one of {EFFORTS}, got {effort!r}")
    s, K = samples, len(samples.t)
    P = np.column_stack([s.cable_length, s.bases.reshape(K, -1)])
    V = np.column_stack([s.cable_speed, s.base_rate.reshape(K, -1)])
    A = np.column_stack([s.cable_accel, s.base_accel.reshape(K, -1)])
    E = None if effort == "none" else np.column_stack([s.tension, np.zeros((K, 3 * robot.p))])
    return P, V, A, E


def controller_groups(robot: Robot) -> list[tuple[str, list[int]]]:
    """(base name, column indices into :func:`ros_joint_names`) per base: its cables'
    joints, then its x, y, yaw."""
    m = robot.m
    return [(b.name, [i for i, c in enumerate(robot.cables) if c.base == j] + [m + 3 * j, m + 3 * j + 1, m + 3 * j + 2])
            for j, b in enumerate(robot.bases)]


def stamp(t: float) -> tuple[int, int]:
    """(sec, nanosec) of ``t`` [s], rounded to the nanosecond."""
    return divmod(int(round(float(t) * 1e9)), 1_000_000_000)


def trajectory_message(types: Mapping[str, type], joint_names: list[str], t: np.ndarray, P, V, A, E=None,
                       frame_id: str = "world", seq: Callable = np.ascontiguousarray):
    """A ``trajectory_msgs/msg/JointTrajectory`` of the (K, n) arrays (E None: empty
    effort), built from ``types`` (message type name -> class); ``seq`` makes a float
    sequence field (numpy arrays for rosbags, lists for rclpy)."""
    Point = types["trajectory_msgs/msg/JointTrajectoryPoint"]
    Duration = types["builtin_interfaces/msg/Duration"]
    empty = seq(np.zeros(0))
    points = []
    for k in range(len(t)):
        sec, ns = stamp(t[k])
        points.append(Point(positions=seq(np.asarray(P[k], dtype=float)), velocities=seq(np.asarray(V[k], dtype=float)),
                            accelerations=seq(np.asarray(A[k], dtype=float)),
                            effort=empty if E is None else seq(np.asarray(E[k], dtype=float)),
                            time_from_start=Duration(sec=sec, nanosec=ns)))
    return types["trajectory_msgs/msg/JointTrajectory"](header=header(types, 0.0, frame_id),
                                                         joint_names=list(joint_names), points=points)


def header(types: Mapping[str, type], t: float, frame_id: str = "world"):
    sec, ns = stamp(t)
    return types["std_msgs/msg/Header"](stamp=types["builtin_interfaces/msg/Time"](sec=sec, nanosec=ns),
                                        frame_id=frame_id)


def convert(msg, types: Mapping[str, type], seq: Callable = list):
    """``msg`` (a rosbags message) as the same message of ``types`` (e.g. rclpy's):
    recursively by field; numpy arrays through ``seq``."""
    if dataclasses.is_dataclass(msg):
        cls = types[msg.__msgtype__]
        return cls(**{f.name: convert(getattr(msg, f.name), types, seq) for f in dataclasses.fields(msg)
                      if f.name != "__msgtype__"})
    if isinstance(msg, np.ndarray):
        return seq(msg)
    if isinstance(msg, list):
        return [convert(x, types, seq) for x in msg]
    return msg


def follow_joint_trajectory_goal(trajectory, goal_type: type, types: Mapping[str, type], seq: Callable = list,
                                 goal_time_tolerance: float = 0.5):
    """A ``control_msgs/action/FollowJointTrajectory`` goal (``goal_type``) sending
    ``trajectory`` (a rosbags JointTrajectory, converted to ``types``), with no path or goal
    tolerances of its own (the controller's apply) and ``goal_time_tolerance`` [s]."""
    sec, ns = stamp(goal_time_tolerance)
    Duration = types["builtin_interfaces/msg/Duration"]
    fields = {"trajectory": convert(trajectory, types, seq), "path_tolerance": [], "goal_tolerance": [],
              "goal_time_tolerance": Duration(sec=sec, nanosec=ns)}
    names = {f.name for f in dataclasses.fields(goal_type)} if dataclasses.is_dataclass(goal_type) else None
    if names is not None:  # rosbags' dataclasses need every field (Humble's goal has these too)
        if "multi_dof_trajectory" in names:
            fields["multi_dof_trajectory"] = types["trajectory_msgs/msg/MultiDOFJointTrajectory"](
                header=header(types, 0.0, trajectory.header.frame_id), joint_names=[], points=[])
        for extra in ("component_path_tolerance", "component_goal_tolerance"):
            if extra in names:
                fields[extra] = []
    return goal_type(**fields)
