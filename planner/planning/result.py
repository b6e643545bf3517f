"""What every planner returns: a :class:`PlanResult` (a typed status, the reason, the path,
per-segment statistics and the planner's own extras).

The :class:`~planner.planning.path.Path` inside is the record ``path.json`` stores (its
``status`` is ``exact`` or ``failed``); the result's :class:`Status` says more:

* ``exact`` - a path to every way-point that the planner's own check accepts;
* ``not_optimized`` - a valid path the optimiser did not improve (the hybrid planner's
  validated seed when IPOPT fails); a path all the same;
* ``approximate`` - the planner stopped near a goal (OMPL's approximate solution): no path;
* ``timeout`` - the time limit ended the run before a path was found;
* ``failed`` - any other failure; ``reason`` says why and what to try.
"""

from __future__ import annotations

import enum
import re
from dataclasses import dataclass, field

from planner.planning.path import Path


class Status(str, enum.Enum):
    EXACT = "exact"
    NOT_OPTIMIZED = "not_optimized"
    APPROXIMATE = "approximate"
    TIMEOUT = "timeout"
    FAILED = "failed"

    @property
    def has_path(self) -> bool:
        """Whether a result with this status carries a valid path to every way-point."""
        return self in (Status.EXACT, Status.NOT_OPTIMIZED)


@dataclass(frozen=True)
class SegmentStats:
    """One segment of a segment-by-segment plan: ``segment`` (0-based way-point index),
    ``status``, ``time`` [s] of planning; ``extras`` what the planner measured on it
    (OMPL: graph states, validity checks, ...)."""

    segment: int
    status: Status
    time: float
    extras: dict = field(default_factory=dict)


@dataclass(frozen=True)
class PlanResult:
    """``status`` (:class:`Status`), ``reason`` (empty on success), ``path`` (the states
    planned, all of them on success, those planned so far on a failure), ``planning_time``
    [s], ``segments`` (per-segment statistics of segment-by-segment planners, else empty),
    ``extras`` the planner's own record (e.g. IPOPT's statistics)."""

    status: Status
    path: Path
    reason: str = ""
    planning_time: float = 0.0
    segments: tuple[SegmentStats, ...] = ()
    extras: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "status", Status(self.status))
        if self.status.has_path and not self.path.states:
            raise ValueError(f"a {self.status.value} result needs a path with states")

    @property
    def ok(self) -> bool:
        """Whether there is a path to every way-point (exact or not optimized)."""
        return self.status.has_path

    @classmethod
    def of(cls, path: Path) -> "PlanResult":
        """The result a :class:`Path` record describes (its status, ``reason`` and
        ``extra``: a hybrid path marked ``not_optimized`` keeps its status; a failure whose
        reason starts with ``time limit`` or says OMPL stopped at an approximate solution is
        classified so)."""
        extra = dict(path.extra)
        if path.ok:
            status = Status.NOT_OPTIMIZED if extra.get("not_optimized") else Status.EXACT
        else:
            status = failure_status(path.reason)
        segments = tuple(SegmentStats(int(s.get("segment", k)),
                                      Status.EXACT if s.get("status") == "exact" else failure_status(
                                          str(s.get("reason", ""))),
                                      float(s.get("time", 0.0)),
                                      {k2: v for k2, v in s.items() if k2 not in ("segment", "status", "time")})
                         for k, s in enumerate(extra.pop("segments", []) or []))
        return cls(status, path, path.reason, float(path.planning_time), segments, extra)


#: what a planner's failure reason says, first match wins (until every planner reports its
#: status itself, the reasons' wording is the contract: "time limit", "found no path in", ...)
REASON_PATTERNS = (
    ("invalid start", re.compile(r"start (configuration )?(is invalid|lies outside)", re.I)),
    ("no valid goal layout", re.compile(r"no valid (base )?layout|no valid goal|goal .*invalid|unreachable", re.I)),
    ("time limit", re.compile(r"time limit|found no path in|timeout|User_Requested_Stop|Maximum_CpuTime|"
                              r"Maximum_WallTime", re.I)),
    ("not converged", re.compile(r"IPOPT|Infeasible_Problem|Restoration_Failed|Maximum_Iterations|"
                                 r"converge|check:", re.I)),
    ("planner error", re.compile(r"\braised\b|Error:", re.I)),
)


def reason_category(reason: str) -> str:
    """The kind of failure a planner's ``reason`` describes: one of the names of
    :data:`REASON_PATTERNS`, or ``other``."""
    for name, pat in REASON_PATTERNS:
        if pat.search(reason or ""):
            return name
    return "other"


def failure_status(reason: str) -> Status:
    """The :class:`Status` of a failure from its ``reason``: OMPL's approximate solution,
    the time limit, or a failure."""
    if re.search(r"approximate solu", reason or "", re.I):
        return Status.APPROXIMATE
    return Status.TIMEOUT if reason_category(reason) == "time limit" else Status.FAILED
