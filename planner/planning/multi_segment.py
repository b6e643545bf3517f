"""Plan a whole scenario with any planner: the one entry point benchmarks, jobs and the CLI use.

:func:`plan_scenario` looks the planner up by name in :mod:`planner.planning.registry` (the
shipped OMPL planners go way-point by way-point:
:func:`planner.planning.builtin_planners.solve_segments`; ``iterative``, ``transcription``,
``hybrid`` and the planners users register plan the whole scenario), refuses way-points no
configuration can reach before any planning, and returns the :class:`PlanResult`
(:func:`solve_scenario`) or its path (:func:`plan_scenario`).
"""

from __future__ import annotations

import dataclasses

from planner.planning.builtin_planners import SCENARIO_PLANNERS
from planner.planning.failure import Failure
from planner.planning.path import Path
from planner.planning.registry import PlanRequest, get_planner, planner_names
from planner.planning.result import PlanResult, Status
from planner.planning.waypoint_checks import check_waypoints
from planner.scenario.model import Scenario

__all__ = ["SCENARIO_PLANNERS", "check_planner_name", "plan_scenario", "planner_names", "solve_scenario"]


def check_planner_name(name: str) -> None:
    """Raise a clear InputError (source ``planner``) for an unknown planner name."""
    get_planner(name)


def default_seed() -> int:
    """A fresh random seed (1 to 2**31 - 1) for a run given none."""
    import numpy as np

    return int(np.random.SeedSequence().entropy % (2 ** 31 - 1)) + 1


def solve_scenario(scenario: Scenario, planner_name: str = "RRTConnect", time_limit: float | None = None,
                   seed: int | None = None, objective: str = "length", options: object = None) -> PlanResult:
    """Plan ``scenario`` with the planner called ``planner_name``. ``time_limit`` [s] is the
    OMPL time limit per segment (the scenario's by default) and, for scenario-level
    planners, their time limit (iterative: whole run; transcription: IPOPT; hybrid: both
    stages). ``objective`` applies to OMPL planners. ``options`` are the planner's own
    record, as :meth:`~planner.planning.registry.PlannerEntry.options_for` checked it
    (None: the planner's defaults)."""
    entry = get_planner(planner_name)
    check_waypoints(scenario)  # unreachable way-points are refused before any planning
    seed = default_seed() if seed is None else seed
    result = entry.solve(PlanRequest(scenario, time_limit, seed, objective, {} if options is None else options))
    if not isinstance(result, PlanResult):
        raise TypeError(f"planner {planner_name!r} returned {type(result).__name__}, not a PlanResult")
    return _consistent(result, planner_name, seed)


def _consistent(result: PlanResult, planner_name: str, seed: int) -> PlanResult:
    """The result with its path's record agreeing with it (a user planner need not fill in
    the path's status, reason, planner name and seed)."""
    path = result.path
    if result.ok:
        failure = ""
    elif result.status in (Status.TIMEOUT, Status.APPROXIMATE):
        failure = Failure.TIME_LIMIT.value
    else:
        failure = path.failure if path.failure and path.failure != Failure.TIME_LIMIT.value else Failure.OTHER.value
    want = {"status": "exact" if result.ok else "failed", "reason": "" if result.ok else result.reason,
            "planner": path.planner or planner_name, "seed": seed if path.seed is None else path.seed,
            "failure": failure}
    if any(getattr(path, k) != v for k, v in want.items()):
        path = dataclasses.replace(path, **want)
        result = dataclasses.replace(result, path=path)
    return result


def plan_scenario(scenario: Scenario, planner_name: str = "RRTConnect", time_per_segment: float | None = None,
                  seed: int | None = None, objective: str = "length", **options) -> Path:
    """The path of :func:`solve_scenario`; ``options`` (the planner's own, by name, as
    ``--set`` takes them) are checked into the planner's typed record first."""
    record = None
    if options:
        scenario, record = get_planner(planner_name).options_for(scenario, options)
    return solve_scenario(scenario, planner_name, time_per_segment, seed, objective, record).path
