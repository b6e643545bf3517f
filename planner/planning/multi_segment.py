"""Plan a whole scenario with any planner: the one entry point benchmarks, jobs and the CLI use.

``plan_scenario(scenario, planner_name, ...)`` dispatches on the name: the scenario-level
planners ``iterative`` (:mod:`planner.planning.iterative`), ``transcription``
(:mod:`planner.planning.transcription`) and ``hybrid`` (:mod:`planner.planning.hybrid`)
plan the whole scenario themselves; every OMPL planner name plans it way-point by way-point
as follows.

Segment k starts where segment k-1 ended (its last configuration) and carries
``Scenario.payloads()[k]``; segment k is seeded with the run's seed (OMPL is reseeded per
segment from seed and k, see :func:`planner.planning.ompl_planner.plan`). The result is one
Path of all segments' states (each state tagged with its segment); a failing segment ends
the run with a Path whose status is ``failed``, whose reason names the segment and says
why, and whose states are those planned so far.
"""

from __future__ import annotations

import time

from planner.planning.ompl_planner import plan
from planner.planning.path import Path, concatenate
from planner.planning.problem import PlanningProblem
from planner.planning.waypoint_checks import check_waypoints
from planner.scenario.model import Scenario


#: planners that take the whole scenario (not OMPL's, which go segment by segment)
SCENARIO_PLANNERS = ("iterative", "transcription", "hybrid")


def planner_names() -> tuple[str, ...]:
    from planner.planning.ompl_planner import PLANNERS

    return tuple(PLANNERS) + SCENARIO_PLANNERS


def check_planner_name(name: str) -> None:
    """Raise a clear InputError for an unknown planner name."""
    if name in SCENARIO_PLANNERS:
        return
    from planner.errors import InputError
    from planner.planning.ompl_planner import PLANNERS

    if name not in PLANNERS:
        close = [p for p in planner_names() if p.lower() == str(name).lower()]
        hint = f" (did you mean {close[0]}?)" if close else ""
        raise InputError("--planner", "", f"unknown planner {name!r}{hint}; choose from {', '.join(planner_names())}")


def plan_scenario(scenario: Scenario, planner_name: str = "RRTConnect", time_per_segment: float | None = None,
                  seed: int | None = None, objective: str = "length", **kwargs) -> Path:
    """Plan ``scenario`` with ``planner_name``; ``time_per_segment`` [s] is the OMPL time
    limit per segment (the scenario's by default) and, for the scenario-level planners,
    their time limit (iterative: whole run; transcription: IPOPT; hybrid: both stages).
    ``objective`` applies to OMPL planners (the iterative and transcription planners have
    their own margin-based objectives); ``kwargs`` go to the planner."""
    import numpy as np

    check_planner_name(planner_name)
    check_waypoints(scenario)  # unreachable way-points are refused before any planning
    if seed is None:
        seed = int(np.random.SeedSequence().entropy % (2 ** 31 - 1)) + 1
    if planner_name in SCENARIO_PLANNERS:
        return _plan_whole(scenario, planner_name, time_per_segment, seed, **kwargs)
    t0 = time.perf_counter()
    start = scenario.start
    parts: list[Path] = []
    payloads = scenario.payloads()
    seg_stats = []
    for k in range(len(scenario.waypoints)):
        problem = PlanningProblem.of(scenario, k, start, payload=payloads[k])
        p = plan(problem, planner_name, time_per_segment, seed, objective, **kwargs)
        seg_stats.append({"segment": k, "status": p.status, "time": p.planning_time, **p.extra})
        if not p.ok:
            return Path(robot=scenario.robot.name, scenario=scenario.name, planner=planner_name, seed=seed,
                        planning_time=_planning_time(parts + [p]), status="failed",
                        reason=f"segment {k + 1} of {len(scenario.waypoints)}: {p.reason}", objective=objective,
                        states=concatenate(parts), extra={"segments": seg_stats, "failed_segment": k})
        parts.append(p)
        start = p.states[-1].config
    return Path(robot=scenario.robot.name, scenario=scenario.name, planner=planner_name, seed=seed,
                planning_time=_planning_time(parts), status="exact", objective=objective,
                states=concatenate(parts), extra={"segments": seg_stats, "wall_time": time.perf_counter() - t0})


def _planning_time(parts: list[Path]) -> float:
    """Planning time [s] of the segments: their own clocks, which start after the one-time
    set-up (compiling or loading the kernels; ``setup_time`` in each segment's stats)."""
    return float(sum(p.planning_time for p in parts))


def _plan_whole(scenario: Scenario, name: str, time_limit: float | None, seed: int, **kwargs) -> Path:
    if name == "iterative":
        from planner.planning.iterative import plan_iterative

        return plan_iterative(scenario, seed=seed, time_limit=time_limit, **kwargs)
    if name == "transcription":
        from planner.planning.transcription.planner import plan_transcription

        return plan_transcription(scenario, seed=seed, time_limit=time_limit, **kwargs)
    from planner.planning.hybrid import plan_hybrid

    return plan_hybrid(scenario, seed=seed, time_limit=time_limit, **kwargs)
