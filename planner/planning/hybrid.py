"""The hybrid planner: a sampling-based (or iterative) path as the direct transcription's
initial guess.

``plan_hybrid(scenario, seed, time_limit, seed_planner="RRTConnect")`` plans the scenario
with ``seed_planner`` (any OMPL planner name, or ``iterative``), resamples that path to the
transcription's N steps with the way-points at their steps
(:func:`planner.planning.transcription.initial.initial_from_path`) and solves the
transcription from there. The result is the transcription's path (planner ``hybrid``);
``extra`` keeps the seed path's planner, status, time and length, so both can be compared.
When the seed planner fails, the transcription starts from its default straight-line guess
and ``extra["seed_path"]`` says why. When IPOPT itself fails from the seed path (e.g. it
stops at a point of local infeasibility: a seed far from the transcription's constraints,
such as one that needs the bases faster than their speed limits at its steps,
``extra["seed_path"]["speed_ratio"]`` > 1, can lead there), the transcription is solved once more from the
straight-line guess (with the same IPOPT time limit); ``extra["seed_path"]["retry"]`` then
holds the first attempt's reason, and ``extra["initial"]`` which guess the result comes
from.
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
    from planner.planning.transcription.planner import SUCCESS, plan_transcription

    if seed_planner in (PLANNER_NAME, "transcription"):
        from planner.errors import InputError

        raise InputError("--seed-planner", "", f"the hybrid planner's seed must be an OMPL planner or 'iterative', "
                         f"not {seed_planner!r}")
    t0 = time.perf_counter()
    first = plan_scenario(scenario, seed_planner, time_limit, seed)
    seed_info = {"planner": first.planner, "status": first.status, "reason": first.reason,
                 "planning_time": first.planning_time, "lengths": _lengths(scenario, first) if first.ok else None}
    if first.ok:
        seed_info["speed_ratio"] = seed_speed_ratio(scenario, first, **options)
    out = plan_transcription(scenario, seed=first.seed, time_limit=time_limit, initial=first if first.ok else None,
                             **options)
    if first.ok and out.extra.get("ipopt_status") not in SUCCESS:
        seed_info["retry"] = f"from the {first.planner} path: {out.reason}"
        out = plan_transcription(scenario, seed=first.seed, time_limit=time_limit, **options)
    out.planner = PLANNER_NAME
    out.planning_time = time.perf_counter() - t0
    out.extra = {**out.extra, "seed_path": seed_info}
    return out


def seed_speed_ratio(scenario: Scenario, path: Path, **options) -> float:
    """Largest ratio of a base's or the platform's speed to its limit in ``path``
    resampled to the transcription's steps (``options`` as for the transcription)."""
    import numpy as np

    from planner.planning.transcription.initial import initial_from_path
    from planner.planning.transcription.planner import RUN_KEYWORDS
    from planner.planning.transcription.settings import resolve

    st = resolve(scenario, **{k: v for k, v in options.items() if k not in RUN_KEYWORDS})
    X = initial_from_path(path, st.steps, st.waypoint_steps)
    V = np.diff(X, axis=0) / st.dt
    ratio = float(np.linalg.norm(V[:, :3], axis=1).max() / st.platform_speed)
    for j, vmax in enumerate(st.base_speed):
        if vmax > 0:
            ratio = max(ratio, float(np.linalg.norm(V[:, 3 + 2 * j:5 + 2 * j], axis=1).max() / vmax))
    return ratio
