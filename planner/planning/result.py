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
from dataclasses import dataclass, field

from planner.planning.extras import PlannerExtras, SegmentExtras, extras_of
from planner.planning.failure import Failure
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
    (:class:`~planner.planning.extras.SegmentExtras`: graph states, validity checks, ...)."""

    segment: int
    status: Status
    time: float
    extras: SegmentExtras = field(default_factory=SegmentExtras)


@dataclass(frozen=True)
class PlanResult:
    """``status`` (:class:`Status`), ``reason`` (empty on success), ``path`` (the states
    planned, all of them on success, those planned so far on a failure), ``planning_time``
    [s], ``segments`` (per-segment statistics of segment-by-segment planners, else empty),
    ``extras`` the planner's own typed record (:mod:`planner.planning.extras`: e.g.
    IPOPT's statistics for the transcription; every record keeps the planner's whole
    ``extra`` mapping as ``record``)."""

    status: Status
    path: Path
    reason: str = ""
    planning_time: float = 0.0
    segments: tuple[SegmentStats, ...] = ()
    extras: PlannerExtras | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "status", Status(self.status))
        if self.extras is None:
            object.__setattr__(self, "extras", extras_of(self.path.planner, self.path.extra))
        elif not isinstance(self.extras, PlannerExtras):
            raise TypeError(f"extras must be a PlannerExtras record, got {type(self.extras).__name__}")
        if self.status.has_path and not self.path.states:
            raise ValueError(f"a {self.status.value} result needs a path with states")

    @property
    def ok(self) -> bool:
        """Whether there is a path to every way-point (exact or not optimized)."""
        return self.status.has_path

    @classmethod
    def of(cls, path: Path) -> "PlanResult":
        """The result a :class:`Path` record describes (its status, ``failure``, ``reason``
        and ``extra``: a hybrid path marked ``not_optimized`` keeps its status; a failure of
        kind ``time limit`` is a timeout, or approximate where OMPL stopped near the goal)."""
        extra = dict(path.extra)
        if path.ok:
            status = Status.NOT_OPTIMIZED if extra.get("not_optimized") else Status.EXACT
        else:
            status = failure_status(path)
        segments = tuple(SegmentStats(int(s.get("segment", k)), _segment_status(s), float(s.get("time", 0.0)),
                                      SegmentExtras.of({k2: v for k2, v in s.items()
                                                        if k2 not in ("segment", "status", "time")}))
                         for k, s in enumerate(extra.pop("segments", []) or []))
        return cls(status, path, path.reason, float(path.planning_time), segments, extras_of(path.planner, extra))


def _segment_status(seg: dict) -> Status:
    """Status of one segment's statistics (``status``, ``failure``, ``approximate``)."""
    if seg.get("status") == "exact":
        return Status.EXACT
    if seg.get("failure") == Failure.TIME_LIMIT.value:
        return Status.APPROXIMATE if seg.get("approximate") else Status.TIMEOUT
    return Status.FAILED


def failure_status(path: Path) -> Status:
    """The :class:`Status` of a failed path from the kind of failure its planner reported:
    the time limit (OMPL's approximate solution when the planner stopped near the goal), or
    a failure."""
    if path.failure != Failure.TIME_LIMIT.value:
        return Status.FAILED
    segments = path.extra.get("segments") or []  # the failing segment is the last one
    approximate = path.extra.get("approximate") or bool(segments and segments[-1].get("approximate"))
    return Status.APPROXIMATE if approximate else Status.TIMEOUT
