"""Writers of an exported trajectory: CSV (header row, one row per sample), JSON (the same
columns plus accelerations, wheels, winch angles and metadata) and a ROS
``trajectory_msgs/msg/JointTrajectory`` message as YAML (readable without ROS). Every file
is written atomically (:func:`planner.atomic.write_text_atomic`).
"""

from __future__ import annotations

import json
import math

import numpy as np

from planner.atomic import write_text_atomic
from planner.export.table import columns, extras, table, units
from planner.model.robot import Robot

FORMAT = "mcdpr-trajectory"
VERSION = 1


def _num(x: float) -> str:
    return repr(float(x)) if math.isfinite(x) else ("nan" if x != x else ("inf" if x > 0 else "-inf"))


def csv_text(robot: Robot, samples) -> str:
    """The CSV text: header then one row per sample (shortest round-trip decimals)."""
    cols = columns(robot)
    tab = table(robot, samples)
    M = np.column_stack([np.asarray(tab[c], dtype=float) for c in cols[:-1]])
    seg = np.asarray(tab["segment"], dtype=int)
    lines = [",".join(cols)]
    fmt = (lambda row: ",".join(map(repr, row))) if np.all(np.isfinite(M)) else \
        (lambda row: ",".join([repr(x) if math.isfinite(x) else _num(x) for x in row]))
    for row, g in zip(M.tolist(), seg.tolist()):
        lines.append(f"{fmt(row)},{g}")
    return "\n".join(lines) + "\n"


def _list(a) -> list:
    a = np.asarray(a, dtype=float)
    out = a.tolist()
    if not np.all(np.isfinite(a)):
        out = [v if math.isfinite(v) else None for v in out]
    return out


def json_text(robot: Robot, samples, metadata: dict) -> str:
    """The JSON text (NaN written as null)."""
    tab = table(robot, samples)
    doc = {"format": FORMAT, "version": VERSION, "metadata": metadata, "columns": columns(robot),
           "units": units(robot),
           "data": {c: (_list(v) if c != "segment" else np.asarray(v, dtype=int).tolist()) for c, v in tab.items()}}
    for key, group in extras(robot, samples).items():
        if key in ("payload", "tda_feasible"):
            doc[key] = _list(group[key]) if key == "payload" else [bool(v) for v in group[key]]
        else:
            doc[key] = {c: _list(v) for c, v in group.items()}
    return json.dumps(doc, separators=(",", ":"), allow_nan=False)


def ros_joint_names(robot: Robot) -> list[str]:
    """ROS joint names: ``cable_<name>`` per cable then ``<base>_x``, ``<base>_y``,
    ``<base>_yaw`` per base."""
    out = [f"cable_{c.name}" for c in robot.cables]
    for b in robot.bases:
        out += [f"{b.name}_x", f"{b.name}_y", f"{b.name}_yaw"]
    return out


def _yaml_item(x: float) -> str:
    return repr(x) if math.isfinite(x) else (".nan" if x != x else (".inf" if x > 0 else "-.inf"))


def _yaml_list(row, finite: bool = False) -> str:
    return "[" + ", ".join(map(repr, row) if finite else map(_yaml_item, row)) + "]"


def ros_yaml_text(robot: Robot, samples, frame_id: str = "world", comment: str = "") -> str:
    """``trajectory_msgs/msg/JointTrajectory`` (ROS 2 field names) as YAML: joint names of
    the cables (position = length [m], effort = tension [N]) and of the base x, y, yaw
    joints (effort 0); ``time_from_start`` as {sec, nanosec}."""
    s = samples
    P = np.column_stack([s.cable_length, s.bases.reshape(len(s.t), -1)])
    V = np.column_stack([s.cable_speed, s.base_rate.reshape(len(s.t), -1)])
    A = np.column_stack([s.cable_accel, s.base_accel.reshape(len(s.t), -1)])
    E = np.column_stack([s.tension, np.zeros((len(s.t), 3 * robot.p))])
    lines = [f"# trajectory_msgs/msg/JointTrajectory (ROS 2 field names){(' - ' + comment) if comment else ''}",
             "# positions: cable lengths [m], base x, y [m], yaw [rad]; velocities and accelerations",
             "# their first and second time derivatives; effort: cable tensions [N] (0 for base joints)",
             "header:", "  stamp: {sec: 0, nanosec: 0}", f"  frame_id: {frame_id}",
             "joint_names: [" + ", ".join(ros_joint_names(robot)) + "]", "points:"]
    fin = [bool(np.all(np.isfinite(X))) for X in (P, V, A, E)]
    for t, p_, v_, a_, e_ in zip(s.t.tolist(), P.tolist(), V.tolist(), A.tolist(), E.tolist()):
        sec, ns = divmod(int(round(t * 1e9)), 1_000_000_000)
        lines.append(f"- positions: {_yaml_list(p_, fin[0])}\n  velocities: {_yaml_list(v_, fin[1])}\n"
                     f"  accelerations: {_yaml_list(a_, fin[2])}\n  effort: {_yaml_list(e_, fin[3])}\n"
                     f"  time_from_start: {{sec: {sec}, nanosec: {ns}}}")
    return "\n".join(lines) + "\n"


def write_all(robot: Robot, samples, metadata: dict, out_dir, stem: str = "trajectory") -> dict[str, str]:
    """Write ``stem``.csv, .json and .yaml into ``out_dir`` (each atomically); returns the
    paths by format."""
    from pathlib import Path

    out = Path(out_dir)
    paths = {"csv": out / f"{stem}.csv", "json": out / f"{stem}.json", "yaml": out / f"{stem}.yaml"}
    write_text_atomic(paths["csv"], csv_text(robot, samples))
    write_text_atomic(paths["json"], json_text(robot, samples, metadata))
    write_text_atomic(paths["yaml"], ros_yaml_text(robot, samples, comment=f"robot {robot.name}"))
    return {k: str(v) for k, v in paths.items()}
