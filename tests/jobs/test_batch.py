"""Many jobs at once (planner/jobs/batch.py, `mcdpr run DIR --workers K | --cluster ADDR`):
two jobs in two local worker processes, and on a Dask LocalCluster of two worker processes,
give the same sequences, statuses, durations and path states as each run alone, and one
summary lists both shifts; --workers and --cluster together are refused."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import tomli_w

from documented import documented_fields
from planner.cli.main import main
from planner.scenario.loader import SCENARIOS_DIR

SCEN = str(SCENARIOS_DIR / "mopick_experiment.toml")
STATIONS = [{"name": "A", "platform": [1.6, 0.2, 0.5]}, {"name": "B", "platform": [0.4, -0.3, 0.5]},
            {"name": "C", "platform": [1.0, -0.2, 0.5]}]


def _jobs(d: Path) -> Path:
    d.mkdir()
    for name, orders in (("one", [("p1", 0.2, "A", "B")]), ("two", [("q1", 0.1, "C", "A"), ("q2", 0.2, "B", "C")])):
        raw = {"name": name, "scenario": SCEN, "stations": STATIONS,
               "orders": [{"part": p, "mass": m, "pick": a, "place": b} for p, m, a, b in orders],
               "planner": {"name": "RRTConnect", "time": 5.0, "seed": 3}, "timing": {"method": "toppra"}}
        (d / f"{name}.toml").write_text(tomli_w.dumps(raw))
    return d


def _outcome(out: Path) -> dict:
    """What must not depend on where a job ran: per task status, path states, duration."""
    rep = json.loads((out / "report.json").read_text())
    got = {"sequence": rep["shift"]["steps"], "tasks": []}
    for t in rep["tasks"]:
        entry = {"status": t["status"], "planner": t["planner"], "duration": t["duration"]}
        p = out / f"task_{t['index'] + 1:02d}" / "path.json"
        if p.exists():
            entry["states"] = [(s["platform"], s["bases"]) for s in json.loads(p.read_text())["states"]]
        got["tasks"].append(entry)
    return got


@pytest.fixture(scope="module")
def alone(tmp_path_factory):
    """The jobs' directory and each job's outcome when run alone, one after the other."""
    d = tmp_path_factory.mktemp("batch")
    jobs = _jobs(d / "jobs")
    got = {}
    for name in ("one", "two"):
        assert main(["run", str(jobs / f"{name}.toml"), "--out", str(d / "alone" / name), "--no-figures"]) == 0
        got[name] = _outcome(d / "alone" / name)
    return jobs, got


def _same_as_alone(out: Path, alone: dict) -> None:
    for name in ("one", "two"):
        got = _outcome(out / name)
        assert got["sequence"] == alone[name]["sequence"]
        for a, b in zip(got["tasks"], alone[name]["tasks"], strict=True):
            assert (a["status"], a["planner"]) == (b["status"], b["planner"])
            assert np.allclose(a["duration"], b["duration"], rtol=0, atol=1e-9)
            assert len(a.get("states", [])) == len(b.get("states", []))
            for (pa, ba), (pb, bb) in zip(a.get("states", []), b.get("states", [])):
                assert np.array_equal(pa, pb) and np.array_equal(ba, bb)
    summary = json.loads((out / "summary.json").read_text())
    assert (summary["format"], summary["version"]) == ("mcdpr-job-summary", 1)
    assert [r["job"] for r in summary["jobs"]] == ["one", "two"] and all(r["ok"] for r in summary["jobs"])
    assert set(summary["jobs"][0]) == documented_fields("Each object in `jobs` of `summary.json`:")
    md = (out / "summary.md").read_text()
    assert md.count("| one |") == 1 and md.count("| two |") == 1


def test_workers_give_the_results_of_one_by_one(alone, tmp_path, capsys):
    jobs, outcomes = alone
    capsys.readouterr()
    assert main(["run", str(jobs), "--out", str(tmp_path / "batch"), "--workers", "2", "--no-figures"]) == 0
    captured = capsys.readouterr()
    assert "[2/2 jobs]" in captured.err and "summary of 2 shifts" in captured.out
    _same_as_alone(tmp_path / "batch", outcomes)


def test_a_dask_cluster_gives_the_results_of_one_by_one(alone, tmp_path, capsys):
    import distributed

    jobs, outcomes = alone
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  silence_logs=40) as cluster:
        assert main(["run", str(jobs), "--out", str(tmp_path / "dask"), "--cluster", cluster.scheduler_address,
                     "--no-figures"]) == 0
    assert "summary of 2 shifts" in capsys.readouterr().out
    _same_as_alone(tmp_path / "dask", outcomes)


def test_workers_and_cluster_together_are_refused(tmp_path, capsys):
    jobs = _jobs(tmp_path / "jobs")
    assert main(["run", str(jobs), "--workers", "2", "--cluster", "tcp://127.0.0.1:1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not both" in err[0]
