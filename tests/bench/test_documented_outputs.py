"""docs/bench.md documents the benchmark's outputs as written: the fields of a run record,
bench.json (its request and invocations), environment.json, the columns of summary.csv and
the columns of benchmark.db's experiments, runs and progress tables, each both ways."""

from __future__ import annotations

import csv
import io
import json
import sqlite3

import pytest

from documented import documented_fields
from planner.bench import BenchRequest, LocalExecutor, run_benchmark


def fields(intro: str) -> set[str]:
    return documented_fields(intro, "bench.md")


@pytest.fixture(scope="module")
def bench(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench") / "doc"
    # RRTstar is an anytime planner: its run has progress rows
    req = BenchRequest(["planar_2base"], ["RRTstar"], runs=1, times=[0.3], save_paths=True)
    res = run_benchmark(req, out, LocalExecutor(1), progress=False)
    assert len(res.records) == 1
    return out


def test_run_record_fields_are_documented(bench):
    (f,) = (bench / "runs").glob("*.json")
    rec = json.loads(f.read_text())
    assert (rec["format"], rec["version"]) == ("mcdpr-bench-run", 1)
    assert set(rec) == fields("`mcdpr-bench-run`, version 1; null where")
    assert rec["progress"] and rec["path_file"] == f"paths/{rec['id']}.path.json"
    assert json.loads((bench / rec["path_file"]).read_text())["format"] == "mcdpr-path"


def test_bench_json_fields_are_documented(bench):
    m = json.loads((bench / "bench.json").read_text())
    assert (m["format"], m["version"]) == ("mcdpr-bench", 1)
    assert set(m) == fields("Fields (format `mcdpr-bench`, version 1)")
    assert set(m["request"]) == fields("`request`:")
    (inv,) = m["invocations"]
    assert set(inv) == fields("Each of `invocations`:")
    env = json.loads((bench / "environment.json").read_text())
    assert set(inv["environment"]) == set(env) - {"format", "version", "load_average_end"}


def test_environment_json_fields_are_documented(bench):
    env = json.loads((bench / "environment.json").read_text())
    assert (env["format"], env["version"]) == ("mcdpr-bench-environment", 1)
    assert set(env) == fields("Fields (format `mcdpr-bench-environment`, version 1)")


def test_summary_csv_columns_are_documented(bench):
    header = next(csv.reader(io.StringIO((bench / "summary.csv").read_text())))
    assert len(header) == len(set(header))
    assert set(header) == fields("One row per scenario, budget and planner, in the request's order")


@pytest.mark.parametrize("table", ["experiments", "runs", "progress"])
def test_database_columns_are_documented(bench, table):
    con = sqlite3.connect(str(bench / "benchmark.db"))
    try:
        cols = {r[1] for r in con.execute(f"PRAGMA table_info({table})")}
        rows = con.execute(f"SELECT COUNT(*) FROM {table}").fetchone()[0]
    finally:
        con.close()
    assert rows > 0
    assert cols == fields(f"Columns of `{table}`")
