"""Writers of an exported trajectory: CSV (header row, one row per sample), JSON (the same
columns plus accelerations, wheels, winch angles and metadata) and a ROS
``trajectory_msgs/msg/JointTrajectory`` message as YAML (readable without ROS), and a
rosbag2 bag (:mod:`planner.exporters.bag`). Every file is written atomically (:func:`planner.atomic.write_bytes_atomic`).
Numbers are written by orjson (shortest round-trip decimals, one call per matrix: a
1 kHz export has millions of them).
"""

from __future__ import annotations

import csv
import io
import json
import math
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import orjson

from planner.atomic import write_chunks_atomic
from planner.exporters.ros import EFFORTS, joint_arrays, ros_joint_names
from planner.exporters.table import columns, extras, table, units
from planner.formats import TRAJECTORY
from planner.model.robot import Robot

#: trajectory.json's format name and version (planner.formats.TRAJECTORY)
FORMAT, VERSION = TRAJECTORY.name, TRAJECTORY.version


def _num(x: float) -> str:
    return repr(float(x)) if math.isfinite(x) else ("nan" if x != x else ("inf" if x > 0 else "-inf"))


_NUMPY = orjson.OPT_SERIALIZE_NUMPY


def _rows(M: np.ndarray, sep: bytes, fmt) -> list[bytes]:
    """The rows of the float matrix M (K, n) as ``sep``-separated shortest round-trip
    decimals (orjson's, one call for the whole matrix); rows holding NaN or infinities,
    which JSON has no numbers for, by ``fmt`` (one value -> text)."""
    M = np.ascontiguousarray(M, dtype=np.float64)
    K = M.shape[0]
    if K == 0:
        return []
    if M.shape[1] == 0:
        return [b""] * K
    body = orjson.dumps(M, option=_NUMPY)[2:-2]
    if sep != b",":
        body = body.replace(b",", sep)
    rows = body.split(b"]" + sep + b"[")
    for k in np.flatnonzero(~np.isfinite(M).all(axis=1)).tolist():
        rows[k] = sep.join(fmt(x).encode() for x in M[k].tolist())
    return rows


def _ints(a) -> list[bytes]:
    a = np.ascontiguousarray(a, dtype=np.int64)
    return orjson.dumps(a, option=_NUMPY)[1:-1].split(b",") if len(a) else []


#: rows formatted per orjson call (a block's text stays in the CPU's caches)
BLOCK = 2048


def csv_chunks(robot: Robot, samples, block: int = BLOCK):
    """The CSV file in pieces: the header then blocks of rows (shortest round-trip
    decimals; nan, inf and -inf as Python writes them; the segment as an integer)."""
    cols = columns(robot)
    tab = table(robot, samples)
    seg = np.asarray(tab["segment"], dtype=np.int64)
    head = io.StringIO()
    csv.writer(head, lineterminator="\n").writerow(cols)  # quotes a name holding , " or a line break
    yield head.getvalue().encode()
    K = len(seg)
    M = np.empty((K, len(cols)))
    for k, c in enumerate(cols[:-1]):
        M[:, k] = tab[c]
    M[:, -1] = seg
    for k0 in range(0, K, block):
        B = M[k0:k0 + block]
        if np.isfinite(B).all() and np.abs(B[:, -1]).max() < 2**52:
            # one orjson call; the segment (the last column, integral) is written N.0, so each
            # row's end "N.0],[" becomes "N\n"
            body = orjson.dumps(B, option=_NUMPY)[2:-4].replace(b".0],[", b"\n")
            yield body + b"\n"
        else:
            rows = _rows(B[:, :-1], b",", _num)
            yield b"\n".join(b"%b,%b" % pair for pair in zip(rows, _ints(seg[k0:k0 + block]))) + b"\n"


def csv_bytes(robot: Robot, samples) -> bytes:
    """The CSV file (:func:`csv_chunks`)."""
    return b"".join(csv_chunks(robot, samples))


