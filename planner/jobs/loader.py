"""Load and validate job files (TOML); errors name the file, the field and the problem."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, Strict, ValidationError, field_validator

from planner.errors import InputError
from planner.model.loader import Finite, first_error, load_robot, read_toml, shipped_file
from planner.model.robot import frozen_array
from planner.jobs.model import Job, Order, PlannerSettings, SequencingSettings, Task, TimingSettings
from planner.scenario import load_scenario
from planner.shipped import JOBS_DIR, display_path
from planner.timing.rates import MAX_DURATION, MAX_RATE, MIN_RATE

Positive = Annotated[Finite, Field(gt=0)]
NonNegative = Annotated[Finite, Field(ge=0)]


class _Spec(BaseModel):
    model_config = ConfigDict(extra="forbid")


class StationSpec(_Spec):
    name: Annotated[str, Field(min_length=1)]
    platform: list[Finite]


class TaskSpec(_Spec):
    kind: Literal["pick", "place", "move"]
    station: str | None = None
    platform: list[Finite] | None = None
    payload: NonNegative | None = None


class OrderSpec(_Spec):
    part: Annotated[str, Field(min_length=1)]
    mass: Positive
    pick: Annotated[str, Field(min_length=1)]
    place: Annotated[str, Field(min_length=1)]
    priority: NonNegative = 0.0
    deadline: Positive | None = None


class SequencingSpec(_Spec):
    optimize: Annotated[bool, Strict()] = True
    max_parts: Annotated[int, Strict(), Field(ge=1, le=10)] | None = None
    max_payload: Positive | None = None
    budget: Annotated[Finite, Field(gt=0, le=600)] = 5.0
    refine: Annotated[bool, Strict()] = True
    refine_tolerance: Annotated[Finite, Field(ge=0, le=10)] = 0.25
    refine_budget: Annotated[Finite, Field(gt=0, le=600)] = 0.5


class FallbackSpec(_Spec):
    name: str
    time: Positive | None = None


class PlannerSpec(_Spec):
    name: str = "RRTConnect"
    time: Positive | None = None
    seed: Annotated[int, Strict(), Field(ge=0)] = 1
    objective: Literal["length", "margin", "both"] = "length"
    fallbacks: list[FallbackSpec] = []


class TimingSpec(_Spec):
    method: Literal["cubic", "toppra", "ruckig"] = "toppra"
    rate: Annotated[Finite, Field(ge=MIN_RATE, le=MAX_RATE)] = 100.0
    duration: Annotated[Finite, Field(gt=0, le=MAX_DURATION)] | None = None
    dynamic: Annotated[bool, Strict()] = False


class ExportSpec(_Spec):
    dir: str | None = None


class JobSpec(_Spec):
    # a job's name names its output directory: letters, digits, '.', '_' and '-' only
    name: Annotated[str, Field(min_length=1, max_length=100)]
    scenario: Annotated[str, Field(min_length=1)]
    robot: str | None = None
    stations: list[StationSpec] = []
    tasks: list[TaskSpec] = []
    orders: list[OrderSpec] = []
    sequencing: SequencingSpec = SequencingSpec()
    planner: PlannerSpec = PlannerSpec()
    timing: TimingSpec = TimingSpec()
    export: ExportSpec = ExportSpec()

    @field_validator("name")
    @classmethod
    def _plain_name(cls, v: str) -> str:
        if not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9._-]*", v):
            raise ValueError(f"letters, digits, '.', '_' and '-' only (it names the output directory), got {v!r}")
        return v


def _resolve(ref: str, base_dir: Path | None) -> str:
    p = Path(ref)
    if base_dir is not None and not p.is_absolute() and (base_dir / p).exists():
        return str(base_dir / p)
    return ref


def job_from_dict(raw: dict, source: str = "<memory>", base_dir: Path | None = None) -> Job:
    """Validate a parsed job file. ``scenario`` and ``robot`` are paths relative to
    ``base_dir`` (the job file's folder) or shipped names."""
    try:
        spec = JobSpec.model_validate(raw)
    except ValidationError as err:
        fld, msg = first_error(err, raw)
        raise InputError(source, fld, msg) from None
    from planner.planning.multi_segment import check_planner_name

    if not spec.tasks and not spec.orders:
        raise InputError(source, "tasks", "give at least one task ([[tasks]]) or order ([[orders]])")
    for where, name in [("planner.name", spec.planner.name),
                        *((f"planner.fallbacks[{k}].name", f.name) for k, f in enumerate(spec.planner.fallbacks))]:
        try:
            check_planner_name(name)
        except InputError as exc:
            raise InputError(source, where, exc.problem) from None
    try:
        scenario = load_scenario(_resolve(spec.scenario, base_dir))
    except InputError as exc:
        raise InputError(source, "scenario", f"{spec.scenario!r}: {exc}") from None
    if spec.robot is not None:
        try:
            robot = load_robot(_resolve(spec.robot, base_dir))
        except InputError as exc:
            raise InputError(source, "robot", f"{spec.robot!r}: {exc}") from None
        if (robot.p != scenario.robot.p or robot.platform.model.name != scenario.robot.platform.model.name):
            raise InputError(source, "robot", f"{robot.name} ({robot.p} bases, {robot.platform.model.name} platform) does "
                             f"not fit the scenario's start ({scenario.robot.p} bases, "
                             f"{scenario.robot.platform.model.name} platform)")
        import dataclasses

        scenario = dataclasses.replace(scenario, robot=robot)
    n_pose = len(scenario.robot.platform.model.pose_coords)
    coords = ", ".join(scenario.robot.platform.model.pose_coords)
    stations: dict[str, np.ndarray] = {}
    for k, st in enumerate(spec.stations):
        if st.name in stations:
            raise InputError(source, f"stations[{k}].name", f"duplicate station name {st.name!r}")
        if len(st.platform) != n_pose:
            raise InputError(source, f"stations[{k}].platform", f"need {n_pose} numbers ({coords}), got {len(st.platform)}")
        stations[st.name] = frozen_array(st.platform)
    tasks = []
    for k, t in enumerate(spec.tasks):
        where = f"tasks[{k}]"
        if (t.station is None) == (t.platform is None):
            raise InputError(source, where, "give exactly one of station or platform")
        if t.station is not None:
            if t.station not in stations:
                known = ", ".join(stations) or "none defined"
                raise InputError(source, f"{where}.station", f"unknown station {t.station!r} (stations: {known})")
            target = stations[t.station]
        else:
            if len(t.platform) != n_pose:
                raise InputError(source, f"{where}.platform", f"need {n_pose} numbers ({coords}), got {len(t.platform)}")
            target = frozen_array(t.platform)
        if t.kind == "pick" and t.payload is None:
            raise InputError(source, f"{where}.payload", "a pick needs the payload mass [kg]")
        if t.kind != "pick" and t.payload is not None:
            raise InputError(source, f"{where}.payload", f"only a pick takes a payload (this task is a {t.kind})")
        tasks.append(Task(k, t.kind, target, t.station, float(t.payload or 0.0)))
    orders = []
    parts: dict[str, int] = {}
    for k, o in enumerate(spec.orders):
        where = f"orders[{k}]"
        for fld in ("pick", "place"):
            name = getattr(o, fld)
            if name not in stations:
                known = ", ".join(stations) or "none defined"
                raise InputError(source, f"{where}.{fld}", f"order of {o.part!r}: unknown station {name!r} "
                                 f"(stations: {known})")
        if o.pick == o.place:
            raise InputError(source, f"{where}.place", f"order of {o.part!r}: picked and placed at {o.pick!r}")
        if o.part in parts:
            raise InputError(source, f"{where}.part", f"part {o.part!r} is already moved by orders[{parts[o.part]}]")
        parts[o.part] = k
        orders.append(Order(k, o.part, float(o.mass), o.pick, o.place, float(o.priority),
                            None if o.deadline is None else float(o.deadline)))
    q = spec.sequencing
    max_parts, max_payload, capacity = job_capacity(scenario.robot, q.max_parts, q.max_payload, source)
    if max_payload is not None:
        for o in orders:
            if o.mass > max_payload:
                raise InputError(source, f"orders[{o.index}].mass", f"order of {o.part!r}: {o.mass:g} kg is more "
                                 f"than the {max_payload:g} kg the platform may carry ({capacity})")
    p, tm = spec.planner, spec.timing
    fallbacks = tuple((f.name, None if f.time is None else float(f.time)) for f in p.fallbacks)
    return Job(spec.name, scenario, tuple(tasks),
               PlannerSettings(p.name, None if p.time is None else float(p.time), int(p.seed), p.objective, fallbacks),
               TimingSettings(tm.method, float(tm.rate), None if tm.duration is None else float(tm.duration), bool(tm.dynamic)),
               spec.export.dir, source, tuple(orders), dict(stations),
               SequencingSettings(bool(q.optimize), max_parts, max_payload, float(q.budget),
                                  bool(q.refine), float(q.refine_tolerance), float(q.refine_budget),
                                  capacity=capacity))


def job_capacity(robot, max_parts: int | None, max_payload: float | None, source: str) -> tuple[int, float | None, str]:
    """(parts, total mass [kg] or None: any one part's, where that comes from) the job's
    orders may load on the platform at once: the robot file's ``platform.max_parts`` and
    ``platform.max_payload``, lowered by the job's ``sequencing.max_parts`` and
    ``.max_payload``; a job asking for more than the robot allows is an :class:`InputError`
    naming the job file and the field. (The stations' margins may lower it further:
    :func:`planner.jobs.shift.check_orders`.)"""
    plat = robot.platform
    if max_parts is not None and max_parts > plat.max_parts:
        raise InputError(source, "sequencing.max_parts", f"{max_parts} parts at once: more than the robot "
                         f"{robot.name!r} ({robot.source}) carries, platform.max_parts = {plat.max_parts} (a job may "
                         "only lower it)")
    if max_payload is not None and plat.max_payload is not None and max_payload > plat.max_payload:
        raise InputError(source, "sequencing.max_payload", f"{max_payload:g} kg at once: more than the robot "
                         f"{robot.name!r} ({robot.source}) carries, platform.max_payload = {plat.max_payload:g} kg "
                         "(a job may only lower it)")
    parts = plat.max_parts if max_parts is None else int(max_parts)
    masses = [float(m) for m in (plat.max_payload, max_payload) if m is not None]
    payload = min(masses) if masses else None
    by = []
    if max_parts is not None and max_parts < plat.max_parts:
        by.append("sequencing.max_parts")
    if max_payload is not None and (plat.max_payload is None or max_payload < plat.max_payload):
        by.append("sequencing.max_payload")
    what = f"{parts} part{'s' if parts > 1 else ''}" + ("" if payload is None else f", {payload:g} kg")
    return parts, payload, f"{what}: the robot file's platform" + (f", lowered by {' and '.join(by)}" if by else "")


def load_job(path: str | Path) -> Job:
    """Load a job file; shipped jobs can be named without a path: ``warehouse_shift``."""
    p = shipped_file(path, JOBS_DIR, "jobs")
    return job_from_dict(read_toml(p), source=display_path(p), base_dir=p.parent)
