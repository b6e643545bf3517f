"""Per-run measurements of a planned path, computed independently of the planner that made
it: lengths from the states, the capacity margin re-evaluated densely along the path with
the fast evaluator, and a re-check of every state and edge with the project's
:class:`~planner.planning.validity.ValidityChecker` (each segment with its own payload);
what counts as solved (:func:`counts_as_solved`) and the failure categories.

Path states are joined by straight edges in configuration space (the planners' edge
model, :func:`planner.planning.validity.interpolate`), so lengths are polyline lengths.
"""

from __future__ import annotations



from planner.planning.path import Lengths, Path
from planner.planning.path import path_lengths as lengths_of
from planner.scenario.model import Scenario


def path_lengths(scenario: Scenario, path: Path) -> Lengths:
    """:func:`planner.planning.path.path_lengths` with the scenario robot's pose coordinates."""
    return lengths_of(path, scenario.robot.platform.model.pose_coords)


#: failure categories (the ``failure_reason`` enum of the OMPL log; new ones are appended, so
#: older logs keep their values); the full text is kept. ``failed verification``: the path's
#: re-check failed; ``timing failed``: the path could not be timed; ``trajectory failed
#: verification``: the timed trajectory failed the verifier of ``mcdpr verify``.
FAILURES = ("none", "time limit", "invalid start", "no valid goal layout", "not converged",
            "failed verification", "planner error", "other", "unsupported", "timing failed",
            "trajectory failed verification")
#: OMPL PlannerStatus values (ompl::base::PlannerStatus::StatusType) used for the runs
STATUS_EXACT, STATUS_TIMEOUT, STATUS_INVALID_START, STATUS_INVALID_GOAL, STATUS_CRASH, STATUS_UNKNOWN = 6, 4, 1, 2, 7, 0

def failure_category(status: str, failure: str, verified: bool | None, trajectory_verified: bool | None = None,
                     timing_failed: bool = False) -> str:
    """One of :data:`FAILURES` for a run (``status`` exact/failed/error, ``failure`` the kind
    of failure the planner reported (:class:`planner.planning.failure.Failure`), ``verified`` the path re-check's verdict; with timing, ``timing_failed``
    the path could not be timed and ``trajectory_verified`` the verifier's verdict on the
    trajectory). The first failure along planner, re-check, timing, verification is named."""
    if status == "error":
        return "planner error"
    if status == "unsupported":
        return "unsupported"
    if status == "exact":
        if verified is False:
            return "failed verification"
        if timing_failed:
            return "timing failed"
        if trajectory_verified is False:
            return "trajectory failed verification"
        return "none"
    return failure or "other"


def counts_as_solved(record: dict) -> bool:
    """Whether a run record counts as solved (what the benchmark's success rate, the
    database's ``solved`` and the figures count): the planner returned an exact path
    (``planner_solved``), its re-check passed (``verified``) and, when the benchmark times
    the paths (``timing_method`` set), the trajectory was timed and passed the verifier
    (``trajectory_verified``). Records written before ``planner_solved`` existed hold the
    planner's verdict in ``solved``."""
    planner_ok = record.get("planner_solved", record.get("solved"))
    if not planner_ok or record.get("verified") is not True:
        return False
    if record.get("timing_method"):
        return record.get("trajectory_verified") is True
    return True


def ompl_status(category: str) -> int:
    """The OMPL PlannerStatus value standing for a failure category."""
    return {"none": STATUS_EXACT, "time limit": STATUS_TIMEOUT, "invalid start": STATUS_INVALID_START,
            "no valid goal layout": STATUS_INVALID_GOAL, "planner error": STATUS_CRASH,
            "failed verification": STATUS_EXACT, "timing failed": STATUS_EXACT,
            "trajectory failed verification": STATUS_EXACT}.get(category, STATUS_UNKNOWN)


def validity_checks(path: Path) -> tuple[int | None, int | None]:
    """(full validity checks, state checks) the planner reports: OMPL planners per segment
    (``full_checks``: states and edge samples through the checker; ``state_checks``: OMPL's
    state validity calls), the iterative planner in total (``validity_checks``); None where
    the planner does not report them (the transcription planner checks no states)."""
    ex = path.extra or {}
    segs = [s for s in ex.get("segments", []) if isinstance(s, dict)]
    full = [s["full_checks"] for s in segs if "full_checks" in s]
    state = [s["state_checks"] for s in segs if "state_checks" in s]
    n_full = int(sum(full)) if full else (int(ex["validity_checks"]) if "validity_checks" in ex else None)
    n_state = int(sum(state)) if state else None
    return n_full, n_state


def ompl_measurements(path: Path) -> dict:
    """OMPL's standard run measurements of a path, from its segments' ``extra`` (see
    :mod:`planner.planning.ompl_planner`): ``graph_states``, ``graph_motions`` (summed over
    the segments), ``approximate_solution`` (a segment found only an approximate solution),
    ``simplification_time`` [s] (summed), ``raw_platform_length`` [m] (the platform's
    length before simplification), ``best_cost`` (the path's cost under its objective,
    summed) and ``progress`` ([[t, best cost, segment], ...]: t [s] on the run's planning
    clock, i.e. offset by the earlier segments' planning times; anytime planners only).
    A measurement no segment reports is None; scenario-level planners report none."""
    segs = [s for s in (path.extra or {}).get("segments", []) if isinstance(s, dict)]

    def total(key, cast=float):
        vals = [s[key] for s in segs if s.get(key) is not None]
        return cast(sum(vals)) if vals and len(vals) == len(segs) else None

    out = {"graph_states": total("graph_states", int), "graph_motions": total("graph_motions", int),
           "approximate_solution": (any(bool(s["approximate"]) for s in segs if "approximate" in s)
                                    if any("approximate" in s for s in segs) else None),
           "simplification_time": total("simplify_time"),
           "raw_platform_length": total("raw_platform_length") if path.ok else None,
           "best_cost": total(f"cost_{path.objective}") if path.ok else None, "progress": None}
    if any("progress" in s for s in segs):
        prog, offset = [], 0.0
        for s in segs:
            prog += [[offset + float(t), float(c), int(s["segment"])] for t, c in s.get("progress", [])]
            offset += float(s.get("time") or 0.0)
        out["progress"] = prog
    return out
