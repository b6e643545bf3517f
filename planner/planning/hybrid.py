"""The hybrid planner: a sampling-based (or iterative) path as the direct transcription's
initial guess.

``plan_hybrid(scenario, seed, time_limit, seed_planner="RRTConnect")`` plans the scenario
with ``seed_planner`` (any OMPL planner name, or ``iterative``), fits the transcription's
way-point steps, step time and height range to that path so that it meets the speed limits
at the steps (:mod:`planner.planning.transcription.seed`), resamples it to the N steps and
solves the transcription from there, its auxiliary variables (margin epigraph, separating
planes) set from their exact values at the seed. The result is the transcription's path
(planner ``hybrid``); ``extra["seed_path"]`` keeps the seed path's planner, status, time,
length and speed ratio, so both can be compared.

Time: ``time_limit`` [s] is the seed planner's (per segment for OMPL, in total for
iterative) and bounds the whole run's IPOPT solves: they stop ``time_limit`` after the
hybrid started (seed planning included), so a retry never doubles the budget.

When IPOPT fails from the seed path (e.g. it stops at a point of local infeasibility, or
runs out of time) and its last iterate is not accepted either
(:mod:`planner.planning.transcription.accept`: with ``dt`` raised to meet the speed
limits, the independent check passes; such a path is returned, ``extra["accepted_iterate"]``
says so), the transcription is solved once more without the seed (from its own guess:
the straight lines or the floor routes, :mod:`planner.planning.transcription.route`), if
at least :data:`RETRY_SHARE` of ``time_limit`` is left; ``extra["seed_path"]["retry"]``
then holds the first attempt's reason and ``extra["initial"]`` which guess the result
comes from. When that fails too (or there was no time for it), the result is the seed
path itself, validated again here state by state and edge by edge (the payloads carried
into and out of each way-point included): status ``exact``, planner ``hybrid``, and
``extra["not_optimized"]`` IPOPT's reason; never a failure when the seed path is valid.
When the seed planner fails, the transcription starts from its own guess and
``extra["seed_path"]`` says why.
"""

from __future__ import annotations

import time

from planner.planning.options import TranscriptionOptions
from planner.planning.path import Path, path_lengths
from planner.scenario.model import Scenario

PLANNER_NAME = "hybrid"
#: the retry without the seed runs only if at least this share of ``time_limit`` is left
RETRY_SHARE = 0.25


def _lengths(scenario: Scenario, path: Path) -> dict:
    L = path_lengths(path, scenario.robot.platform.model.pose_coords)
    return {"platform": L.platform, "bases": L.bases}


def validate_seed(scenario: Scenario, path: Path, margin_min: float | None = None) -> str:
    """Why ``path`` is not valid as a seed ("" when it is): the one path re-check
    (:class:`~planner.planning.path_check.PathChecker`: every state with its payloads, both
    at a way-point where the load changes, every edge, each segment ending at its way-point)."""
    from planner.planning.path_check import PathChecker

    if not path.states or max(s.segment for s in path.states) != len(scenario.waypoints) - 1:
        return "the seed path does not reach every way-point"
    return PathChecker(scenario, margin_min).first_failure(path)


def plan_hybrid(scenario: Scenario, seed: int | None = None, time_limit: float | None = None,
                seed_planner: str = "RRTConnect", solver: TranscriptionOptions | None = None, **options) -> Path:
    """See the module docstring; ``solver`` (the transcription's options record, what the
    planner registry passes) and ``options`` (settings overrides, as for
    :func:`~planner.planning.transcription.planner.plan_transcription`) go to the
    transcription."""
    from planner.planning.multi_segment import plan_scenario
    from planner.planning.transcription.planner import plan_transcription

    if seed_planner in (PLANNER_NAME, "transcription"):
        from planner.errors import InputError

        raise InputError("seed_planner", "", f"the hybrid planner's seed must be an OMPL planner or 'iterative', "
                         f"not {seed_planner!r}")
    t0 = time.perf_counter()
    deadline = None if time_limit is None else t0 + float(time_limit)
    first = plan_scenario(scenario, seed_planner, time_limit, seed)
    seed_info = {"planner": first.planner, "status": first.status, "reason": first.reason,
                 "planning_time": first.planning_time, "lengths": _lengths(scenario, first) if first.ok else None}
    if first.ok:
        seed_info["speed_ratio"] = seed_speed_ratio(scenario, first, options)
        invalid = validate_seed(scenario, first, options.get("margin_min"))
        if invalid:
            seed_info["invalid"] = invalid
    usable = first.ok and not seed_info.get("invalid")

    def left() -> float:
        return float("inf") if deadline is None else deadline - time.perf_counter()

    out = None
    if left() > 0 or not usable:
        out = plan_transcription(scenario, seed=first.seed, time_limit=time_limit, deadline=deadline,
                                 initial=first if first.ok else None, solver=solver, **options)
        if first.ok and not out.ok:
            seed_info["retry"] = f"from the {first.planner} path: {out.reason}"
            if time_limit is None or left() >= RETRY_SHARE * float(time_limit):
                out = plan_transcription(scenario, seed=first.seed, time_limit=time_limit, deadline=deadline,
                                         solver=solver, **options)
            else:
                seed_info["retry"] += f" (no retry without the seed: {max(left(), 0.0):.1f} s left)"
    if usable and (out is None or not out.ok):
        why = (f"no time left for IPOPT after the seed planner ({time.perf_counter() - t0:.1f} s of {time_limit} s)"
               if out is None else out.reason.split("; try ")[0])
        why += "; for an optimized path try more time (--time), more steps or a lower --margin-min"
        tx = None if out is None else {k: out.extra.get(k) for k in (
            "ipopt_status", "iterations", "build_time", "solve_time", "initial", "start_violation", "inf_pr0", "seed_fit",
            "clearance_pairs")}
        return Path(robot=first.robot, scenario=first.scenario, planner=PLANNER_NAME, seed=first.seed,
                    planning_time=time.perf_counter() - t0, status="exact", reason="", objective=first.objective,
                    states=first.states, extra={**first.extra, "not_optimized": why, "seed_path": seed_info,
                                                "transcription": tx})
    out.planner = PLANNER_NAME
    out.planning_time = time.perf_counter() - t0
    if not out.ok and not first.ok:
        out.reason = f"{out.reason}; the seed planner {first.planner} failed too ({first.reason}): try another " \
                     f"--seed-planner or more --time"
    out.extra = {**out.extra, "seed_path": seed_info}
    return out


def seed_speed_ratio(scenario: Scenario, path: Path, options: dict | None = None) -> float:
    """Largest ratio of a base's, the platform's or a cable's speed to its limit in
    ``path`` resampled to the transcription's steps as the scenario's settings place them
    (``options``: the transcription's settings overrides), before :func:`fit_to_seed`
    adapts the timing."""
    from planner.planning.transcription.initial import initial_from_path
    from planner.planning.transcription.planner import RUN_KEYWORDS
    from planner.planning.transcription.seed import speed_ratio
    from planner.planning.transcription.settings import resolve

    st = resolve(scenario, **{k: v for k, v in (options or {}).items() if k not in RUN_KEYWORDS})
    return speed_ratio(scenario, st, initial_from_path(path, st.steps, st.waypoint_steps))
