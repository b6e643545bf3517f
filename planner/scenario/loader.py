"""Load and validate scenario files (TOML, format in ``docs/formats.md``); errors name the
file, the field and the problem, like robot files."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from planner.errors import InputError
from planner.model.config import Configuration
from planner.model.loader import Finite, Vec2, Vec3, _first_error, load_robot, read_toml
from planner.model.robot import frozen_array
from planner.scenario.model import Box, Cylinder, PlanningSettings, Scenario, Waypoint

SCENARIOS_DIR = Path(__file__).resolve().parents[2] / "environments" / "scenarios"
Positive = Annotated[Finite, Field(gt=0)]
NonNegative = Annotated[Finite, Field(ge=0)]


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


class PlanningSpec(_Spec):
    margin_min: Finite = 0.0
    rws_box: tuple[NonNegative, NonNegative, NonNegative, NonNegative, NonNegative, NonNegative] = (0.0,) * 6
    d_min: NonNegative = 0.0
    clearance: NonNegative = 0.0
    time: Positive = 10.0


class ScenarioSpec(_Spec):
    name: Annotated[str, Field(min_length=1)]
    robot: Annotated[str, Field(min_length=1)]
    floor: FloorSpec
    obstacles: list[ObstacleSpec] = []
    start: StartSpec
    waypoints: Annotated[list[WaypointSpec], Field(min_length=1)]
    planning: PlanningSpec = PlanningSpec()


def scenario_from_dict(raw: dict, source: str = "<memory>", base_dir: Path | None = None) -> Scenario:
    """Validate a parsed scenario file and build the :class:`Scenario`. ``robot`` is a path
    relative to ``base_dir`` (the scenario file's folder) or a shipped robot name."""
    try:
        spec = ScenarioSpec.model_validate(raw)
    except ValidationError as err:
        fld, msg = _first_error(err, raw)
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
    p = spec.planning
    planning = PlanningSettings(float(p.margin_min), frozen_array(p.rws_box), float(p.d_min),
                                float(p.clearance), float(p.time))
    return Scenario(spec.name, robot, floor, tuple(obstacles), start, tuple(waypoints), planning, source)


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
    p = Path(path)
    if not p.exists() and not p.suffix and (SCENARIOS_DIR / f"{p.name}.toml").exists():
        p = SCENARIOS_DIR / f"{p.name}.toml"
    if not p.exists():
        shipped = ", ".join(sorted(f.stem for f in SCENARIOS_DIR.glob("*.toml")))
        raise InputError(str(path), "", f"file not found (shipped scenarios: {shipped or 'none'})")
    return scenario_from_dict(read_toml(p), source=str(p), base_dir=p.parent)
