"""The hybrid planner: a sampling-based (or iterative) path as the direct transcription's
initial guess.

``plan_hybrid(scenario, seed, time_limit, seed_planner="RRTConnect")`` plans the scenario
with ``seed_planner`` (any OMPL planner name, or ``iterative``), resamples that path to the
transcription's N steps with the way-points at their steps
(:func:`planner.planning.transcription.initial.initial_from_path`) and solves the
transcription from there. The result is the transcription's path (planner ``hybrid``);
``extra`` keeps the seed path's planner, status, time and length, so both can be compared.
When the seed planner fails, the transcription starts from its default straight-line guess
and ``extra["seed_path"]`` says why.
"""

from __future__ import annotations

import time

from planner.planning.path import Path, path_lengths
from planner.scenario.model import Scenario

PLANNER_NAME = "hybrid"


def _lengths(scenario: Scenario, path: Path) -> dict:
    L = path_lengths(path, scenario.robot.platform.model.pose_coords)
    return {"platform": L.platform, "bases": L.bases}


def plan_hybrid(scenario: Scenario, seed: int | None = None, time_limit: float | None = None,
                seed_planner: str = "RRTConnect", **options) -> Path:
    """See the module docstring; ``time_limit`` [s] applies to the seed planner per segment
    (OMPL) or in total (iterative) and to IPOPT; ``options`` go to the transcription."""
    from planner.planning.multi_segment import plan_scenario
    from planner.planning.transcription.planner import plan_transcription

    if seed_planner in (PLANNER_NAME, "transcription"):
        from planner.errors import InputError

        raise InputError("--seed-planner", "", f"the hybrid planner's seed must be an OMPL planner or 'iterative', "
                         f"not {seed_planner!r}")
    t0 = time.perf_counter()
    first = plan_scenario(scenario, seed_planner, time_limit, seed)
    seed_info = {"planner": first.planner, "status": first.status, "reason": first.reason,
                 "planning_time": first.planning_time, "lengths": _lengths(scenario, first) if first.ok else None}
    out = plan_transcription(scenario, seed=first.seed, time_limit=time_limit, initial=first if first.ok else None,
                             **options)
    out.planner = PLANNER_NAME
    out.planning_time = time.perf_counter() - t0
    out.extra = {**out.extra, "seed_path": seed_info}
    return out
