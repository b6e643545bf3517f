"""Writers of an exported trajectory: CSV (header row, one row per sample), JSON (the same
columns plus accelerations, wheels, winch angles and metadata) and a ROS
``trajectory_msgs/msg/JointTrajectory`` message as YAML (readable without ROS), and a
rosbag2 bag (:mod:`planner.exporters.bag`). Every file is written atomically (:func:`planner.atomic.write_text_atomic`).
"""

from __future__ import annotations

import csv
import io
import json
import math

import numpy as np

from planner.atomic import write_text_atomic
from planner.exporters.ros import EFFORTS, joint_arrays, ros_joint_names
from planner.exporters.table import columns, extras, table, units
from planner.formats import TRAJECTORY
from planner.model.robot import Robot

#: trajectory.json's format name and version (planner.formats.TRAJECTORY)
FORMAT, VERSION = TRAJECTORY.name, TRAJECTORY.version


def _num(x: float) -> str:
    return repr(float(x)) if math.isfinite(x) else ("nan" if x != x else ("inf" if x > 0 else "-inf"))


def csv_text(robot: Robot, samples) -> str:
    """The CSV text: header then one row per sample (shortest round-trip decimals)."""
    cols = columns(robot)
    tab = table(robot, samples)
    M = np.column_stack([np.asarray(tab[c], dtype=float) for c in cols[:-1]])
    seg = np.asarray(tab["segment"], dtype=int)
    head = io.StringIO()
    csv.writer(head, lineterminator="\n").writerow(cols)  # quotes a name holding , " or a line break
    lines = [head.getvalue()[:-1]]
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
    doc = {**TRAJECTORY.stamp(), "metadata": metadata, "columns": columns(robot),
           "units": units(robot),
           "data": {c: (_list(v) if c != "segment" else np.asarray(v, dtype=int).tolist()) for c, v in tab.items()}}
    for key, group in extras(robot, samples).items():
        if key in ("payload", "tda_feasible"):
            doc[key] = _list(group[key]) if key == "payload" else [bool(v) for v in group[key]]
        else:
            doc[key] = {c: _list(v) for c, v in group.items()}
    return json.dumps(doc, separators=(",", ":"), allow_nan=False)


def _yaml_item(x: float) -> str:
    return repr(x) if math.isfinite(x) else (".nan" if x != x else (".inf" if x > 0 else "-.inf"))


def _yaml_list(row, finite: bool = False) -> str:
    return "[" + ", ".join(map(repr, row) if finite else map(_yaml_item, row)) + "]"


def yaml_string(text: str) -> str:
    """``text`` as a YAML double-quoted scalar (JSON's escapes are YAML's)."""
    return json.dumps(str(text))


def ros_yaml_text(robot: Robot, samples, frame_id: str = "world", comment: str = "", effort: str = "none") -> str:
    """``trajectory_msgs/msg/JointTrajectory`` (ROS 2 field names) as YAML: joint names of
    the cables (position = length [m]) and of the base x, y, yaw joints
    (:mod:`planner.exporters.ros`); ``effort`` empty, or with ``effort="tensions"`` the cable
    tensions [N] (0 for base joints); ``time_from_start`` as {sec, nanosec}. Names are
    written as quoted YAML strings."""
    s = samples
    P, V, A, E = joint_arrays(robot, samples, effort)
    note = " ".join(str(comment).split())
    lines = [f"# trajectory_msgs/msg/JointTrajectory (ROS 2 field names){(' - ' + note) if note else ''}",
             "# positions: cable lengths [m], base x, y [m], yaw [rad]; velocities and accelerations",
             "# their first and second time derivatives; effort: "
             + ("cable tensions [N] (0 for base joints)" if E is not None else "empty (tensions: trajectory.csv/json "
                "and the bag's tensions topic)"),
             "header:", "  stamp: {sec: 0, nanosec: 0}", f"  frame_id: {yaml_string(frame_id)}",
             "joint_names: [" + ", ".join(yaml_string(n) for n in ros_joint_names(robot)) + "]", "points:"]
    fin = [bool(np.all(np.isfinite(X))) for X in (P, V, A)] + [E is None or bool(np.all(np.isfinite(E)))]
    E_rows = [[]] * len(s.t) if E is None else E.tolist()
    for t, p_, v_, a_, e_ in zip(s.t.tolist(), P.tolist(), V.tolist(), A.tolist(), E_rows):
        sec, ns = divmod(int(round(t * 1e9)), 1_000_000_000)
        lines.append(f"- positions: {_yaml_list(p_, fin[0])}\n  velocities: {_yaml_list(v_, fin[1])}\n"
                     f"  accelerations: {_yaml_list(a_, fin[2])}\n  effort: {_yaml_list(e_, fin[3])}\n"
                     f"  time_from_start: {{sec: {sec}, nanosec: {ns}}}")
    return "\n".join(lines) + "\n"


def write_all(robot: Robot, samples, metadata: dict, out_dir, stem: str = "trajectory", effort: str = "none",
              bag: bool = True) -> dict[str, str]:
    """Write ``stem``.csv, .json, .yaml and (with ``bag``) the rosbag2 directory
    ``stem``_bag (:mod:`planner.exporters.bag`) into ``out_dir``, each atomically; returns
    the paths by format. ``effort`` ("none" or "tensions") fills JointTrajectory's effort."""
    from pathlib import Path

    if effort not in EFFORTS:
        raise ValueError(f"effort must be one of {EFFORTS}, got {effort!r}")
    out = Path(out_dir)
    paths = {"csv": out / f"{stem}.csv", "json": out / f"{stem}.json", "yaml": out / f"{stem}.yaml"}
    write_text_atomic(paths["csv"], csv_text(robot, samples))
    write_text_atomic(paths["json"], json_text(robot, samples, metadata))
    write_text_atomic(paths["yaml"], ros_yaml_text(robot, samples, comment=f"robot {robot.name}", effort=effort))
    if bag:
        from planner.exporters.bag import write_bag

        paths["bag"] = write_bag(robot, samples, out / f"{stem}_bag", effort=effort)
    return {k: str(v) for k, v in paths.items()}
