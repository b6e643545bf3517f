"""A planning problem: one segment of a scenario, from a start configuration to a way-point.

Every planner takes the same record. ``segment`` is the 0-based index of the way-point the
segment leads to (segment k ends at ``scenario.waypoints[k]``); messages call it
"way-point k+1" (1-based, as the scenario file lists them).
"""

from __future__ import annotations

from dataclasses import dataclass

from planner.errors import InputError
from planner.model.config import Configuration
from planner.scenario.model import Scenario, Waypoint


@dataclass(frozen=True, eq=False)
class PlanningProblem:
    """``scenario``; ``segment`` (0-based way-point index); ``start`` configuration;
    ``goal`` way-point (platform pose, optional pinned bases); ``payload`` [kg] carried
    on the segment; ``margin_min`` least capacity margin accepted; ``payload_after`` [kg]
    carried from the way-point on (its own ``payload`` where it picks or places, else the
    segment's). The configuration at the way-point must hold both: the robot stands there
    while the load changes."""

    scenario: Scenario
    segment: int
    start: Configuration
    goal: Waypoint
    payload: float
    margin_min: float
    payload_after: float | None = None

    @property
    def goal_payloads(self) -> tuple[float, ...]:
        """The payloads [kg] the way-point configuration must hold (one or two)."""
        after = self.payload if self.payload_after is None else self.payload_after
        return (self.payload,) if after == self.payload else (self.payload, after)

    @property
    def waypoint_label(self) -> str:
        return f"way-point {self.segment + 1}"

    @staticmethod
    def of(scenario: Scenario, segment: int, start: Configuration | None = None,
           margin_min: float | None = None, payload: float | None = None) -> "PlanningProblem":
        """The problem of segment ``segment`` of ``scenario`` (start default: the scenario's
        start; payload default: ``scenario.payloads()[segment]``)."""
        n = len(scenario.waypoints)
        if not 0 <= segment < n:
            raise InputError(scenario.source, "waypoints", f"segment {segment} out of range (scenario has {n} way-points)")
        goal = scenario.waypoints[segment]
        carried = float(scenario.payloads()[segment] if payload is None else payload)
        return PlanningProblem(
            scenario=scenario, segment=int(segment),
            start=scenario.start if start is None else start,
            goal=goal, payload=carried,
            margin_min=float(scenario.planning.margin_min if margin_min is None else margin_min),
            payload_after=carried if goal.payload is None else float(goal.payload),
        )
