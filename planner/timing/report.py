"""What a timing method achieved: duration and the largest velocity, acceleration (and
jerk) of the actuators against their limits."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from planner.model.robot import Robot
from planner.timing.joint_space import base_kinematics, cable_kinematics, unpack, wheel_rims
from planner.timing.limits import JointLimits

#: motion below this (m/s, rad/s, ...) counts as none for a joint whose limit is 0
STILL = 1e-9


@dataclass(frozen=True)
class LimitUse:
    """The worst joint of one kind: ``ratio`` value / limit (> 1: over the limit), ``value``,
    ``limit``, ``joint`` name and time ``t`` [s]."""

    ratio: float
    value: float
    limit: float
    joint: str
    t: float

    def to_dict(self) -> dict:
        return {"ratio": self.ratio, "value": self.value, "limit": self.limit, "joint": self.joint, "t": self.t}


@dataclass
class TimingReport:
    """``method``, ``duration`` [s], ``velocity``/``acceleration``/``jerk`` :class:`LimitUse`
    (jerk None where the method does not limit it), ``compute_time`` [s] of the
    parametrization, ``pieces`` (number of rest-to-rest pieces), ``notes``."""

    method: str
    duration: float
    velocity: LimitUse
    acceleration: LimitUse
    jerk: LimitUse | None
    compute_time: float
    pieces: int
    notes: list[str] = field(default_factory=list)

    @property
    def within_limits(self) -> bool:
        uses = [self.velocity, self.acceleration] + ([self.jerk] if self.jerk is not None else [])
        return all(u.ratio <= 1.0 + 1e-6 for u in uses)

    def to_dict(self) -> dict:
        return {"method": self.method, "duration": self.duration, "velocity": self.velocity.to_dict(),
                "acceleration": self.acceleration.to_dict(),
                "jerk": None if self.jerk is None else self.jerk.to_dict(),
                "compute_time": self.compute_time, "pieces": self.pieces, "notes": list(self.notes)}

    def summary(self) -> str:
        def f(name, u, unit=""):
            return f"{name} {u.ratio:.3f} of limit ({u.joint}, {u.value:.4g} / {u.limit:.4g}{unit} at t = {u.t:.2f} s)"
        parts = [f"{self.method}: {self.duration:.2f} s in {self.pieces} pieces", f("velocity", self.velocity),
                 f("acceleration", self.acceleration)]
        if self.jerk is not None:
            parts.append(f("jerk", self.jerk))
        return "; ".join(parts)


def _worst(values: np.ndarray, limits: np.ndarray, names: list[str], t: np.ndarray) -> LimitUse:
    """Worst ratio over (K, J) values against (J,) limits."""
    V = np.abs(values)
    with np.errstate(divide="ignore", invalid="ignore"):
        R = np.where(limits[None, :] > 0, V / limits[None, :], np.where(V > STILL, np.inf, 0.0))
    if R.size == 0:
        return LimitUse(0.0, 0.0, 0.0, "-", 0.0)
    R = np.nan_to_num(R, nan=np.inf)
    k, j = np.unravel_index(int(np.argmax(R)), R.shape)
    return LimitUse(float(R[k, j]), float(V[k, j]), float(limits[j]), names[j], float(t[k]))


def joint_rates(robot: Robot, X, dX, ddX, dddX=None, t=None):
    """Per kind (velocity, acceleration, jerk) the (K, J) actuator values and their names:
    cable rates, base horizontal speed norms, yaw rates and the fastest wheel rim speed of
    each base (:func:`planner.timing.joint_space.wheel_rims`; velocity only: its
    acceleration and jerk entries are 0 against no limit). Cable jerks are the time gradient
    of the cable accelerations on the samples ``t`` (when dddX and t are given)."""
    n = len(robot.platform.model.pose_coords)
    ck = cable_kinematics(robot, X, dX, ddX)
    _, B = unpack(X, n)
    _, dB = unpack(dX, n)
    _, ddB = unpack(ddX, n)
    bk = base_kinematics(robot, B, dB, ddB)
    names = ([f"cable.{c.name}" for c in robot.cables] + [f"base.{b.name}.xy" for b in robot.bases]
             + [f"base.{b.name}.yaw" for b in robot.bases] + [f"base.{b.name}.wheels" for b in robot.bases])
    none = np.zeros_like(bk.speed)
    vel = np.concatenate([ck.rate, bk.speed, bk.yaw_rate, wheel_rims(robot, B, dB)], axis=1)
    acc = np.concatenate([ck.accel, bk.accel, bk.yaw_accel, none], axis=1)
    jerk = None
    if dddX is not None and t is not None and len(t) > 2:
        _, dddB = unpack(dddX, n)
        cj = np.gradient(ck.accel, t, axis=0)
        jerk = np.concatenate([cj, np.hypot(dddB[..., 0], dddB[..., 1]), dddB[..., 2], none], axis=1)
    return names, vel, acc, jerk


def limit_vectors(limits: JointLimits):
    """(velocity, acceleration, jerk) limit vectors in the order of :func:`joint_rates`."""
    free = np.full(len(limits.base_speed), np.inf)  # wheel rims: limited in speed only
    return (np.concatenate([limits.cable_speed, limits.base_speed, limits.yaw_rate, limits.base_speed]),
            np.concatenate([limits.cable_accel, limits.base_accel, limits.yaw_accel, free]),
            np.concatenate([limits.cable_jerk, limits.base_jerk, limits.yaw_jerk, free]))


def limit_use(robot: Robot, limits: JointLimits, state, with_jerk: bool = False):
    """(velocity, acceleration, jerk or None) :class:`LimitUse` of sampled ``state``
    (:class:`planner.timing.trajectory.State`)."""
    names, vel, acc, jerk = joint_rates(robot, state.X, state.dX, state.ddX,
                                        state.dddX if with_jerk else None, state.t)
    lv, la, lj = limit_vectors(limits)
    j = _worst(jerk, lj, names, state.t) if (with_jerk and jerk is not None) else None
    return _worst(vel, lv, names, state.t), _worst(acc, la, names, state.t), j
