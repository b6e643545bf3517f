"""The OMPL log and the Planner Arena database of a small benchmark: the log is in the
format OMPL's own converter reads, the database has the tables Planner Arena expects with
one row per run, and every value in it is the stored run record's."""

from __future__ import annotations

import math
import sqlite3

import pytest

from planner.bench import BenchRequest, LocalExecutor, run_benchmark
from planner.bench.database import PLANNER_ARENA_TABLES, build_database
from planner.bench.metrics import FAILURES, ompl_status
from planner.bench.ompl_log import RUN_PROPERTIES, Experiment, fmt_value, log_text


@pytest.fixture(scope="module")
def bench(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench") / "small"
    req = BenchRequest(["planar_2base", "mopick_experiment"], ["RRTConnect", "transcription"], runs=2, times=[0.5],
                       seed=3)
    res = run_benchmark(req, out, LocalExecutor(1), progress=False)
    return req, out, res


def test_database_has_planner_arena_tables_and_one_row_per_run(bench):
    req, out, res = bench
    db = out / "benchmark.db"
    con = sqlite3.connect(str(db))
    tables = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type='table'")}
    assert set(PLANNER_ARENA_TABLES) <= tables
    # transcription cannot plan the point2 platform of planar_2base: those runs are
    # reported as unsupported and are not runs of the database
    assert {r["status"] for r in res.records if r["scenario"] == "planar_2base" and r["planner"] == "transcription"} \
        == {"unsupported"}
    ran = [r for r in res.records if r["status"] != "unsupported"]
    assert len(res.records) == 2 * 2 * 2 and len(ran) == 6
    assert con.execute("SELECT COUNT(*) FROM runs").fetchone()[0] == len(ran)
    assert con.execute("SELECT COUNT(*) FROM experiments").fetchone()[0] == 2
    names = {r[0] for r in con.execute("SELECT name FROM plannerConfigs")}
    assert names == {"geometric_RRTConnect", "transcription"}
    enums = con.execute("SELECT name, value, description FROM enums").fetchall()
    assert ("status", 6, "Exact solution") in enums and ("failure_reason", 0, "none") in enums
    assert len([e for e in enums if e[0] == "failure_reason"]) == len(FAILURES)
    cols = {r[1] for r in con.execute("PRAGMA table_info(runs)")}
    for prop, _ in RUN_PROPERTIES:  # every extra metric is a run column
        assert prop.rsplit(" ", 1)[0].replace(" ", "_") in cols
    # every row is one stored record: match by experiment, planner and seed
    rows = con.execute(
        "SELECT experiments.name, plannerConfigs.name, runs.seed, runs.solved, runs.time, runs.margin_min, "
        "runs.platform_length, runs.validity_checks, runs.correct_solution, runs.status, runs.failure_reason, "
        "runs.planner_solved, runs.trajectory_verified, runs.trajectory_duration "
        "FROM runs JOIN experiments ON runs.experimentid = experiments.id "
        "JOIN plannerConfigs ON runs.plannerid = plannerConfigs.id").fetchall()
    seen = set()
    for exp, planner, seed, solved, t, mu, length, checks, correct, status, failure, psolved, tver, tdur in rows:
        key = (exp.split("_t")[0], planner.replace("geometric_", ""), seed)
        assert key not in seen
        seen.add(key)
        rec = next(r for r in ran if (r["scenario"], r["planner"], r["seed"]) == key)
        assert bool(solved) == rec["solved"] and bool(psolved) == rec["planner_solved"]
        assert tver == (None if rec["trajectory_verified"] is None else int(rec["trajectory_verified"]))
        assert (tdur is None) == (rec["trajectory_duration"] is None)
        assert t == pytest.approx(rec["planning_time"], rel=1e-12)
        assert (mu is None) == (rec["margin_min"] is None)
        if mu is not None:
            assert mu == pytest.approx(rec["margin_min"], rel=1e-12)
            assert length == pytest.approx(rec["platform_length"], rel=1e-12)
        assert checks == rec["validity_checks"]
        assert correct == (None if rec["verified"] is None else int(rec["verified"]))
        assert FAILURES[failure] == rec["failure"]
        assert status == ompl_status(rec["failure"])
        assert (status == 6) == rec["planner_solved"]  # OMPL's status is the planner's
    assert len(seen) == len(ran)
    con.close()


def test_rrtconnect_runs_solved_and_verified(bench):
    _, out, res = bench
    rrt = [r for r in res.records if r["planner"] == "RRTConnect"]
    assert rrt and all(r["solved"] and r["verified"] and r["trajectory_verified"] for r in rrt)
    for r in rrt:
        assert r["margin_min"] >= 0 and r["margin_mean"] >= r["margin_min"]
        assert r["platform_length"] > 0 and r["validity_checks"] > 0


def test_summary_and_figures_written(bench):
    req, out, res = bench
    md = (out / "summary.md").read_text()
    assert "planar_2base | 0.5 | transcription | n/a" in md
    csv = (out / "summary.csv").read_text().splitlines()
    assert csv[0].startswith("scenario,time_budget,planner,runs")
    assert len(csv) == 1 + 2 * 2
    for name in ("time", "length_platform", "length_bases", "margin", "success_vs_budget", "solved_within"):
        assert (out / "figures" / f"{name}.png").stat().st_size > 1000
    env = (out / "environment.json").read_text()
    assert '"ompl"' in env and '"cpu"' in env


def test_missing_values_become_null(tmp_path):
    """Empty fields of the log are NULL in the database; nan and inf too (OMPL's rule)."""
    rec = {"planning_time": 1.5, "solved": False, "verified": None, "failure": "time limit", "seed": 4,
           "n_states": 0, "wall_time": 2.0, "margin_min": math.nan, "bases_length": math.inf}
    exp = Experiment(name="unit test", host="a host", planners={"RRTConnect": [rec], "iterative": []},
                     seed=4, time_limit=1.0, runs=1, version="2.0.1")
    text = log_text(exp)
    assert "Experiment unit_test\n" in text and "Running on a_host\n" in text
    assert "1 planners\n" in text  # a planner without runs is left out
    log = tmp_path / "x.log"
    log.write_text(text)
    db = build_database([log], tmp_path / "x.db")
    con = sqlite3.connect(str(db))
    row = con.execute("SELECT time, solved, correct_solution, margin_min, bases_length, seed, status FROM runs").fetchone()
    assert row == (1.5, 0, None, None, None, 4, 4)


def test_fmt_value():
    assert fmt_value(None) == "" and fmt_value(True) == "1" and fmt_value(3) == "3"
    assert float(fmt_value(0.1 + 0.2)) == 0.1 + 0.2
    with pytest.raises(TypeError):
        fmt_value("a; b")
