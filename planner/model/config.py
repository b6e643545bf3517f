"""Configurations: the platform pose plus one [x, y, yaw] per base (world frame).

Platform pose coordinates by model: ``point2`` [x, z]; ``planar3`` [x, z, theta_y];
``point3`` [x, y, z]; ``spatial6`` [x, y, z, roll, pitch, yaw] (R = Rz(yaw) Ry(pitch) Rx(roll)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from planner.errors import InputError
from planner.model.robot import Robot, frozen_array


@dataclass(frozen=True)
class Configuration:
    """``platform`` (n_pose,) and ``bases`` (p, 3) as read-only arrays."""

    platform: np.ndarray
    bases: np.ndarray

    @staticmethod
    def of(robot: Robot, platform, bases, source: str = "configuration") -> "Configuration":
        """Validate shapes and values against ``robot`` and build a configuration."""
        coords = robot.platform.model.pose_coords
        try:
            pl = np.array(platform, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise InputError(source, "platform", f"expected {len(coords)} numbers ({', '.join(coords)})") from None
        if pl.shape != (len(coords),):
            raise InputError(source, "platform", f"a {robot.platform.model.name} pose has {len(coords)} numbers ({', '.join(coords)}), got {pl.size}")
        try:
            bs = np.array(bases, dtype=float)
        except (TypeError, ValueError):
            raise InputError(source, "bases", "expected one [x, y, yaw] per base") from None
        if bs.ndim != 2 or bs.shape[1] != 3:
            raise InputError(source, "bases", "expected one [x, y, yaw] per base")
        if bs.shape[0] != robot.p:
            raise InputError(source, "bases", f"robot {robot.name!r} has {robot.p} bases ({', '.join(b.name for b in robot.bases)}), got {bs.shape[0]} poses")
        if not (np.all(np.isfinite(pl)) and np.all(np.isfinite(bs))):
            raise InputError(source, "", "coordinates must be finite numbers")
        return Configuration(frozen_array(pl), frozen_array(bs))


def parse_numbers(text: str, what: str, count: int | None = None, nonnegative: bool = False) -> list[float]:
    """Parse ``"1.5,-2,0"`` (commas or spaces) into finite floats (``nonnegative``: >= 0),
    with a one-line error."""
    stripped = text.strip()
    if stripped.endswith(","):  # a trailing comma is harmless
        stripped = stripped[:-1]
    items = [p.strip() for p in stripped.split(",")] if "," in stripped else [stripped]
    if "," in stripped and any(not p for p in items):
        raise InputError(what, "", f"empty value in {text!r}")
    parts = [p for item in items for p in item.split() if p]
    try:
        vals = [float(p) for p in parts]
    except ValueError:
        bad = next(p for p in parts if not _is_float(p))
        raise InputError(what, "", f"{bad!r} is not a number") from None
    if count is not None and len(vals) != count:
        raise InputError(what, "", f"expected {count} numbers, got {len(vals)}")
    bad = [v for v in vals if not math.isfinite(v)]
    if bad:
        raise InputError(what, "", f"values must be finite numbers, got {bad[0]}")
    if nonnegative and any(v < 0 for v in vals):
        raise InputError(what, "", f"values must be >= 0, got {min(vals):g}")
    return vals


def parse_bases(text: str, what: str = "--bases") -> list[list[float]]:
    """Parse ``"X,Y,YAW;X,Y,YAW"`` into a list of base poses."""
    groups = [g for g in text.split(";") if g.strip()]
    if not groups:
        raise InputError(what, "", "expected 'X,Y,YAW;X,Y,YAW;...'")
    return [parse_numbers(g, f"{what} (base {k + 1})", 3) for k, g in enumerate(groups)]


def _is_float(s: str) -> bool:
    try:
        float(s)
        return True
    except ValueError:
        return False


def read_config_file(path: str | Path) -> dict:
    """Read a configuration file (TOML or JSON) holding ``platform``, ``bases`` and
    optionally ``payload`` and ``wrench``."""
    from planner.model.loader import read_json, read_toml

    path = Path(path)
    data = read_json(path) if path.suffix.lower() == ".json" else read_toml(path)
    if not isinstance(data, dict):
        raise InputError(str(path), "", "expected an object with 'platform' and 'bases'")
    unknown = set(data) - {"platform", "bases", "payload", "wrench"}
    if unknown:
        raise InputError(str(path), sorted(unknown)[0], "unknown field (expected platform, bases, payload, wrench)")
    for f in ("platform", "bases"):
        if f not in data:
            raise InputError(str(path), f, "missing required field")
    return data
