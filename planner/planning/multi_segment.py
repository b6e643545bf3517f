"""Plan a whole scenario way-point by way-point.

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
from planner.scenario.model import Scenario


def plan_scenario(scenario: Scenario, planner_name: str = "RRTConnect", time_per_segment: float | None = None,
                  seed: int | None = None, objective: str = "length", **kwargs) -> Path:
    import numpy as np

    if seed is None:
        seed = int(np.random.SeedSequence().entropy % (2 ** 31 - 1)) + 1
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
                        planning_time=time.perf_counter() - t0, status="failed",
                        reason=f"segment {k + 1} of {len(scenario.waypoints)}: {p.reason}", objective=objective,
                        states=concatenate(parts), extra={"segments": seg_stats, "failed_segment": k})
        parts.append(p)
        start = p.states[-1].config
    return Path(robot=scenario.robot.name, scenario=scenario.name, planner=planner_name, seed=seed,
                planning_time=time.perf_counter() - t0, status="exact", objective=objective,
                states=concatenate(parts), extra={"segments": seg_stats})
