"""Load and validate scenario files (TOML, format in ``docs/formats.md``); errors name the
file, the field and the problem, like robot files."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, Strict, ValidationError, field_validator, model_validator

from planner.errors import InputError
from planner.model.config import Configuration
from planner.model.loader import Finite, Vec2, Vec3, first_error, load_robot, read_toml, shipped_file
from planner.model.robot import frozen_array
from planner.scenario.model import Box, Cylinder, PlanningSettings, Scenario, TranscriptionSettings, Waypoint
from planner.shipped import SCENARIOS_DIR, display_path

Positive = Annotated[Finite, Field(gt=0)]
NonNegative = Annotated[Finite, Field(ge=0)]
#: a strict integer (a TOML float or boolean where a step count belongs is an error)
Step = Annotated[int, Strict(), Field(ge=2)]


class _Spec(BaseModel):
    model_config = ConfigDict(extra="forbid")


class FloorSpec(_Spec):
    bounds: tuple[Vec2, Vec2]

    @model_validator(mode="after")
    def _ordered(self):
        (x0, y0), (x1, y1) = self.bounds
        if not (x1 > x0 and y1 > y0):
            raise ValueError(f"need [[xmin, ymin], [xmax, ymax]] with xmax > xmin and ymax > ymin, got {self.bounds}")
        return self


class ObstacleSpec(_Spec):
    shape: Literal["box", "cylinder"]
    name: str | None = None
    center: list[Finite]
    size: Vec3 | None = None
    yaw: Finite = 0.0
    radius: Positive | None = None
    height: Positive | None = None

    @model_validator(mode="after")
    def _fields_of_shape(self):
        if self.shape == "box":
            if len(self.center) != 3:
                raise ValueError("a box's center is [x, y, z]")
            if self.size is None or min(self.size) <= 0:
                raise ValueError("a box needs size = [lx, ly, lz] with positive lengths")
            if self.radius is not None or self.height is not None:
                raise ValueError("a box has no radius or height (use size)")
        else:
            if len(self.center) != 2:
                raise ValueError("a cylinder's center is [x, y] (it stands on the floor)")
            if self.radius is None or self.height is None:
                raise ValueError("a cylinder needs radius and height")
            if self.size is not None:
                raise ValueError("a cylinder has no size (use radius and height)")
        return self


class StartSpec(_Spec):
    platform: list[Finite]
    bases: list[Vec3]


class WaypointSpec(_Spec):
    platform: list[Finite]
    payload: NonNegative | None = None
    action: str | None = None
    bases: list[Vec3] | None = None


#: the defaults of the [planning] and [transcription] tables, written once, in the model
_PLANNING, _TRANSCRIPTION = PlanningSettings(), TranscriptionSettings()


class PlanningSpec(_Spec):
    # >= 0: a negative floor would accept states where no tensions hold the platform
    margin_min: NonNegative = _PLANNING.margin_min
    rws_box: tuple[NonNegative, NonNegative, NonNegative, NonNegative, NonNegative, NonNegative] = tuple(
        float(v) for v in _PLANNING.rws_box)
    d_min: NonNegative = _PLANNING.d_min
    clearance: NonNegative = _PLANNING.clearance
    time: Positive = _PLANNING.time


class TranscriptionSpec(_Spec):
    steps: Step | None = None
    waypoint_steps: Annotated[list[Step], Field(min_length=1)] | None = None
    step_length: Positive = _TRANSCRIPTION.step_length
    dt: Positive = _TRANSCRIPTION.dt
    k3: NonNegative = _TRANSCRIPTION.k3
    k4: NonNegative = _TRANSCRIPTION.k4
    base_speed: Positive | None = None
    platform_speed: Positive | None = None
    platform_z: tuple[Finite, Finite] | None = None
    profile_time: Positive | None = None
    guess: Literal["straight", "routed", "best"] | None = None

    @field_validator("waypoint_steps")
    @classmethod
    def _increasing(cls, ws):
        if ws is not None and any(b <= a for a, b in zip(ws, ws[1:])):
            raise ValueError(f"must increase strictly, got {ws}")
        return ws

    @field_validator("platform_z")
    @classmethod
    def _ordered_z(cls, z):
        if z is not None and not z[1] >= z[0]:
            raise ValueError(f"expected [lo, hi] with hi >= lo, got {list(z)}")
        return z


class ScenarioSpec(_Spec):
    name: Annotated[str, Field(min_length=1)]
    robot: Annotated[str, Field(min_length=1)]
    floor: FloorSpec
    obstacles: list[ObstacleSpec] = []
    start: StartSpec
    waypoints: Annotated[list[WaypointSpec], Field(min_length=1)]
    planning: PlanningSpec = PlanningSpec()
    transcription: TranscriptionSpec | None = None


def scenario_from_dict(raw: dict, source: str = "<memory>", base_dir: Path | None = None) -> Scenario:
    """Validate a parsed scenario file and build the :class:`Scenario`. ``robot`` is a path
    relative to ``base_dir`` (the scenario file's folder) or a shipped robot name."""
    try:
        spec = ScenarioSpec.model_validate(raw)
    except ValidationError as err:
        fld, msg = first_error(err, raw)
        raise InputError(source, fld, msg) from None
    robot_path = Path(spec.robot)
    if base_dir is not None and not robot_path.is_absolute() and (base_dir / robot_path).exists():
        robot_path = base_dir / robot_path
    elif base_dir is not None and robot_path.suffix and not robot_path.exists():
        raise InputError(source, "robot", f"robot file {spec.robot!r} not found (relative to {base_dir})")
    try:
        robot = load_robot(robot_path)
    except InputError as exc:
        if exc.problem.startswith("file not found"):  # the reference is wrong, not the robot file
            raise InputError(source, "robot", f"{spec.robot!r}: {exc.problem}") from None
        raise

    floor = frozen_array(spec.floor.bounds)
    obstacles = []
    names: set[str] = set()
    for k, o in enumerate(spec.obstacles):
        name = o.name or f"{o.shape}{k + 1}"
        if name in names:
            raise InputError(source, f"obstacles[{k}].name", f"duplicate obstacle name {name!r}")
        names.add(name)
        if o.shape == "box":
            obstacles.append(Box(name, frozen_array(o.center), frozen_array(o.size), float(o.yaw)))
        else:
            obstacles.append(Cylinder(name, frozen_array(o.center), float(o.radius), float(o.height)))

    start = _configuration(robot, spec.start.platform, spec.start.bases, source, "start")
    _inside_floor(floor, start.bases, source, "start.bases")
    waypoints = []
    for k, wp in enumerate(spec.waypoints):
        where = f"waypoints[{k}]"
        bases = None
        if wp.bases is not None:
            cfg = _configuration(robot, wp.platform, wp.bases, source, where)
            _inside_floor(floor, cfg.bases, source, f"{where}.bases")
            bases = cfg.bases
        else:
            cfg = _configuration(robot, wp.platform, start.bases, source, where)
        waypoints.append(Waypoint(cfg.platform, wp.payload, wp.action, bases))
    planning = _planning(spec.planning)
    transcription = _transcription(spec.transcription, len(waypoints), source)
    return Scenario(spec.name, robot, floor, tuple(obstacles), start, tuple(waypoints), planning, source,
                    transcription)


def _planning(p: PlanningSpec) -> PlanningSettings:
    return PlanningSettings(float(p.margin_min), frozen_array(p.rws_box), float(p.d_min), float(p.clearance),
                            float(p.time))


def _transcription(t: TranscriptionSpec | None, n_waypoints: int, source: str) -> TranscriptionSettings | None:
    if t is None:
        return None
    ws = None
    if t.waypoint_steps is not None:
        ws = tuple(int(k) for k in t.waypoint_steps)
        if len(ws) != n_waypoints:
            raise InputError(source, "transcription.waypoint_steps",
                             f"one step per way-point: the scenario has {n_waypoints} way-points, got {len(ws)} steps")
        if t.steps is not None and ws[-1] != t.steps:
            raise InputError(source, "transcription.waypoint_steps",
                             f"the last way-point's step must be the last step (steps = {t.steps}), got {list(ws)}")
    steps = int(t.steps) if t.steps is not None else (ws[-1] if ws is not None else None)
    if steps is not None and steps < n_waypoints + 1:
        raise InputError(source, "transcription.steps",
                         f"need at least {n_waypoints + 1} steps (the start plus one per way-point), got {steps}")
    z = None if t.platform_z is None else (float(t.platform_z[0]), float(t.platform_z[1]))
    return TranscriptionSettings(steps, ws, float(t.step_length), float(t.dt), float(t.k3), float(t.k4),
                                 None if t.base_speed is None else float(t.base_speed),
                                 None if t.platform_speed is None else float(t.platform_speed), z,
                                 None if t.profile_time is None else float(t.profile_time), t.guess)


def _configuration(robot, platform, bases, source: str, where: str) -> Configuration:
    try:
        return Configuration.of(robot, platform, bases, source=source)
    except InputError as exc:
        fld = f"{where}.{exc.field}" if exc.field else where
        raise InputError(source, fld, exc.problem) from None


def _inside_floor(floor: np.ndarray, bases: np.ndarray, source: str, fld: str) -> None:
    for j, (x, y, _) in enumerate(bases):
        if not (floor[0, 0] <= x <= floor[1, 0] and floor[0, 1] <= y <= floor[1, 1]):
            raise InputError(source, f"{fld}[{j}]", f"base at ({x:g}, {y:g}) lies outside the floor bounds {floor.tolist()}")


def load_scenario(path: str | Path) -> Scenario:
    """Load a scenario file. Shipped scenarios can be named without a path: ``mopick_test``."""
    p = shipped_file(path, SCENARIOS_DIR, "scenarios")
    return scenario_from_dict(read_toml(p), source=display_path(p), base_dir=p.parent)


def with_overrides(scenario: Scenario, source: str, planning: dict | None = None,
                   transcription: dict | None = None) -> Scenario:
    """``scenario`` with fields of its ``[planning]`` and ``[transcription]`` tables
    replaced by ``planning`` and ``transcription`` (field name -> value), validated as in a
    scenario file; errors name ``source`` (e.g. ``--set``) and the field."""
    from dataclasses import asdict, replace

    out = scenario
    if planning:
        cur = scenario.planning
        raw = {"margin_min": cur.margin_min, "rws_box": [float(v) for v in cur.rws_box], "d_min": cur.d_min,
               "clearance": cur.clearance, "time": cur.time, **planning}
        try:
            p = PlanningSpec.model_validate(raw)
        except ValidationError as err:
            fld, msg = first_error(err, raw)
            raise InputError(source, f"planning.{fld}", msg) from None
        out = replace(out, planning=_planning(p))
    if transcription:
        cur = {k: (list(v) if isinstance(v, tuple) else v)
               for k, v in asdict(scenario.transcription or TranscriptionSettings()).items() if v is not None}
        raw = {**cur, **transcription}
        try:
            t = TranscriptionSpec.model_validate(raw)
        except ValidationError as err:
            fld, msg = first_error(err, raw)
            raise InputError(source, f"transcription.{fld}", msg) from None
        out = replace(out, transcription=_transcription(t, len(scenario.waypoints), source))
    return out
