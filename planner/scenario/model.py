"""Immutable scenario model: a robot in a floor plan with obstacles, a start configuration,
way-points for the platform, and planning defaults (format in ``docs/formats.md``)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from planner.model.config import Configuration
from planner.model.robot import Robot, ValueEquality


@dataclass(frozen=True, eq=False)
class Box(ValueEquality):
    """A box obstacle: ``center`` (3,) world frame, full ``size`` (3,) [lx, ly, lz], ``yaw``."""

    name: str
    center: np.ndarray
    size: np.ndarray
    yaw: float = 0.0

    @property
    def top(self) -> float:
        return float(self.center[2] + 0.5 * self.size[2])

    def footprint(self) -> np.ndarray:
        """(4, 2) corners of the floor projection, counter-clockwise."""
        c, s = np.cos(self.yaw), np.sin(self.yaw)
        hx, hy = 0.5 * self.size[0], 0.5 * self.size[1]
        local = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
        R = np.array([[c, -s], [s, c]])
        return self.center[:2] + local @ R.T


@dataclass(frozen=True, eq=False)
class Cylinder(ValueEquality):
    """A vertical cylinder obstacle standing on the floor: ``center`` (2,), ``radius``,
    ``height``."""

    name: str
    center: np.ndarray
    radius: float
    height: float

    @property
    def top(self) -> float:
        return float(self.height)


Obstacle = Box | Cylinder


@dataclass(frozen=True, eq=False)
class Waypoint(ValueEquality):
    """A platform way-point. ``payload`` [kg] is carried from this way-point on (None: keep
    the previous payload); ``action`` is a free label (``pick``, ``place``); ``bases``
    (p, 3) pins the base layout there (None: free)."""

    platform: np.ndarray
    payload: float | None = None
    action: str | None = None
    bases: np.ndarray | None = None


@dataclass(frozen=True, eq=False)
class PlanningSettings(ValueEquality):
    """Planning defaults: ``margin_min`` (least capacity margin accepted), ``rws_box`` (6,)
    half-widths of the required wrench set around the static weight [N, N m], ``d_min``
    (least distance between base centres [m]), ``clearance`` (extra distance kept from
    obstacles [m]), ``time`` (default planning time per segment [s])."""

    margin_min: float = 0.0
    rws_box: np.ndarray = field(default_factory=lambda: np.zeros(6))
    d_min: float = 0.0
    clearance: float = 0.0
    time: float = 10.0


@dataclass(frozen=True, eq=False)
class TranscriptionSettings(ValueEquality):
    """Settings of the direct transcription planner (thesis 6.4), all optional: ``steps``
    N (states including the start, the thesis' N), ``waypoint_steps`` the 1-based step of
    each way-point (the last is N; the thesis' N1, N2, N), ``step_length`` [m] platform
    path per step used to choose N when it is not given, ``dt`` [s] Euler step, ``k3``,
    ``k4`` the weights of the objective ``-k3 sum mu + k4 sum |base step|^2``,
    ``base_speed`` and ``platform_speed`` [m/s] bounds (default: each base's own speed;
    the smallest cable speed), ``platform_z`` [lo, hi] [m] the platform's height range
    (default: the range of the start and way-point heights), ``profile_time`` [s]
    duration of the clamped-spline motion profile (default (N - 1) dt), ``guess`` the initial
    guess without a seed path (``straight``: the thesis' straight lines; ``routed``: floor
    routes round the obstacles; ``best``, the default: the one the independent check finds
    nearer to valid; :mod:`planner.planning.transcription.route`)."""

    steps: int | None = None
    waypoint_steps: tuple[int, ...] | None = None
    step_length: float = 0.12
    dt: float = 0.75
    k3: float = 0.4
    k4: float = 0.6
    base_speed: float | None = None
    platform_speed: float | None = None
    platform_z: tuple[float, float] | None = None
    profile_time: float | None = None
    guess: str | None = None


@dataclass(frozen=True, eq=False)
class Scenario(ValueEquality):
    """A planning scenario. ``floor`` (2, 2) [[xmin, ymin], [xmax, ymax]] bounds the bases'
    positions (and the platform's x, y); ``transcription`` the optional settings of the direct
    transcription planner."""

    name: str
    robot: Robot
    floor: np.ndarray
    obstacles: tuple[Obstacle, ...]
    start: Configuration
    waypoints: tuple[Waypoint, ...]
    planning: PlanningSettings
    source: str = field(default="<memory>", compare=False)
    #: the optional ``[transcription]`` table (None: the planner's defaults)
    transcription: TranscriptionSettings | None = None
    #: payload [kg] already carried at the start (0 in scenario files; jobs chain tasks)
    initial_payload: float = 0.0

    def payloads(self) -> list[float]:
        """Payload [kg] carried on each segment (segment k leads to way-point k): the start
        carries ``initial_payload``; a way-point's payload applies from it on."""
        out, current = [], float(self.initial_payload)
        for wp in self.waypoints:
            out.append(current)
            if wp.payload is not None:
                current = wp.payload
        return out

    def waypoint_payloads(self) -> list[tuple[float, ...]]:
        """Per way-point k, the payloads [kg] its configuration must hold: the one carried
        into it (segment k's) and, where the way-point sets a different ``payload`` (a pick
        or a place, the last way-point included), the one carried out of it."""
        carried = self.payloads()
        out = []
        for k, wp in enumerate(self.waypoints):
            after = carried[k] if wp.payload is None else float(wp.payload)
            out.append((carried[k],) if after == carried[k] else (carried[k], after))
        return out
