"""One benchmark run, as a worker process executes it: load the scenario (cached per
process), plan with :func:`planner.planning.multi_segment.plan_scenario`, measure the path
(:mod:`planner.bench.metrics`), time and verify its trajectory as ``mcdpr plan --timing``
does (:mod:`planner.bench.timing_hook`, unless the benchmark runs without timing) and return
the record (a plain dict, cheap to send back from another process or machine). The record's
``solved`` is :func:`planner.bench.metrics.counts_as_solved`; ``planner_solved`` keeps the
planner's own verdict.

A run never raises for a planner's failure: an unsolved scenario gives ``status='failed'``
with the planner's reason, a planner that cannot run on the scenario ``'unsupported'``, and
any other exception ``'error'`` with its text.
"""

from __future__ import annotations

import functools
import os
import platform as _platform
import socket
import time

from planner.bench.spec import RunSpec, file_sha256, resolve_scenario_file


@functools.lru_cache(maxsize=32)
def _scenario(ref: str):
    from planner.scenario import load_scenario

    return load_scenario(ref)


_WARM: set[str] = set()


def warm_up(ref: str) -> None:
    """Plan the scenario once with RRTConnect (0.2 s per segment) and discard the result,
    the first time this process sees it: loading the compiled kernels (numba's cache) then
    does not count in the first measured run's planning time."""
    if ref in _WARM:
        return
    _WARM.add(ref)
    from planner.planning.multi_segment import plan_scenario

    try:
        plan_scenario(_scenario(ref), "RRTConnect", 0.2, 1)
    except Exception:  # noqa: BLE001 - a warm-up only; the measured run reports problems
        pass


_THREADS: list[int | None] = [None]


def set_threads(threads: int | None) -> None:
    """Limit numba's threads in this process (worker processes that share the cores)."""
    if threads is None or _THREADS[0] == threads:
        return
    import numba

    numba.set_num_threads(max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS)))
    _THREADS[0] = threads


def resident_mb() -> float | None:
    """This process's resident memory [MB] (Linux ``/proc/self/statm``), else None."""
    try:
        with open("/proc/self/statm") as f:
            pages = int(f.read().split()[1])
        return pages * os.sysconf("SC_PAGE_SIZE") / 2 ** 20
    except (OSError, ValueError, IndexError):
        return None


def _base_record(spec: RunSpec) -> dict:
    return {"id": spec.run_id, "scenario": spec.key, "scenario_ref": spec.scenario,
            "scenario_sha256": spec.scenario_sha256, "planner": spec.planner, "seed": int(spec.seed),
            "time_budget": float(spec.time), "objective": spec.objective,
            "host": socket.gethostname(), "pid": os.getpid(), "python": _platform.python_version(),
            "scenario_name": None, "status": "error", "planner_solved": False, "solved": False, "verified": None,
            "verify_problem": "",
            "planning_time": None, "wall_time": None, "metrics_time": None,
            "platform_length": None, "platform_rotation": None, "bases_length": None,
            "margin_min": None, "margin_mean": None, "margin_min_states": None,
            "n_states": 0, "segments": None, "segments_solved": None,
            "validity_checks": None, "state_checks": None, "timing_method": spec.timing, "trajectory_duration": None,
            "trajectory_verified": None, "trajectory_violations": None, "trajectory_failure": "",
            "trajectory_problem": "", "timing_note": "" if spec.timing else "not requested", "timing_time": None,
            "failure": "planner error", "reason": "", "path_file": None,
            "graph_states": None, "graph_motions": None, "approximate_solution": None, "simplification_time": None,
            "raw_platform_length": None, "best_cost": None, "progress": None, "memory": None}


def execute_run(spec: RunSpec, threads: int | None = None) -> dict:
    """Run ``spec`` and return its record (see :mod:`planner.bench.record`); with
    ``spec.save_path`` the record also holds the path (``path``: path.json's content).
    ``threads`` caps numba's threads in this process."""
    t0 = time.perf_counter()
    set_threads(threads)
    rec = _base_record(spec)
    try:
        _run(spec, rec)
    except Exception as exc:  # noqa: BLE001 - the record says what went wrong
        rec.update(status="error", solved=False, failure="planner error",
                   reason=f"{type(exc).__name__}: {exc}")
    rec["wall_time"] = time.perf_counter() - t0
    return rec


def _run(spec: RunSpec, rec: dict) -> None:
    from planner.bench import metrics
    from planner.planning.path_check import PathChecker
    from planner.bench.timing_hook import timed_trajectory
    from planner.errors import InputError
    from planner.planning.multi_segment import plan_scenario

    if spec.scenario_sha256:
        sha = file_sha256(resolve_scenario_file(spec.scenario))
        if sha != spec.scenario_sha256:
            raise RuntimeError(f"the scenario file {spec.scenario} on this worker ({socket.gethostname()}) differs "
                               f"from the driver's (sha256 {sha[:12]} != {spec.scenario_sha256[:12]})")
    sc = _scenario(spec.scenario)
    warm_up(spec.scenario)
    rec["scenario_name"] = sc.name
    rec["segments"] = len(sc.waypoints)
    rss0 = resident_mb()
    try:
        path = plan_scenario(sc, spec.planner, spec.time, spec.seed, spec.objective)
    except InputError as exc:
        rec.update(status="unsupported", failure="unsupported", reason=str(exc))
        return
    rss1 = resident_mb()
    rec["memory"] = None if rss0 is None or rss1 is None else max(rss1 - rss0, 0.0)
    rec.update(metrics.ompl_measurements(path))
    rec["planning_time"] = float(path.planning_time)
    rec["n_states"] = len(path.states)
    rec["status"] = path.status
    rec["planner_solved"] = bool(path.ok)
    rec["reason"] = path.reason
    full, state = metrics.validity_checks(path)
    rec["validity_checks"], rec["state_checks"] = full, state
    failed_at = (path.extra or {}).get("failed_segment")
    rec["segments_solved"] = len(sc.waypoints) if path.ok else (None if failed_at is None else int(failed_at))
    if path.ok:
        t1 = time.perf_counter()
        checker = PathChecker(sc)
        problem = checker.first_failure(path)
        rec["verified"] = not problem
        rec["verify_problem"] = problem
        lengths = metrics.path_lengths(sc, path)
        rec["platform_length"], rec["platform_rotation"], rec["bases_length"] = (
            lengths.platform, lengths.platform_rotation, lengths.bases)
        mu = checker.dense_margins(path)
        rec["margin_min"], rec["margin_mean"] = float(mu.min()), float(mu.mean())
        rec["margin_min_states"] = float(path.margins.min())
        if spec.timing:
            tr = timed_trajectory(sc, path, spec.timing)
            rec.update(trajectory_duration=tr.duration, trajectory_verified=tr.verified,
                       trajectory_violations=tr.violations, trajectory_failure=tr.failure,
                       trajectory_problem=tr.problem, timing_note=tr.note, timing_time=tr.time)
        rec["metrics_time"] = time.perf_counter() - t1
    rec["solved"] = metrics.counts_as_solved(rec)
    rec["failure"] = metrics.failure_category(path.status, path.failure, rec["verified"], rec["trajectory_verified"],
                                              rec["trajectory_failure"].startswith("timing failed"))
    if spec.save_path:
        rec["path"] = path.to_dict()  # the driver writes it (workers may be other machines)
