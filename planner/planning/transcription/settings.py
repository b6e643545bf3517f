"""Resolved settings of the direct transcription planner (thesis 6.4): the scenario's
optional ``[transcription]`` table, its defaults, keyword overrides, and the check that the
robot is one the transcription supports.

Steps are counted as in the thesis: step 1 is the start (fixed), steps 2..N are decided;
way-point k is reached at the 1-based step ``waypoint_steps[k]`` and the last way-point at
step N. Internally (arrays) step e has index e - 1.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from planner.errors import InputError
from planner.scenario.model import Scenario, TranscriptionSettings

#: mobilities whose bases move freely in the plane here (diff-drive bases are treated as
#: holonomic, as the thesis argues in 6.4.2: the smooth splines need no sharp turns)
FREE_MOBILITIES = ("holonomic", "diff-drive")


@dataclass(frozen=True)
class Settings:
    """Everything the transcription needs besides the scenario geometry.

    ``steps`` N; ``waypoint_steps`` (K,) 1-based; ``dt`` [s]; ``k3``, ``k4`` objective
    weights; ``base_speed`` (p,) and ``platform_speed`` [m/s] (norm bounds on the step
    velocities); ``cable_speed`` (m,) [m/s] bounds on the cable length rates;
    ``platform_z`` (lo, hi) [m]; ``profile_time`` [s]; ``margin_min`` the least capacity
    margin at every step; ``tol`` IPOPT's tolerance (also the constraint violation
    tolerance); ``max_iter`` IPOPT's iteration limit."""

    steps: int
    waypoint_steps: tuple[int, ...]
    dt: float
    k3: float
    k4: float
    base_speed: tuple[float, ...]
    platform_speed: float
    cable_speed: tuple[float, ...]
    platform_z: tuple[float, float]
    profile_time: float
    margin_min: float
    tol: float = 1e-6
    max_iter: int = 1000

    def segment_of_step(self) -> np.ndarray:
        """(N,) 0-based segment of each step (the start belongs to segment 0; a way-point's
        step ends its segment)."""
        seg = np.zeros(self.steps, dtype=np.int64)
        lo = 1
        for k, s in enumerate(self.waypoint_steps):
            seg[lo:s] = k
            lo = s
        return seg


def check_supported(scenario: Scenario) -> None:
    """Raise :class:`InputError` unless every base carries exactly one cable and the
    platform is a point3 point mass (MoPICK-like robots)."""
    robot = scenario.robot
    src = robot.source if robot.source != "<memory>" else robot.name
    if robot.platform.model.name != "point3":
        raise InputError(src, "platform.model", f"a {robot.platform.model.name} platform is not supported by "
                         "the transcription planner (it needs a point3 point mass)")
    counts = np.bincount(robot.arrays.cable_base, minlength=robot.p)
    if np.any(counts != 1):
        bad = [f"{b.name} ({counts[j]})" for j, b in enumerate(robot.bases) if counts[j] != 1]
        raise InputError(src, "cables", "not supported by the transcription planner: it needs exactly one "
                         f"cable per base; cables per base: {', '.join(bad)}")
    if robot.m < 3:
        raise InputError(src, "cables", f"not supported by the transcription planner: a point3 platform "
                         f"needs at least 3 cables, got {robot.m}")
    if np.any(robot.platform.com != 0):
        raise InputError(src, "platform.com", "not supported by the transcription planner: it needs the point "
                         "mass at the platform origin")
    for j, b in enumerate(robot.bases):
        if b.mobility not in FREE_MOBILITIES + ("fixed",):
            raise InputError(src, f"bases[{j}].mobility", f"{b.mobility!r} bases ({b.name}) are not supported by the "
                             "transcription planner (holonomic, diff-drive or fixed)")
        if b.radius is None:
            raise InputError(src, f"bases[{j}]", f"footprint bases ({b.name}) are not supported by the "
                             "transcription planner (it needs circular bases: radius)")
    start_yaw = scenario.start.bases[:, 2]
    for k, wp in enumerate(scenario.waypoints):
        if wp.bases is not None and not np.allclose(wp.bases[:, 2], start_yaw, atol=1e-9):
            raise InputError(scenario.source, f"waypoints[{k}].bases", "the transcription planner keeps each "
                             "base's start yaw (its state is the base position); pinned yaws must equal them")


def default_waypoint_steps(scenario: Scenario, step_length: float, steps: int | None = None) -> tuple[int, ...]:
    """1-based way-point steps proportional to the platform's straight-line distance
    between way-points: ``steps`` in total (default: one per ``step_length`` metres), at
    least one step per segment."""
    pts = [np.asarray(scenario.start.platform)] + [np.asarray(w.platform) for w in scenario.waypoints]
    d = np.array([np.linalg.norm(b - a) for a, b in zip(pts, pts[1:])])
    K = len(d)
    if steps is None:
        per = np.maximum(1, np.ceil(d / step_length).astype(int))
    else:
        if steps < K + 1:
            raise InputError(scenario.source, "transcription.steps", f"need at least {K + 1} steps, got {steps}")
        per = split_steps(d, steps - 1)
    return tuple(int(v) for v in 1 + np.cumsum(per))


