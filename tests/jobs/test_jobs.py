"""Job files: validation errors name file, field and problem; tasks chain (start, payload);
an unreachable task is reported and the others are still planned and exported."""

from __future__ import annotations

import json

import numpy as np
import pytest

from planner.errors import InputError
from planner.jobs.loader import job_from_dict, load_job
from planner.jobs.runner import run_job, task_scenario
from planner.scenario.loader import SCENARIOS_DIR

SCEN = str(SCENARIOS_DIR / "mopick_experiment.toml")


def _job(**over):
    raw = {"name": "t", "scenario": SCEN,
           "stations": [{"name": "A", "platform": [1.6, 0.2, 0.5]}, {"name": "B", "platform": [0.4, -0.3, 0.5]}],
           "tasks": [{"kind": "pick", "station": "A", "payload": 0.2}, {"kind": "place", "station": "B"}],
           "planner": {"name": "RRTConnect", "time": 5.0, "seed": 3}, "timing": {"method": "toppra"}}
    raw.update(over)
    return raw


def test_shipped_job_loads():
    job = load_job("warehouse_shift")
    assert [t.kind for t in job.tasks] == ["pick", "place", "pick", "place", "move"]
    assert job.tasks[0].station == "A" and job.tasks[0].payload == 0.5


@pytest.mark.parametrize("over,field,words", [
    ({"tasks": [{"kind": "fly", "station": "A"}]}, "tasks[0].kind", "fly"),
    ({"tasks": [{"kind": "pick", "station": "A"}]}, "tasks[0].payload", "payload mass"),
    ({"tasks": [{"kind": "place", "station": "A", "payload": 1.0}]}, "tasks[0].payload", "only a pick"),
    ({"tasks": [{"kind": "move", "station": "Z"}]}, "tasks[0].station", "unknown station"),
    ({"tasks": [{"kind": "move"}]}, "tasks[0]", "exactly one of station or platform"),
    ({"tasks": [{"kind": "move", "platform": [1.0, 2.0]}]}, "tasks[0].platform", "need 3 numbers"),
    ({"planner": {"name": "RRTconnect"}}, "planner.name", "did you mean RRTConnect"),
    ({"timing": {"method": "spline"}}, "timing.method", "spline"),
    ({"scenario": "nowhere.toml"}, "scenario", "file not found"),
    ({"tasks": []}, "tasks", ""),
    ({"extra": 1}, "extra", "unknown field"),
])
def test_bad_job_files(over, field, words):
    with pytest.raises(InputError) as err:
        job_from_dict(_job(**over), source="job.toml")
    assert err.value.source == "job.toml" and err.value.field == field
    assert words in err.value.problem


def test_task_scenario_carries_the_load():
    job = job_from_dict(_job(), source="job.toml")
    sc = task_scenario(job.scenario, job.tasks[1], job.scenario.start, 0.2)
    assert sc.payloads() == [0.2]  # the place segment carries what the pick took
    assert len(sc.waypoints) == 1 and sc.waypoints[0].payload == 0.0


def test_unreachable_task_is_reported_and_the_others_exported(tmp_path):
    raw = _job(tasks=[{"kind": "pick", "station": "A", "payload": 0.2},
                      # just below the 1.2 m cable exits: on the floor and in reach, but no
                      # layout has margin there (found by the planner's layout search)
                      {"kind": "move", "platform": [1.0, 2.0, 1.19]},
                      {"kind": "place", "station": "B"}])
    job = job_from_dict(raw, source="job.toml")
    rep = run_job(job, tmp_path, progress=lambda msg: None)
    status = [t.status for t in rep.tasks]
    assert status == ["done", "unplanned", "done"], [(t.status, t.reason) for t in rep.tasks]
    assert "no valid base layout" in rep.tasks[1].reason and "margin" in rep.tasks[1].reason
    for k in (1, 3):
        d = tmp_path / f"task_{k:02d}"
        assert (d / "path.json").exists()
        assert any(f.endswith(".csv") for f in rep.tasks[k - 1].files), rep.tasks[k - 1].files
    # task 3 starts where task 1 ended (task 2 did not move the robot) and carries its load
    p1 = json.loads((tmp_path / "task_01" / "path.json").read_text())
    p3 = json.loads((tmp_path / "task_03" / "path.json").read_text())
    assert np.allclose(p3["states"][0]["bases"], p1["states"][-1]["bases"])
    assert rep.tasks[2].payload == pytest.approx(0.2)
    report = json.loads((tmp_path / "report.json").read_text())
    assert [t["status"] for t in report["tasks"]] == status and not report["ok"]
    assert (tmp_path / "report.md").read_text().count("| task 1: ") == 1
    assert (tmp_path / "report.md").read_text().count("unplanned: ") == 1


def test_task_no_layout_can_serve_is_refused_before_planning(tmp_path):
    raw = _job(tasks=[{"kind": "pick", "station": "A", "payload": 0.2},
                      {"kind": "move", "platform": [1.0, 0.0, 3.0]}])  # above the 1.2 m cable exits
    job = job_from_dict(raw, source="job.toml")
    with pytest.raises(InputError, match=r"tasks\[1\]: task 2: move .* above the highest cable exit"):
        run_job(job, tmp_path / "out", progress=lambda msg: None)
    assert not (tmp_path / "out").exists()


def test_cli_runs_a_job_file_into_its_export_dir(tmp_path, capsys):
    """``mcdpr run JOB`` without --out writes into the job's export.dir (the README's main
    command takes this path)."""
    import tomli_w

    from planner.cli.main import main

    out = tmp_path / "exported"
    f = tmp_path / "job.toml"
    f.write_text(tomli_w.dumps(_job(export={"dir": str(out)})))
    rc = main(["run", str(f)])
    captured = capsys.readouterr()
    text = captured.out
    assert rc == 0, text
    assert "2/2 tasks done" in text
    assert (out / "report.md").exists() and (out / "task_02" / "path.json").exists()
    # progress: one line per task started and finished, through the planner.jobs logger
    assert captured.err.count("[1/2] ") == 2 and captured.err.count("[2/2] ") == 2, captured.err
    rc = main(["--quiet", "run", str(f), "--out", str(tmp_path / "quiet")])
    captured = capsys.readouterr()
    assert rc == 0 and "2/2 tasks done" in captured.out and "[1/2]" not in captured.err, captured.err


def test_default_output_is_the_untracked_runs_directory():
    """The README's main command (`mcdpr run warehouse_shift`) leaves the checkout clean."""
    import subprocess
    from pathlib import Path

    from planner.jobs.runner import output_dir

    job = load_job("warehouse_shift")
    d = output_dir(job)
    assert job.out is None and d == Path("runs") / job.name
    root = Path(__file__).resolve().parents[2]
    r = subprocess.run(["git", "check-ignore", "-q", str(d / "task_01" / "trajectory.csv")], cwd=root)
    assert r.returncode == 0, f"{d} is not ignored by git"
