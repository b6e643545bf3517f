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
import re
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import orjson

from planner.atomic import write_chunks_atomic
from planner.exporters.ros import EFFORTS, ros_joint_names
from planner.exporters.table import columns, extras, table, units
from planner.exporters.text import BLOCK, CSV, YAML, ColumnFormat, Numbers, RowFormat
from planner.formats import TRAJECTORY
from planner.model.robot import Robot

#: trajectory.json's format name and version (planner.formats.TRAJECTORY)
FORMAT, VERSION = TRAJECTORY.name, TRAJECTORY.version


def _list(a) -> list:
    a = np.asarray(a, dtype=float)
    out = a.tolist()
    if not np.all(np.isfinite(a)):
        out = [v if math.isfinite(v) else None for v in out]
    return out


def _json_plain(doc: dict) -> str:
    """``doc`` (numpy arrays as lists, NaN as null) by the standard library's json."""
    def plain(v):
        if isinstance(v, np.ndarray):
            return _list(v) if v.dtype.kind == "f" else v.tolist()
        if isinstance(v, dict):
            return {k: plain(x) for k, x in v.items()}
        return v

    return json.dumps(plain(doc), separators=(",", ":"), allow_nan=False)


def yaml_string(text: str) -> str:
    """``text`` as a YAML double-quoted scalar (JSON's escapes are YAML's)."""
    return json.dumps(str(text))


def _yaml_header(robot: Robot, frame_id: str, comment: str, with_effort: bool) -> bytes:
    note = " ".join(str(comment).split())
    lines = [f"# trajectory_msgs/msg/JointTrajectory (ROS 2 field names){(' - ' + note) if note else ''}",
             "# positions: cable lengths [m], base x, y [m], yaw [rad]; velocities and accelerations",
             "# their first and second time derivatives; effort: "
             + ("cable tensions [N] (0 for base joints)" if with_effort else "empty (tensions: trajectory.csv/json "
                "and the bag's tensions topic)"),
             "header:", "  stamp: {sec: 0, nanosec: 0}", f"  frame_id: {yaml_string(frame_id)}",
             "joint_names: [" + ", ".join(yaml_string(n) for n in ros_joint_names(robot)) + "]", "points:"]
    return "\n".join(lines).encode() + b"\n"


_PLACEHOLDER = re.compile(rb'"@@mcdpr-column-(\d+)@@"')


def _texts(robot: Robot, samples, want=("csv", "json", "yaml"), metadata: dict | None = None,
           effort: str = "none", comment: str = "", frame_id: str = "world", block: int = BLOCK) -> dict:
    """The files ``want`` (csv, json, yaml) as lists of byte strings, from one orjson pass
    over the export's numbers (:mod:`planner.exporters.text`)."""
    from planner.exporters.cdr import stamps

    if effort not in EFFORTS:
        raise ValueError(f"effort must be one of {EFFORTS}, got {effort!r}")
    s = samples
    K = len(s.t)
    cols = columns(robot)
    tab = table(robot, s)
    ex = extras(robot, s)
    nb = Numbers(K)
    for c in cols:
        nb.add(f"data:{c}", tab[c], integral=c == "segment")
    for group in ("accelerations", "wheels", "winch"):
        for c, v in ex[group].items():
            nb.add(f"{group}:{c}", v)
    nb.add("payload", ex["payload"]["payload"])
    sec, ns = stamps(s.t)
    nb.add("sec", sec, integral=True)
    nb.add("nanosec", ns, integral=True)
    nb.add("zero", np.zeros(K))
    out: dict[str, list[bytes]] = {}
    fmts = {}
    if "csv" in want:
        head = io.StringIO()
        csv.writer(head, lineterminator="\n").writerow(cols)  # quotes a name holding , " or a line break
        out["csv"] = [head.getvalue().encode()]
        fmts["csv"] = RowFormat(nb, [f"data:{c}" for c in cols], [b""] + [b","] * (len(cols) - 1) + [b"\n"], CSV)
    if "yaml" in want:
        bases = [(b.name, k) for b in robot.bases for k in range(3)]
        xyz, rates = ("x", "y", "yaw"), ("vx", "vy", "yaw_rate")
        P = [f"data:cable.{c.name}.length" for c in robot.cables] + [f"data:base.{b}.{xyz[k]}" for b, k in bases]
        V = [f"data:cable.{c.name}.speed" for c in robot.cables] + [f"data:base.{b}.{rates[k]}" for b, k in bases]
        A = [f"accelerations:cable.{c.name}.length" for c in robot.cables] + \
            [f"accelerations:base.{b}.{xyz[k]}" for b, k in bases]
        keys = P + V + A
        seps = [b"- positions: ["] + [b","] * (len(P) - 1) + [b"]\n  velocities: ["] + [b","] * (len(V) - 1) \
            + [b"]\n  accelerations: ["] + [b","] * (len(A) - 1)
        if effort == "tensions":
            keys += [f"data:cable.{c.name}.tension" for c in robot.cables] + ["zero"] * (3 * robot.p)
            seps += [b"]\n  effort: ["] + [b","] * (len(P) - 1) + [b"]\n  time_from_start: {sec: "]
        else:
            seps += [b"]\n  effort: []\n  time_from_start: {sec: "]
        keys += ["sec", "nanosec"]
        seps += [b", nanosec: ", b"}\n"]
        out["yaml"] = [_yaml_header(robot, frame_id, comment, effort == "tensions")]
        fmts["yaml"] = RowFormat(nb, keys, seps, YAML)
    json_keys: list[str] = []
    if "json" in want:
        json_keys = [f"data:{c}" for c in cols] + [f"{g}:{c}" for g in ("accelerations", "wheels", "winch")
                                                   for c in ex[g]] + ["payload"]
        fmts["json"] = ColumnFormat(nb, json_keys)
    # the compiled passes release the GIL: two threads write a block's files while this
    # one formats the next block's numbers
    parts: dict[str, list] = {kind: [] for kind in fmts}
    with ThreadPoolExecutor(max_workers=2) as pool:
        for B, src, starts, ends in nb.blocks(block):
            for kind, fmt in fmts.items():
                parts[kind].append(pool.submit(fmt.text, B, src, starts, ends))
    for kind in ("csv", "yaml"):
        if kind in fmts:
            out[kind] += [f.result() for f in parts[kind]]
    if "json" in want:
        arrays = fmts["json"].arrays([f.result() for f in parts["json"]])
        out["json"] = _json_pieces(robot, s, metadata or {}, cols, ex, json_keys, arrays)
    return out