def split_steps(weights: np.ndarray, total: int) -> np.ndarray:
    """(K,) integers >= 1 summing to ``total`` (>= K), proportional to ``weights`` (K,)
    (>= 0; all zero: equal shares) by largest remainders."""
    d = np.asarray(weights, dtype=float)
    K = len(d)
    share = d / d.sum() * total if d.sum() > 0 else np.full(K, total / K)
    per = np.maximum(1, np.floor(share).astype(int))
    while per.sum() < total:  # largest remainders first
        per[int(np.argmax(share - per))] += 1
    while per.sum() > total:
        per[int(np.argmax(np.where(per > 1, per - share, -np.inf)))] -= 1
    return per


def resolve(scenario: Scenario, **options) -> Settings:
    """The settings of ``scenario``: its ``[transcription]`` table (or the defaults),
    overridden by ``options`` (any field of :class:`TranscriptionSettings` plus
    ``margin_min``, ``tol``, ``max_iter``)."""
    check_supported(scenario)
    t = scenario.transcription or TranscriptionSettings()
    fields = {f.name for f in dataclasses.fields(TranscriptionSettings)}
    extra = {"margin_min", "tol", "max_iter"}
    unknown = set(options) - fields - extra
    if unknown:
        raise InputError("plan_transcription", sorted(unknown)[0],
                         f"unknown option (options: {', '.join(sorted(fields | extra))})")
    t = dataclasses.replace(t, **{k: v for k, v in options.items() if k in fields})
    robot = scenario.robot
    src = scenario.source
    for name in ("dt", "step_length"):
        v = getattr(t, name)
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise InputError(src, f"transcription.{name}", f"must be a number > 0, got {v!r}")
    for name in ("k3", "k4"):
        v = getattr(t, name)
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
            raise InputError(src, f"transcription.{name}", f"must be a number >= 0, got {v!r}")
    K = len(scenario.waypoints)
    if t.waypoint_steps is not None:
        ws = tuple(int(s) for s in t.waypoint_steps)
        steps = int(t.steps) if t.steps is not None else ws[-1]
        if len(ws) != K or ws[0] < 2 or any(b <= a for a, b in zip(ws, ws[1:])) or ws[-1] != steps:
            raise InputError(src, "transcription.waypoint_steps", f"need {K} strictly increasing steps from 2 on, "
                             f"the last = steps ({steps}), got {list(ws)}")
    else:
        ws = default_waypoint_steps(scenario, float(t.step_length), t.steps)
        steps = ws[-1]
    if t.base_speed is not None:
        base_speed = tuple(float(t.base_speed) if b.mobility != "fixed" else 0.0 for b in robot.bases)
    else:
        base_speed = tuple(float(b.speed) if b.mobility != "fixed" else 0.0 for b in robot.bases)
    cable_speed = tuple(float(c.speed) for c in robot.cables)
    platform_speed = float(t.platform_speed) if t.platform_speed is not None else min(cable_speed)
    zs = [float(scenario.start.platform[2])] + [float(w.platform[2]) for w in scenario.waypoints]
    z = t.platform_z if t.platform_z is not None else (min(zs), max(zs))
    if not (z[0] <= min(zs) and z[1] >= max(zs)):
        raise InputError(src, "transcription.platform_z", f"the range {list(z)} must contain the start and "
                         f"way-point heights {zs}")
    margin_min = float(options.get("margin_min", scenario.planning.margin_min))
    if not (math.isfinite(margin_min) and margin_min >= 0):
        raise InputError("plan_transcription", "margin_min", f"must be a finite number >= 0, got {margin_min!r}")
    tol, max_iter = options.get("tol", 1e-6), options.get("max_iter", 1000)
    if not (isinstance(tol, (int, float)) and math.isfinite(tol) and 0 < tol <= 1):
        raise InputError("plan_transcription", "tol", f"must be a number in (0, 1], got {tol!r}")
    if not (isinstance(max_iter, int) and not isinstance(max_iter, bool) and 1 <= max_iter <= 2 ** 31 - 1):
        raise InputError("plan_transcription", "max_iter", f"must be an integer from 1 to 2147483647, got {max_iter!r}")
    profile_time = float(t.profile_time) if t.profile_time is not None else (steps - 1) * float(t.dt)
    return Settings(steps=steps, waypoint_steps=ws, dt=float(t.dt), k3=float(t.k3), k4=float(t.k4),
                    base_speed=base_speed, platform_speed=platform_speed, cable_speed=cable_speed,
                    platform_z=(float(z[0]), float(z[1])), profile_time=profile_time, margin_min=margin_min,
                    tol=float(tol), max_iter=int(max_iter))