def csv_text(robot: Robot, samples) -> str:
    """The CSV text (:func:`csv_bytes`)."""
    return csv_bytes(robot, samples).decode()


def _list(a) -> list:
    a = np.asarray(a, dtype=float)
    out = a.tolist()
    if not np.all(np.isfinite(a)):
        out = [v if math.isfinite(v) else None for v in out]
    return out


def json_bytes(robot: Robot, samples, metadata: dict) -> bytes:
    """The JSON file (NaN and infinities written as null; shortest round-trip decimals)."""
    tab = table(robot, samples)
    f64 = lambda v: np.ascontiguousarray(v, dtype=np.float64)  # noqa: E731 (orjson: NaN -> null)
    doc = {**TRAJECTORY.stamp(), "metadata": metadata, "columns": columns(robot),
           "units": units(robot),
           "data": {c: (f64(v) if c != "segment" else np.ascontiguousarray(v, dtype=np.int64)) for c, v in tab.items()}}
    for key, group in extras(robot, samples).items():
        if key in ("payload", "tda_feasible"):
            doc[key] = f64(group[key]) if key == "payload" else np.asarray(group[key], dtype=bool)
        else:
            doc[key] = {c: f64(v) for c, v in group.items()}
    try:
        return orjson.dumps(doc, option=_NUMPY | orjson.OPT_NON_STR_KEYS)
    except TypeError:  # metadata orjson cannot write (e.g. big ints): the standard library's way
        return _json_plain(doc).encode()


def _json_plain(doc: dict) -> str:
    """``doc`` (numpy arrays as lists, NaN as null) by the standard library's json."""
    def plain(v):
        if isinstance(v, np.ndarray):
            return _list(v) if v.dtype.kind == "f" else v.tolist()
        if isinstance(v, dict):
            return {k: plain(x) for k, x in v.items()}
        return v

    return json.dumps(plain(doc), separators=(",", ":"), allow_nan=False)


def json_text(robot: Robot, samples, metadata: dict) -> str:
    """The JSON text (:func:`json_bytes`)."""
    return json_bytes(robot, samples, metadata).decode()


def _yaml_item(x: float) -> str:
    return repr(x) if math.isfinite(x) else (".nan" if x != x else (".inf" if x > 0 else "-.inf"))


def _yaml_list(row, finite: bool = False) -> str:
    return "[" + ", ".join(map(repr, row) if finite else map(_yaml_item, row)) + "]"


def yaml_string(text: str) -> str:
    """``text`` as a YAML double-quoted scalar (JSON's escapes are YAML's)."""
    return json.dumps(str(text))


def ros_yaml_chunks(robot: Robot, samples, frame_id: str = "world", comment: str = "", effort: str = "none",
                    block: int = BLOCK):
    """``trajectory_msgs/msg/JointTrajectory`` (ROS 2 field names) as YAML, in pieces: joint
    names of the cables (position = length [m]) and of the base x, y, yaw joints
    (:mod:`planner.exporters.ros`); ``effort`` empty, or with ``effort="tensions"`` the cable
    tensions [N] (0 for base joints); ``time_from_start`` as {sec, nanosec}. Names are
    written as quoted YAML strings; numbers as shortest round-trip decimals (.nan, .inf,
    -.inf where not finite), in flow sequences without spaces ([1.5,2.0])."""
    from planner.exporters.cdr import stamps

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
    yield "\n".join(lines).encode() + b"\n"
    sec, ns = stamps(s.t)
    for k0 in range(0, len(s.t), block):
        b = slice(k0, k0 + block)
        parts = (P[b], V[b], A[b], None if E is None else E[b], sec[b], ns[b])
        body = _points_fast(*parts)
        if body is None:  # not finite, or a value equal to a marker: row by row
            rows = [_rows(X, b",", _yaml_item) for X in parts[:3]]
            rows.append([b""] * len(parts[4]) if E is None else _rows(parts[3], b",", _yaml_item))
            body = b"\n".join(b"- positions: [%b]\n  velocities: [%b]\n  accelerations: [%b]\n  effort: [%b]\n"
                              b"  time_from_start: {sec: %b, nanosec: %b}" % item
                              for item in zip(*rows, _ints(parts[4]), _ints(parts[5])))
        yield body + b"\n"


