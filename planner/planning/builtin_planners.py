"""The planners the package ships, as :class:`~planner.planning.registry.PlannerEntry` records:
every OMPL planner of :data:`planner.planning.ompl_planner.PLANNERS` (segment by segment,
way-point to way-point: :func:`solve_segments`), and the scenario-level ``iterative``,
``transcription`` and ``hybrid`` planners."""

from __future__ import annotations

import time
from collections.abc import Mapping

from planner.planning.options import (HybridOptions, TranscriptionOptions, hybrid_options, iterative_options,
                                      transcription_options)
from planner.planning.path import Path, concatenate
from planner.planning.registry import PlannerEntry, PlanRequest
from planner.planning.result import PlanResult

#: planners that take the whole scenario (not OMPL's, which go segment by segment)
SCENARIO_PLANNERS = ("iterative", "transcription", "hybrid")


def solve_segments(request: PlanRequest, planner_name: str) -> PlanResult:
    """Plan the scenario way-point by way-point with the OMPL planner ``planner_name``.

    Segment k starts where segment k-1 ended (its last configuration) and carries
    ``Scenario.payloads()[k]``; segment k is seeded with the run's seed (OMPL is reseeded
    per segment from seed and k, see :func:`planner.planning.ompl_planner.plan`). The path
    holds all segments' states (each state tagged with its segment); a failing segment ends
    the run with a failed result whose reason names the segment and says why, and whose
    path holds the states planned so far."""
    from planner.planning.ompl_planner import plan
    from planner.planning.problem import PlanningProblem

    scenario, seed, objective = request.scenario, request.seed, request.objective
    t0 = time.perf_counter()
    start = scenario.start
    parts: list[Path] = []
    payloads = scenario.payloads()
    seg_stats = []
    for k in range(len(scenario.waypoints)):
        problem = PlanningProblem.of(scenario, k, start, payload=payloads[k])
        p = plan(problem, planner_name, request.time_limit, seed, objective)  # OMPL planners take no options
        seg_stats.append({"segment": k, "status": p.status, "failure": p.failure, "time": p.planning_time, **p.extra})
        if not p.ok:
            return PlanResult.of(Path(
                robot=scenario.robot.name, scenario=scenario.name, planner=planner_name, seed=seed,
                planning_time=_planning_time(parts + [p]), status="failed",
                reason=f"segment {k + 1} of {len(scenario.waypoints)}: {p.reason}", objective=objective,
                states=concatenate(parts), extra={"segments": seg_stats, "failed_segment": k}, failure=p.failure))
        parts.append(p)
        start = p.states[-1].config
    return PlanResult.of(Path(
        robot=scenario.robot.name, scenario=scenario.name, planner=planner_name, seed=seed,
        planning_time=_planning_time(parts), status="exact", objective=objective,
        states=concatenate(parts), extra={"segments": seg_stats, "wall_time": time.perf_counter() - t0}))


def _planning_time(parts: list[Path]) -> float:
    """Planning time [s] of the segments: their own clocks, which start after the one-time
    set-up (compiling or loading the kernels; ``setup_time`` in each segment's stats)."""
    return float(sum(p.planning_time for p in parts))


def _record(options, kind):
    """The planner's typed options record: ``options`` itself, or (from code that calls
    :func:`~planner.planning.multi_segment.plan_scenario` with keywords) the record of a
    mapping, checked as the registry checks options."""
    if options is None or (isinstance(options, Mapping) and not options):
        return kind()
    if isinstance(options, kind):
        return options
    raise TypeError(f"expected {kind.__name__} options, got {type(options).__name__}")


def _iterative(request: PlanRequest) -> PlanResult:
    from planner.planning.iterative import IterativeOptions, plan_iterative

    return PlanResult.of(plan_iterative(request.scenario, seed=request.seed, time_limit=request.time_limit,
                                        options=_record(request.options, IterativeOptions)))


def _transcription(request: PlanRequest) -> PlanResult:
    from planner.planning.transcription.planner import plan_transcription

    return PlanResult.of(plan_transcription(request.scenario, seed=request.seed, time_limit=request.time_limit,
                                            solver=_record(request.options, TranscriptionOptions)))


def _hybrid(request: PlanRequest) -> PlanResult:
    from planner.planning.hybrid import plan_hybrid

    opts = _record(request.options, HybridOptions)
    return PlanResult.of(plan_hybrid(request.scenario, seed=request.seed, time_limit=request.time_limit,
                                     seed_planner=opts.seed_planner or "RRTConnect", solver=opts.transcription))


def _ompl_entry(name: str) -> PlannerEntry:
    return PlannerEntry(name, lambda request: solve_segments(request, name), scenario_level=False,
                        summary=f"OMPL {name}, way-point by way-point")


def names() -> tuple[str, ...]:
    from planner.planning.ompl_planner import PLANNERS

    return tuple(PLANNERS) + SCENARIO_PLANNERS


def entries() -> list[PlannerEntry]:
    from planner.planning.ompl_planner import PLANNERS

    return [_ompl_entry(n) for n in PLANNERS] + [
        PlannerEntry("iterative", _iterative, check_options=iterative_options,
                     summary="the thesis' iterative planner (greedy base steps, smoothing, platform path)"),
        PlannerEntry("transcription", _transcription, check_options=transcription_options,
                     summary="direct transcription with CasADi + IPOPT"),
        PlannerEntry("hybrid", _hybrid, check_options=hybrid_options,
                     summary="an OMPL path as the transcription's initial guess"),
    ]
