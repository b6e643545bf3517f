"""Warehouse task jobs: a scenario's floor plan and robot, named stations, orders (move a
part from one station to another, in the order the job chooses) and an ordered list of
tasks (format in ``docs/formats.md``, "Job files"). Immutable records."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.scenario.model import Scenario

#: task kinds: ``pick`` takes ``payload`` [kg] at the target, ``place`` puts the load down
#: there, ``move`` only moves
KINDS = ("pick", "place", "move")


@dataclass(frozen=True)
class Task:
    """One task: drive the platform to ``platform`` (pose coordinates of the robot's
    platform model; from ``station`` when the job names one) and then ``kind`` there."""

    index: int
    kind: str
    platform: np.ndarray
    station: str | None = None
    payload: float = 0.0
    #: the order (0-based, file order) this task serves, None for a written task; a pick of
    #: an order adds its part's mass to the load, its place takes just that part off
    order: int | None = None
    part: str | None = None

    @property
    def label(self) -> str:
        where = self.station or np.array2string(np.asarray(self.platform), precision=3, separator=", ")
        if self.part is not None:
            what = f"pick {self.part} ({self.payload:g} kg) at" if self.kind == "pick" else f"place {self.part} at"
        else:
            what = (f"pick {self.payload:g} kg at" if self.kind == "pick" else
                    ("place at" if self.kind == "place" else "move to"))
        return f"task {self.index + 1}: {what} {where}"


@dataclass(frozen=True)
class Order:
    """Move ``part`` of ``mass`` [kg] from station ``pick`` to station ``place``;
    ``priority`` a weight [s/s] >= 0 on its completion time in the sequencing objective
    (0: only the shift's duration counts); ``deadline`` [s from the shift's start] by which
    its place must be reached (None: none). ``index`` its position in the file."""

    index: int
    part: str
    mass: float
    pick: str
    place: str
    priority: float = 0.0
    deadline: float | None = None


@dataclass(frozen=True)
class SequencingSettings:
    """How the orders are sequenced (:mod:`planner.jobs.sequencing`): ``optimize`` (False:
    the written order); ``max_parts`` carried at once; ``max_payload`` [kg] carried at once
    (None: the heaviest single order; with ``max_parts`` > 1 it is given); both from the
    robot file's platform, lowered by the job file, and by the stations' margins
    (:func:`planner.jobs.shift.check_orders`: every station must have a base layout that
    holds ``max_payload``, else one part at a time; ``margins_checked`` once done);
    ``capacity`` says where they come from; ``budget`` the solver's deterministic time limit; ``refine``
    re-sequences the orders not yet run as the real durations of the legs planned so far
    replace their estimates (:mod:`planner.jobs.refine`) whenever a leg of the rest changes
    by more than ``refine_tolerance`` (relative), each re-solve with ``refine_budget``."""

    optimize: bool = True
    max_parts: int = 1
    max_payload: float | None = None
    budget: float = 5.0
    refine: bool = True
    refine_tolerance: float = 0.25
    refine_budget: float = 0.5
    capacity: str = ""
    margins_checked: bool = False


@dataclass(frozen=True)
class PlannerSettings:
    """``name`` any planner of :func:`planner.planning.multi_segment.planner_names`;
    ``time`` [s] per task (None: the scenario's); ``seed`` base seed (task k uses seed + k);
    ``objective`` for OMPL planners."""

    name: str = "RRTConnect"
    time: float | None = None
    seed: int = 1
    objective: str = "length"
    #: planners tried, in order, after ``name`` fails a task: (name, time [s] or None)
    fallbacks: tuple[tuple[str, float | None], ...] = ()

    def chain(self) -> tuple[tuple[str, float | None], ...]:
        """Every (planner, time) a task tries, the first one first."""
        return ((self.name, self.time), *self.fallbacks)


@dataclass(frozen=True)
class TimingSettings:
    """``method`` ``cubic`` | ``toppra`` | ``ruckig``; ``rate`` [Hz] of the export;
    ``duration`` [s] per task for ``cubic`` (None: from the limits); ``dynamic`` adds the
    wrench-feasibility constraint to toppra."""

    method: str = "toppra"
    rate: float = 100.0
    duration: float | None = None
    dynamic: bool = False


@dataclass(frozen=True)
class Job:
    """A job: ``scenario`` (robot, floor plan, obstacles, start, planning defaults; its own
    way-points are not used), ``tasks`` the written tasks in order (after
    :func:`planner.jobs.shift.plan_shift`: the orders' picks and places in the chosen
    sequence, then the written tasks), ``planner`` and ``timing`` settings,
    and ``out`` the export directory (None: ``runs/<name>``); ``orders`` as written and
    ``stations`` (name to platform pose); ``shift`` the sequencing record
    :class:`planner.jobs.shift.ShiftPlan` (None until the orders are sequenced)."""

    name: str
    scenario: Scenario
    tasks: tuple[Task, ...]
    planner: PlannerSettings
    timing: TimingSettings
    out: str | None = None
    source: str = "<memory>"
    orders: tuple[Order, ...] = ()
    stations: dict | None = None
    sequencing: SequencingSettings = SequencingSettings()
    shift: object | None = None