def ros_yaml_bytes(robot: Robot, samples, frame_id: str = "world", comment: str = "", effort: str = "none") -> bytes:
    """The JointTrajectory YAML (:func:`ros_yaml_chunks`)."""
    return b"".join(ros_yaml_chunks(robot, samples, frame_id, comment, effort))


#: marker values between a point's fields in :func:`_points_fast` (never a joint value: checked)
_MARKS = (-7.25e-301, -7.5e-301, -7.75e-301, -8.25e-301, -8.5e-301)


def _points_fast(P, V, A, E, sec, ns) -> bytes | None:
    """The ``points`` items of the JointTrajectory YAML in one orjson call: a row per point
    [positions, m1, velocities, m2, accelerations, m3, effort, m4, sec, m5, nanosec] with
    marker columns whose text is then replaced by the field names; None when a value is
    not finite or equals a marker (the caller writes row by row)."""
    K = len(sec)
    parts = [P, V, A] + ([] if E is None else [E])
    if not all(np.isfinite(X).all() for X in parts) or np.abs(sec).max() >= 2**52:
        return None
    marks = [float(v) for v in _MARKS]
    if any(np.isin(X, marks).any() for X in parts):
        return None
    cols = [P, np.full((K, 1), marks[0]), V, np.full((K, 1), marks[1]), A, np.full((K, 1), marks[2])]
    if E is not None:
        cols.append(E)
    cols += [np.full((K, 1), marks[3]), sec[:, None].astype(np.float64), np.full((K, 1), marks[4]),
             ns[:, None].astype(np.float64)]
    Z = np.hstack(cols)
    tok = [orjson.dumps(v) for v in marks]
    body = orjson.dumps(Z, option=_NUMPY)[2:-2]
    body = body.replace(b"," + tok[0] + b",", b"]\n  velocities: [")
    body = body.replace(b"," + tok[1] + b",", b"]\n  accelerations: [")
    if E is None:
        body = body.replace(b"," + tok[2] + b"," + tok[3] + b",", b"]\n  effort: []\n  time_from_start: {sec: ")
    else:
        body = body.replace(b"," + tok[2] + b",", b"]\n  effort: [")
        body = body.replace(b"," + tok[3] + b",", b"]\n  time_from_start: {sec: ")
    # sec and nanosec are integral: written N.0
    body = body.replace(b".0," + tok[4] + b",", b", nanosec: ")
    body = body.replace(b".0],[", b"}\n- positions: [")
    return b"- positions: [" + body[:-2] + b"}"  # (the last row's ".0")


def ros_yaml_text(robot: Robot, samples, frame_id: str = "world", comment: str = "", effort: str = "none") -> str:
    """The YAML text (:func:`ros_yaml_bytes`)."""
    return ros_yaml_bytes(robot, samples, frame_id, comment, effort).decode()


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
    # each file is written (and flushed to disk) by a second thread while this one formats
    # the next piece: writing releases the GIL, and a 1 kHz export is hundreds of megabytes
    with ThreadPoolExecutor(max_workers=1) as pool:
        done = [write_chunks_atomic(paths["csv"], csv_chunks(robot, samples), pool),
                write_chunks_atomic(paths["json"], [json_bytes(robot, samples, metadata)], pool),
                write_chunks_atomic(paths["yaml"], ros_yaml_chunks(robot, samples, comment=f"robot {robot.name}",
                                                                   effort=effort), pool)]
        if bag:
            from planner.exporters.bag import write_bag

            paths["bag"] = write_bag(robot, samples, out / f"{stem}_bag", effort=effort)
        for f in done:
            f.result()
    return {k: str(v) for k, v in paths.items()}
