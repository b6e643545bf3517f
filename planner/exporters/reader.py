"""Read an exported trajectory (``trajectory.json`` or ``trajectory.csv``) back into arrays,
checking it against the robot it claims to drive. Bad files raise
:class:`planner.errors.InputError` naming the file, the field and the problem."""

from __future__ import annotations

import csv
import io
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from planner.errors import InputError
from planner.exporters.table import columns, rate_name
from planner.formats import TRAJECTORY
from planner.model.loader import read_text
from planner.model.robot import Robot


@dataclass
class ExportedTrajectory:
    """Arrays of an exported trajectory (see :mod:`planner.exporters.table` for the meaning):
    ``t`` (K,); ``platform``, ``platform_rate`` (K, n_pose); ``bases``, ``base_rate`` (K, p, 3);
    ``cable_length``, ``cable_speed``, ``tension`` (K, m); ``margin``, ``segment`` (K,);
    accelerations (``platform_accel``, ``base_accel``, ``cable_accel``) where the file has
    them (JSON), else None; ``metadata`` (JSON) or {}; ``source`` the file name."""

    source: str
    t: np.ndarray
    platform: np.ndarray
    platform_rate: np.ndarray
    bases: np.ndarray
    base_rate: np.ndarray
    cable_length: np.ndarray
    cable_speed: np.ndarray
    tension: np.ndarray
    margin: np.ndarray
    segment: np.ndarray
    platform_accel: np.ndarray | None = None
    base_accel: np.ndarray | None = None
    cable_accel: np.ndarray | None = None
    metadata: dict = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.t)


def _column(data: dict, name: str, src: str, K: int | None, where: str = "data") -> np.ndarray:
    if name not in data:
        raise InputError(src, f"{where}.{name}", "missing column")
    try:
        v = np.array([np.nan if x is None else x for x in data[name]], dtype=float)
    except (TypeError, ValueError):
        raise InputError(src, f"{where}.{name}", "expected numbers") from None
    if v.ndim != 1 or (K is not None and len(v) != K):
        raise InputError(src, f"{where}.{name}", f"expected {K} values, got {v.size}")
    return v


def assemble(robot: Robot, get, src: str, metadata: dict, acc_get=None) -> ExportedTrajectory:
    coords = robot.platform.model.pose_coords
    t = get("t")
    K = len(t)
    if K < 2:
        raise InputError(src, "t", f"need at least 2 samples, got {K}")
    if not np.all(np.isfinite(t)) or not np.all(np.diff(t) > 0):
        raise InputError(src, "t", "times must be finite and strictly increasing")
    P = np.column_stack([get(f"platform.{c}") for c in coords])
    dP = np.column_stack([get(f"platform.{rate_name(c)}") for c in coords])
    B = np.stack([np.column_stack([get(f"base.{b.name}.{k}") for k in ("x", "y", "yaw")]) for b in robot.bases], axis=1)
    dB = np.stack([np.column_stack([get(f"base.{b.name}.{k}") for k in ("vx", "vy", "yaw_rate")]) for b in robot.bases], axis=1)
    L = np.column_stack([get(f"cable.{c.name}.length") for c in robot.cables])
    dL = np.column_stack([get(f"cable.{c.name}.speed") for c in robot.cables])
    T = np.column_stack([get(f"cable.{c.name}.tension") for c in robot.cables])
    for name, arr in (("platform", P), ("platform rates", dP), ("bases", B), ("base rates", dB), ("cable lengths", L),
                      ("cable speeds", dL)):
        if not np.all(np.isfinite(arr)):
            raise InputError(src, name, "values must be finite numbers")
    seg = get("segment")
    if not np.all(np.isfinite(seg)) or np.any(seg != np.round(seg)) or np.any(seg < 0):
        raise InputError(src, "segment", "expected non-negative integers")
    out = ExportedTrajectory(src, t, P, dP, B, dB, L, dL, T, get("margin"), seg.astype(int), metadata=metadata)
    if acc_get is not None:
        out.platform_accel = np.column_stack([acc_get(f"platform.{c}") for c in coords])
        out.base_accel = np.stack([np.column_stack([acc_get(f"base.{b.name}.{k}") for k in ("x", "y", "yaw")])
                                   for b in robot.bases], axis=1)
        out.cable_accel = np.column_stack([acc_get(f"cable.{c.name}.length") for c in robot.cables])
        for name, arr in (("accelerations", out.platform_accel), ("accelerations", out.base_accel)):
            if not np.all(np.isfinite(arr)):
                raise InputError(src, name, "values must be finite numbers")
    return out


def load_trajectory(path, robot: Robot) -> ExportedTrajectory:
    """Read ``path`` (.json or .csv) for ``robot``."""
    path = Path(path)
    src = str(path)
    if not path.exists():
        raise InputError(src, "", "file not found")
    if path.is_dir():
        raise InputError(src, "", "is a directory, not a trajectory file (.json or .csv)")
    suffix = path.suffix.lower()
    if suffix == ".json":
        try:
            doc = json.loads(read_text(path))
        except json.JSONDecodeError as exc:
            raise InputError(src, "", f"not valid JSON ({exc})") from None
        TRAJECTORY.check(doc, src)
        meta = doc.get("metadata") or {}
        name = (meta.get("robot") or {}).get("name") if isinstance(meta.get("robot"), dict) else meta.get("robot")
        if name is not None and name != robot.name:
            raise InputError(src, "metadata.robot", f"trajectory is for robot {name!r}, the scenario's robot is {robot.name!r}")
        data = doc.get("data")
        if data is None:
            raise InputError(src, "data", "missing")
        if not isinstance(data, dict):
            raise InputError(src, "data", f"must be an object of columns, got {type(data).__name__}")
        K = len(data.get("t", []))
        acc = doc.get("accelerations")
        acc_get = (lambda c: _column(acc, c, src, K, "accelerations")) if isinstance(acc, dict) else None
        return assemble(robot, lambda c: _column(data, c, src, K), src, meta, acc_get)
    if suffix == ".csv":
        rows = list(csv.reader(io.StringIO(read_text(path), newline="")))
        if not rows:
            raise InputError(src, "", "empty file")
        header = rows[0]
        missing = [c for c in columns(robot) if c not in header]
        if missing:
            raise InputError(src, missing[0], f"missing column (robot {robot.name!r} needs {len(columns(robot))} columns)")
        numbered = [(k, r) for k, r in enumerate(rows[1:], start=2) if r]  # file line numbers
        body = [r for _, r in numbered]
        if not body:
            raise InputError(src, "", "no data rows below the header")
        for k, r in numbered:
            if len(r) != len(header):
                raise InputError(src, f"line {k}", f"{len(r)} values, the header has {len(header)} columns")
        try:
            M = np.array(body, dtype=float)
        except ValueError:
            bad = next(k for k, r in enumerate(body) if not _numeric(r))
            raise InputError(src, f"row {bad + 2}", "expected numbers in every column") from None
        if M.ndim != 2 or M.shape[1] != len(header):
            raise InputError(src, "", f"every row needs {len(header)} values")
        idx = {c: k for k, c in enumerate(header)}
        return assemble(robot, lambda c: M[:, idx[c]], src, {})
    raise InputError(src, "", "expected a .json or .csv trajectory (the ROS .yaml holds joints only)")


def _numeric(row) -> bool:
    try:
        [float(x) for x in row]
        return True
    except ValueError:
        return False