def _json_pieces(robot, s, metadata, cols, ex, keys, arrays) -> list[bytes]:
    """trajectory.json: the document with a placeholder per column, written by orjson, the
    columns' numbers spliced in."""
    ph = {k: f"@@mcdpr-column-{q}@@" for q, k in enumerate(keys)}
    doc = {**TRAJECTORY.stamp(), "metadata": metadata, "columns": cols, "units": units(robot),
           "data": {c: ph[f"data:{c}"] for c in cols}}
    for group in ("accelerations", "wheels", "winch"):
        doc[group] = {c: ph[f"{group}:{c}"] for c in ex[group]}
    doc["payload"] = ph["payload"]
    doc["tda_feasible"] = np.asarray(ex["tda_feasible"]["tda_feasible"], dtype=bool)
    try:
        text = orjson.dumps(doc, option=orjson.OPT_SERIALIZE_NUMPY | orjson.OPT_NON_STR_KEYS)
    except TypeError:  # metadata orjson cannot write (e.g. big ints): the standard library's way
        text = None
    parts = [] if text is None else _PLACEHOLDER.split(text)
    if text is None or len(parts) != 2 * len(keys) + 1 or \
            [int(x) for x in parts[1::2]] != list(range(len(keys))):  # (a placeholder in the metadata)
        return [json_bytes_plain(robot, s, metadata)]
    out = [parts[0]]
    for q in range(len(keys)):
        out += [arrays[q], parts[2 * q + 2]]
    return out


def json_bytes_plain(robot: Robot, samples, metadata: dict) -> bytes:
    """trajectory.json by orjson on the whole document (or the standard library's json
    for metadata orjson cannot write): the reference of the spliced one."""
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
        return orjson.dumps(doc, option=orjson.OPT_SERIALIZE_NUMPY | orjson.OPT_NON_STR_KEYS)
    except TypeError:
        return _json_plain(doc).encode()


def csv_bytes(robot: Robot, samples) -> bytes:
    """The CSV file: header then one row per sample (shortest round-trip decimals; nan,
    inf and -inf as Python writes them; the segment as an integer)."""
    return b"".join(_texts(robot, samples, ("csv",))["csv"])


def csv_text(robot: Robot, samples) -> str:
    """The CSV text (:func:`csv_bytes`)."""
    return csv_bytes(robot, samples).decode()


def json_bytes(robot: Robot, samples, metadata: dict) -> bytes:
    """The JSON file (NaN and infinities written as null; shortest round-trip decimals)."""
    return b"".join(_texts(robot, samples, ("json",), metadata)["json"])


def json_text(robot: Robot, samples, metadata: dict) -> str:
    """The JSON text (:func:`json_bytes`)."""
    return json_bytes(robot, samples, metadata).decode()


def ros_yaml_bytes(robot: Robot, samples, frame_id: str = "world", comment: str = "", effort: str = "none") -> bytes:
    """``trajectory_msgs/msg/JointTrajectory`` (ROS 2 field names) as YAML: joint names of
    the cables (position = length [m]) and of the base x, y, yaw joints
    (:mod:`planner.exporters.ros`); ``effort`` empty, or with ``effort="tensions"`` the cable
    tensions [N] (0 for base joints); ``time_from_start`` as {sec, nanosec}. Names are
    written as quoted YAML strings; numbers as shortest round-trip decimals (.nan, .inf,
    -.inf where not finite), in flow sequences without spaces ([1.5,2.0])."""
    return b"".join(_texts(robot, samples, ("yaml",), effort=effort, comment=comment, frame_id=frame_id)["yaml"])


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
    texts = _texts(robot, samples, ("csv", "json", "yaml"), metadata, effort, comment=f"robot {robot.name}")
    # the files are written (and flushed to disk) by a second thread while this one writes
    # the bag: writing releases the GIL, and a 1 kHz export is hundreds of megabytes
    with ThreadPoolExecutor(max_workers=1) as pool:
        done = [write_chunks_atomic(paths[kind], texts[kind], pool) for kind in ("csv", "json", "yaml")]
        if bag:
            from planner.exporters.bag import write_bag

            paths["bag"] = write_bag(robot, samples, out / f"{stem}_bag", effort=effort)
        for f in done:
            f.result()
    return {k: str(v) for k, v in paths.items()}
