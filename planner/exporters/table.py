"""The exported table: column names, units and values of a sampled trajectory.

Columns, in order (SI units, world frame):

* ``t`` [s];
* ``platform.<coord>`` (the platform model's pose coordinates, m or rad) and their rates
  ``platform.v<coord>`` for x, y, z [m/s] and ``platform.<coord>_rate`` for angles [rad/s];
* per base: ``base.<name>.x``, ``.y`` [m], ``.yaw`` [rad, continuous: not wrapped],
  ``.vx``, ``.vy`` [m/s], ``.yaw_rate`` [rad/s];
* per cable: ``cable.<name>.length`` [m], ``.speed`` [m/s], ``.tension`` [N] (nan where the
  tension distribution has no solution);
* ``margin`` (capacity margin of the scenario's required wrench set, N or N m), ``segment``
  (0-based way-point index the sample's segment leads to).

JSON adds accelerations (``platform.<coord>``, ``base.<name>.x|y|yaw``,
``cable.<name>.length``: second derivatives), diff-drive wheel angular velocities
(``base.<name>.wheel_left|wheel_right`` [rad/s]), winch angles (``cable.<name>.winch``
[rad] = length / drum radius), the payload and the TDA feasibility per sample.
"""

from __future__ import annotations

import numpy as np

from planner.model.robot import Robot


def rate_name(coord: str) -> str:
    """Column suffix of a coordinate's rate: vx, vy, vz or <angle>_rate."""
    return f"v{coord}" if coord in ("x", "y", "z") else f"{coord}_rate"


def columns(robot: Robot) -> list[str]:
    """Column names in file order (see the module docstring)."""
    coords = robot.platform.model.pose_coords
    out = ["t"] + [f"platform.{c}" for c in coords] + [f"platform.{rate_name(c)}" for c in coords]
    for b in robot.bases:
        out += [f"base.{b.name}.{k}" for k in ("x", "y", "yaw", "vx", "vy", "yaw_rate")]
    for c in robot.cables:
        out += [f"cable.{c.name}.{k}" for k in ("length", "speed", "tension")]
    return out + ["margin", "segment"]


def units(robot: Robot) -> dict[str, str]:
    """Unit of every column."""
    u = {}
    for c in columns(robot):
        last = c.split(".")[-1]
        if c == "t":
            u[c] = "s"
        elif c in ("margin",):
            u[c] = "N (N m for moment components)"
        elif c == "segment":
            u[c] = "1"
        elif last in ("x", "y", "z", "length"):
            u[c] = "m"
        elif last in ("vx", "vy", "vz", "speed"):
            u[c] = "m/s"
        elif last.endswith("_rate"):
            u[c] = "rad/s"
        elif last == "tension":
            u[c] = "N"
        else:
            u[c] = "rad"
    return u


def table(robot: Robot, s) -> dict[str, np.ndarray]:
    """Column -> (K,) values of :class:`planner.timing.samples.TrajectorySamples` ``s``."""
    coords = robot.platform.model.pose_coords
    out: dict[str, np.ndarray] = {"t": s.t}
    for k, c in enumerate(coords):
        out[f"platform.{c}"] = s.platform[:, k]
    for k, c in enumerate(coords):
        out[f"platform.{rate_name(c)}"] = s.platform_rate[:, k]
    for j, b in enumerate(robot.bases):
        for k, name in enumerate(("x", "y", "yaw")):
            out[f"base.{b.name}.{name}"] = s.bases[:, j, k]
        for k, name in enumerate(("vx", "vy", "yaw_rate")):
            out[f"base.{b.name}.{name}"] = s.base_rate[:, j, k]
    for i, c in enumerate(robot.cables):
        out[f"cable.{c.name}.length"] = s.cable_length[:, i]
        out[f"cable.{c.name}.speed"] = s.cable_speed[:, i]
        out[f"cable.{c.name}.tension"] = s.tension[:, i]
    out["margin"] = s.margin
    out["segment"] = s.segment
    return out


def extras(robot: Robot, s) -> dict[str, dict[str, np.ndarray]]:
    """The JSON-only arrays: accelerations, wheels, winch angles, payload, TDA feasibility."""
    coords = robot.platform.model.pose_coords
    acc = {f"platform.{c}": s.platform_accel[:, k] for k, c in enumerate(coords)}
    for j, b in enumerate(robot.bases):
        for k, name in enumerate(("x", "y", "yaw")):
            acc[f"base.{b.name}.{name}"] = s.base_accel[:, j, k]
    for i, c in enumerate(robot.cables):
        acc[f"cable.{c.name}.length"] = s.cable_accel[:, i]
    wheels = {}
    for j, b in enumerate(robot.bases):
        if np.all(np.isfinite(s.wheels[:, j])):
            wheels[f"base.{b.name}.wheel_left"] = s.wheels[:, j, 0]
            wheels[f"base.{b.name}.wheel_right"] = s.wheels[:, j, 1]
    winch = {f"cable.{c.name}.winch": s.winch[:, i] for i, c in enumerate(robot.cables) if np.all(np.isfinite(s.winch[:, i]))}
    return {"accelerations": acc, "wheels": wheels, "winch": winch,
            "payload": {"payload": s.payload}, "tda_feasible": {"tda_feasible": s.tda_feasible.astype(float)}}
