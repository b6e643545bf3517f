"""A benchmark counts what users get (issue 13, deliverable 7): a run is solved only when
the planner's path passes its re-check and the trajectory timed from it, as ``mcdpr plan
--timing`` times it, passes the verifier; the planner's own verdict is kept beside it, and
the summary lists the timing and verification failures by reason.

Failing trajectories: a real one (RRTConnect, mopick_iterative, seed 8: the path passes
its re-check, the toppra trajectory dips below margin_min), the real verifier's report with
one violation added (the same path then differs only in the verdict), and a timing failure
(the geometric stage raising). The in-memory verification the benchmark uses is checked
against ``mcdpr verify``'s check of the exported file, on a trajectory that passes and on
one that violates the margin."""

from __future__ import annotations

import csv
import io
import sqlite3
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "timing"))
from timing_cases import rrt_path, scenario  # noqa: E402

import planner.timing.parametrize as parametrize  # noqa: E402
import planner.verification.checker as checker  # noqa: E402
from planner.bench import BenchRequest, LocalExecutor, run_benchmark  # noqa: E402
from planner.bench.summary import success  # noqa: E402
from planner.scenario.loader import with_overrides  # noqa: E402
from planner.pipeline import time_and_export, time_and_verify  # noqa: E402
from planner.verification import Violation, verify_file  # noqa: E402

REQUEST = dict(scenarios=["planar_2base"], planners=["RRTConnect"], runs=2, times=[0.5], seed=3)


def _fail_verification(monkeypatch):
    """The real verifier, plus one margin violation at t = 0 in its report."""
    real = checker.verify_trajectory

    def verify_with_violation(scenario, traj, options=None):
        rep = real(scenario, traj, options)
        rep.violations.append(Violation("margin", "capacity margin", 0.0, 0.5, 0.25, 0.1, 1.0))
        return rep

    monkeypatch.setattr(checker, "verify_trajectory", verify_with_violation)


def _db_rows(out: Path) -> list[tuple]:
    con = sqlite3.connect(str(out / "benchmark.db"))
    try:
        return con.execute("SELECT runs.seed, runs.solved, runs.planner_solved, runs.correct_solution, "
                           "runs.trajectory_verified, runs.trajectory_duration, runs.failure_reason FROM runs "
                           "ORDER BY runs.seed").fetchall()
    finally:
        con.close()


def _csv_row(out: Path) -> dict:
    rows = list(csv.DictReader(io.StringIO((out / "summary.csv").read_text())))
    assert len(rows) == 1
    return rows[0]


