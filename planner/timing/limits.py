"""Joint limits of an MCDPR for time parametrization: velocity limits from the robot file,
acceleration and jerk limits from documented defaults.

Velocity limits (robot file): cable ``speed`` [m/s] bounds |dl/dt| of each cable; base
``speed`` [m/s] bounds the norm of the base's horizontal velocity |(vx, vy)|; base
``yaw_rate`` [rad/s] bounds |d yaw/dt|.

The robot files give no acceleration or jerk limits. Defaults (documented choice, override
them with :func:`default_limits` arguments): every actuator reaches its top speed in
``accel_time`` = 0.5 s (acceleration limit = velocity limit / 0.5 s) and its top
acceleration in ``jerk_time`` = 0.25 s (jerk limit = acceleration limit / 0.25 s). For
MoPICK: cables 0.5 m/s, 1 m/s^2, 4 m/s^3; bases 0.3 m/s, 0.6 m/s^2, 2.4 m/s^3; yaw
1 rad/s, 2 rad/s^2, 8 rad/s^3. Base accelerations and jerks bound the norm of the
horizontal vector, like the speed.

A base whose ``speed`` (``yaw_rate``) is 0 in the file (``fixed`` bases) must not move (turn):
its limits are 0 and any motion is a violation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.errors import InputError
from planner.model.robot import Robot

#: default time to reach the top speed from rest [s]
ACCEL_TIME = 0.5
#: default time to reach the top acceleration from zero [s]
JERK_TIME = 0.25


@dataclass(frozen=True)
class JointLimits:
    """Per-actuator limits (all >= 0, SI units): cables (m,) in m/s, m/s^2, m/s^3; bases
    (p,) horizontal norm in m/s, m/s^2, m/s^3 and yaw in rad/s, rad/s^2, rad/s^3."""

    cable_speed: np.ndarray
    cable_accel: np.ndarray
    cable_jerk: np.ndarray
    base_speed: np.ndarray
    base_accel: np.ndarray
    base_jerk: np.ndarray
    yaw_rate: np.ndarray
    yaw_accel: np.ndarray
    yaw_jerk: np.ndarray
    accel_time: float = ACCEL_TIME
    jerk_time: float = JERK_TIME

    FIELDS = ("cable_speed", "cable_accel", "cable_jerk", "base_speed", "base_accel", "base_jerk",
              "yaw_rate", "yaw_accel", "yaw_jerk")

    def to_dict(self) -> dict:
        d = {f: np.asarray(getattr(self, f), dtype=float).tolist() for f in self.FIELDS}
        d["accel_time"] = self.accel_time
        d["jerk_time"] = self.jerk_time
        return d

    @staticmethod
    def from_dict(d: dict, robot: Robot, source: str = "limits") -> "JointLimits":
        """Limits from :meth:`to_dict` output, checked against ``robot``'s sizes."""
        sizes = {"cable": robot.m, "base": robot.p, "yaw": robot.p}
        vals = {}
        for f in JointLimits.FIELDS:
            if f not in d:
                raise InputError(source, f"limits.{f}", "missing")
            try:
                v = np.array(d[f], dtype=float).reshape(-1)
            except (TypeError, ValueError):
                raise InputError(source, f"limits.{f}", "expected a list of numbers") from None
            want = sizes[f.split("_")[0]]
            if v.shape != (want,) or not np.all(np.isfinite(v)) or np.any(v < 0):
                raise InputError(source, f"limits.{f}", f"expected {want} numbers >= 0")
            vals[f] = v
        return JointLimits(**vals, accel_time=float(d.get("accel_time", ACCEL_TIME)),
                           jerk_time=float(d.get("jerk_time", JERK_TIME)))

    def scaled(self, velocity: float = 1.0, accel: float = 1.0, jerk: float = 1.0) -> "JointLimits":
        """A copy with the velocity, acceleration and jerk limits multiplied."""
        return JointLimits(self.cable_speed * velocity, self.cable_accel * accel, self.cable_jerk * jerk,
                           self.base_speed * velocity, self.base_accel * accel, self.base_jerk * jerk,
                           self.yaw_rate * velocity, self.yaw_accel * accel, self.yaw_jerk * jerk,
                           self.accel_time, self.jerk_time)


def default_limits(robot: Robot, accel_time: float = ACCEL_TIME, jerk_time: float = JERK_TIME) -> JointLimits:
    """Velocity limits from the robot file; acceleration = velocity / ``accel_time``, jerk =
    acceleration / ``jerk_time`` (see the module docstring)."""
    if not (accel_time > 0 and jerk_time > 0):
        raise InputError("limits", "accel_time" if not accel_time > 0 else "jerk_time", "must be > 0 s")
    cv = np.array([c.speed for c in robot.cables], dtype=float)
    bv = np.array([b.speed if b.mobility != "fixed" else 0.0 for b in robot.bases], dtype=float)
    yv = np.array([b.yaw_rate if b.mobility != "fixed" else 0.0 for b in robot.bases], dtype=float)
    for i, c in enumerate(robot.cables):
        if not c.speed > 0:
            raise InputError(robot.source, f"cables[{i}].speed", "must be > 0 m/s to time a trajectory")
    ca, ba, ya = cv / accel_time, bv / accel_time, yv / accel_time
    return JointLimits(cv, ca, ca / jerk_time, bv, ba, ba / jerk_time, yv, ya, ya / jerk_time,
                       float(accel_time), float(jerk_time))
