#!/usr/bin/env python3
"""Send an exported trajectory to running ROS 2 ``joint_trajectory_controller``s as
``control_msgs/action/FollowJointTrajectory`` goals. Needs a ROS 2 installation (Humble or
later: ``rclpy``, ``control_msgs``) sourced in the shell, and this package's ``rosbags``.

    python scripts/send_trajectory.py runs/x/trajectory_bag --controller M1=m1_trajectory_controller ...

Reads the bag ``mcdpr plan/time/run`` exported (``trajectory_bag/``): one JointTrajectory
per controller group (a base: its cables' joints, then x, y, yaw; see docs/formats.md) on
``/mcdpr/<base>/joint_trajectory``. ``--controller BASE=NAME`` sends that group to
``/NAME/follow_joint_trajectory`` (default NAME: ``<base>_controller``); all goals are sent,
then the script waits for every result. Exit status 0 when every goal succeeded.

The message building (:func:`goals_from_bag`) takes the message classes as arguments, so
it is tested with ``rosbags``' types (tests/exporters/test_ros_bag.py) where ROS is absent.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from planner.exporters.bag import read_bag  # noqa: E402
from planner.exporters.ros import follow_joint_trajectory_goal  # noqa: E402

SUFFIX = "/joint_trajectory"


def goals_from_bag(bag, goal_type, types, seq=list, goal_time_tolerance: float = 0.5) -> dict:
    """Topic -> FollowJointTrajectory goal (``goal_type``, fields of ``types``: message
    type name -> class) of every JointTrajectory topic of ``bag``."""
    out = {}
    for topic, msgs in read_bag(bag).items():
        if topic.endswith(SUFFIX):
            out[topic] = follow_joint_trajectory_goal(msgs[0][1], goal_type, types, seq, goal_time_tolerance)
    return out


class _RclpyTypes:
    """Message type name -> rclpy class (``rosidl_runtime_py``)."""

    def __getitem__(self, name: str):
        from rosidl_runtime_py.utilities import get_message

        return get_message(name)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("bag", help="the exported trajectory_bag directory")
    ap.add_argument("--controller", action="append", default=[], metavar="BASE=NAME",
                    help="controller of a base's group (default <base>_controller), repeatable")
    ap.add_argument("--goal-time-tolerance", type=float, default=0.5, metavar="S")
    args = ap.parse_args(argv)
    names = dict(c.split("=", 1) for c in args.controller)
    try:
        import rclpy
        from control_msgs.action import FollowJointTrajectory
        from rclpy.action import ActionClient
    except ImportError as exc:
        print(f"send_trajectory: needs a sourced ROS 2 installation (rclpy, control_msgs): {exc}", file=sys.stderr)
        return 2
    goals = goals_from_bag(args.bag, FollowJointTrajectory.Goal, _RclpyTypes(), seq=list,
                           goal_time_tolerance=args.goal_time_tolerance)
    rclpy.init()
    node = rclpy.create_node("mcdpr_send_trajectory")
    pending, ok = [], True
    for topic, goal in goals.items():
        base = topic.strip("/").split("/")[-2]
        action = f"/{names.get(base, base + '_controller')}/follow_joint_trajectory"
        client = ActionClient(node, FollowJointTrajectory, action)
        if not client.wait_for_server(timeout_sec=5.0):
            print(f"{action}: no action server", file=sys.stderr)
            ok = False
            continue
        fut = client.send_goal_async(goal)
        rclpy.spin_until_future_complete(node, fut)
        handle = fut.result()
        if not handle.accepted:
            print(f"{action}: goal rejected", file=sys.stderr)
            ok = False
            continue
        pending.append((action, handle.get_result_async()))
    for action, fut in pending:
        rclpy.spin_until_future_complete(node, fut)
        res = fut.result().result
        print(f"{action}: error code {res.error_code} {res.error_string}")
        ok = ok and res.error_code == 0
    node.destroy_node()
    rclpy.shutdown()
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
