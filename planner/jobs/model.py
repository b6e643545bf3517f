"""Warehouse task jobs: a scenario's floor plan and robot, named stations, and an ordered
list of tasks (format in ``docs/formats.md``, "Job files"). Immutable records."""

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

    @property
    def label(self) -> str:
        where = self.station or np.array2string(np.asarray(self.platform), precision=3, separator=", ")
        what = f"pick {self.payload:g} kg at" if self.kind == "pick" else ("place at" if self.kind == "place" else "move to")
        return f"task {self.index + 1}: {what} {where}"


@dataclass(frozen=True)
class PlannerSettings:
    """``name`` any planner of :func:`planner.planning.multi_segment.planner_names`;
    ``time`` [s] per task (None: the scenario's); ``seed`` base seed (task k uses seed + k);
    ``objective`` for OMPL planners."""

    name: str = "RRTConnect"
    time: float | None = None
    seed: int = 1
    objective: str = "length"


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
    way-points are not used), ``tasks`` in order, ``planner`` and ``timing`` settings, and
    ``out`` the export directory (None: ``runs/<name>``)."""

    name: str
    scenario: Scenario
    tasks: tuple[Task, ...]
    planner: PlannerSettings
    timing: TimingSettings
    out: str | None = None
    source: str = "<memory>"