@pytest.fixture(scope="module")
def verified_bench(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench") / "verified"
    return out, run_benchmark(BenchRequest(**REQUEST), out, LocalExecutor(1), progress=False)


def test_verified_run_counts_solved(verified_bench):
    out, res = verified_bench
    assert len(res.records) == 2
    for r in res.records:
        assert r["planner_solved"] and r["verified"] and r["timing_method"] == "toppra"
        assert r["trajectory_verified"] is True and r["trajectory_violations"] == 0
        assert r["trajectory_duration"] > 0 and r["trajectory_failure"] == "" and r["trajectory_problem"] == ""
        assert r["solved"] is True and success(r) and r["failure"] == "none"
    # the database (Planner Arena's success is `solved`)
    from planner.bench.metrics import FAILURES

    rows = _db_rows(out)
    assert [r[0] for r in rows] == [3, 4]  # one row per seed
    for _seed, solved, planner_solved, correct, traj_ok, duration, failure in rows:
        assert (solved, planner_solved, correct, traj_ok) == (1, 1, 1, 1) and duration > 0
        assert FAILURES[failure] == "none"
    row = _csv_row(out)
    assert (row["successes"], row["planner_solved"], row["trajectory_failures"]) == ("2", "2", "0")
    md = (out / "summary.md").read_text()
    assert "| planar_2base | 0.5 | RRTConnect | 2/2 (100 %) | 2 |" in md
    assert "## Timing and verification failures\n\nNone:" in md
    assert "load average (1 min) " in md and " when they ended" in md  # a busy machine solves fewer in time


def test_run_whose_trajectory_fails_verification_is_unsolved(monkeypatch, tmp_path, verified_bench):
    _fail_verification(monkeypatch)
    out = tmp_path / "failing"
    res = run_benchmark(BenchRequest(**REQUEST), out, LocalExecutor(1), progress=False)
    _, ok = verified_bench
    for r, good in zip(res.records, ok.records):
        # the planner solved the same path and its re-check passed: only the trajectory differs
        assert r["planner_solved"] and r["verified"] and r["platform_length"] == good["platform_length"]
        assert r["trajectory_duration"] == good["trajectory_duration"]
        assert r["trajectory_verified"] is False and r["trajectory_violations"] == 1
        assert r["trajectory_failure"] == "verification: margin"
        assert r["trajectory_problem"].startswith("t = 0.000-0.500 s margin capacity margin: 0.1 (limit 1")
        assert r["solved"] is False and not success(r) and r["failure"] == "trajectory failed verification"
    from planner.bench.metrics import FAILURES

    rows = _db_rows(out)
    assert [r[0] for r in rows] == [3, 4]
    for _seed, solved, planner_solved, correct, traj_ok, duration, failure in rows:
        assert (solved, planner_solved, correct, traj_ok) == (0, 1, 1, 0) and duration > 0
        assert FAILURES[failure] == "trajectory failed verification"
    row = _csv_row(out)
    assert (row["successes"], row["success_rate"], row["planner_solved"]) == ("0", "0", "2")
    assert row["trajectory_failures"] == "2" and row["trajectory_failure_reasons"] == "verification: margin x2"
    md = (out / "summary.md").read_text()
    assert "| planar_2base | 0.5 | RRTConnect | 0/2 (0 %) | 2 |" in md
    assert "trajectory failed verification x2" in md
    assert ("- planar_2base, 0.5 s, RRTConnect: 2 of 2 planner-solved runs: verification: margin x2; "
            "e.g. `t = 0.000-0.500 s margin capacity margin") in md
    assert "0 successful, 2 solved by the planner" in md


def test_run_whose_path_cannot_be_timed_is_unsolved(monkeypatch, tmp_path):
    def cannot_time(*args, **kwargs):
        raise RuntimeError("no smooth piece through state 3")

    monkeypatch.setattr(parametrize, "build_geometric_path", cannot_time)
    out = tmp_path / "untimed"
    res = run_benchmark(BenchRequest(**{**REQUEST, "runs": 1}), out, LocalExecutor(1), progress=False)
    (r,) = res.records
    assert r["planner_solved"] and r["verified"] and r["trajectory_duration"] is None
    assert r["trajectory_verified"] is None and r["solved"] is False and r["failure"] == "timing failed"
    assert r["trajectory_failure"] == "timing failed: RuntimeError: no smooth piece through state 3"
    assert _csv_row(out)["trajectory_failure_reasons"] == \
        "timing failed: RuntimeError: no smooth piece through state 3 x1"


def test_without_timing_the_path_check_decides(monkeypatch, tmp_path):
    """--timing none: nothing is timed (a failing verifier is never asked), the re-checked
    path counts as solved, as before."""
    _fail_verification(monkeypatch)
    res = run_benchmark(BenchRequest(**{**REQUEST, "runs": 1}, timing=None), tmp_path / "none", LocalExecutor(1),
                        progress=False)
    (r,) = res.records
    assert r["timing_method"] is None and r["trajectory_verified"] is None and r["timing_note"] == "not requested"
    assert r["solved"] is True and r["planner_solved"] is True


def test_resume_reruns_records_of_another_timing(tmp_path, verified_bench):
    """Records made with another timing method, or by a version without the trajectory
    verdict, are run again; current ones are kept."""
    import json
    import shutil

    src, _ = verified_bench
    out = tmp_path / "copy"
    shutil.copytree(src / "runs", out / "runs")
    first, second = sorted((out / "runs").glob("*.json"))
    old = json.loads(first.read_text())
    for k in ("planner_solved", "timing_method", "trajectory_verified"):
        old.pop(k)
    first.write_text(json.dumps(old))
    ran = []
    res = run_benchmark(BenchRequest(**REQUEST), out, LocalExecutor(1), progress=False, report=False,
                        on_record=lambda r: ran.append(r["id"]))
    assert ran == [first.stem] and res.skipped == 1
    ran.clear()
    run_benchmark(BenchRequest(**REQUEST, timing="cubic"), out, LocalExecutor(1), progress=False, report=False,
                  on_record=lambda r: ran.append(r["id"]))
    assert sorted(ran) == sorted([first.stem, second.stem])


@pytest.mark.parametrize("margin_min", [None, 4.0])
def test_in_memory_verification_is_the_exported_files(tmp_path, margin_min):
    """The benchmark's verification (no file) finds exactly what ``mcdpr verify`` finds in
    the exported trajectory.json: on the MoPICK test path as planned, and with a margin_min
    the planned path does not keep (the export then needs --force)."""
    sc = scenario()
    if margin_min is not None:
        sc = with_overrides(sc, "test", planning={"margin_min": margin_min})
    path = rrt_path()
    mem = time_and_verify(sc, path, "toppra")
    exp = time_and_export(sc, path, "toppra", tmp_path / "x", force=True)
    disk = verify_file(exp.files["json"], sc)
    assert mem.ok == disk.ok == exp.ok == (margin_min is None)
    assert mem.verification.violations == disk.violations
    assert mem.verification.checked == disk.checked and mem.verification.worst == disk.worst
    if margin_min is not None:
        assert {v.kind for v in disk.violations} >= {"margin"}


RECORDED = Path(__file__).parent / "data" / "mopick_iterative_rrtconnect_s8_84a1a5f.path.json"


def test_recorded_trajectory_failure_is_unsolved_as_mcdpr_plan_timing_refuses_it(tmp_path, monkeypatch):
    """Recorded case: RRTConnect's path for seed 8 on mopick_iterative at 84a1a5f (its edges
    checked with the bases' yaws held) passed the planner's checks, but its toppra
    trajectory dips to margin 0.481 < 0.5 (found by the shipped benchmark). The benchmark,
    given that path, counts the run unsolved; ``mcdpr plan --timing toppra`` refuses to
    export it, with the same first violation; today's planner, same seed, gives a path
    that passes everything."""
    from planner.bench import RunSpec, execute_run
    from planner.planning import multi_segment
    from planner.planning.path import load_path

    sc = scenario("mopick_iterative")
    old = load_path(RECORDED)
    fresh = multi_segment.plan_scenario
    monkeypatch.setattr(multi_segment, "plan_scenario", lambda *a, **k: old)
    rec = execute_run(RunSpec("mopick_iterative", "mopick_iterative", "RRTConnect", 8, 3.0))
    assert rec["planner_solved"] and rec["solved"] is False
    assert rec["trajectory_verified"] is False and rec["trajectory_failure"] == "verification: margin"
    exp = time_and_export(sc, old, "toppra", tmp_path / "plan")
    assert not exp.ok and exp.files == {} and not (tmp_path / "plan").exists()
    assert rec["trajectory_problem"] == exp.verification.lines(1)[0]
    monkeypatch.setattr(multi_segment, "plan_scenario", fresh)
    now = execute_run(RunSpec("mopick_iterative", "mopick_iterative", "RRTConnect", 8, 3.0))
    assert now["planner_solved"] and now["verified"] and now["trajectory_verified"] and now["solved"]
