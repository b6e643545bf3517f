"""report.json of ``mcdpr run``: format mcdpr-job-report version 1, and its fields (top
level, per task, per task's timing) are the ones docs/formats.md documents, both ways;
``mcdpr run --effort`` is the option ``mcdpr plan`` has (one definition), and it decides
what the exported JointTrajectory's effort holds."""

from __future__ import annotations

import json

import pytest
import yaml

from documented import documented_fields
from planner.cli.main import build_parser, main

JOB = """name = "doc-job"
scenario = "mopick_experiment"

[[stations]]
name = "A"
platform = [1.6, 0.2, 0.5]

[[tasks]]
kind = "pick"
station = "A"
payload = 0.2

[planner]
name = "RRTConnect"
time = 2.0
seed = 1

[timing]
method = "toppra"
"""


@pytest.fixture(scope="module")
def job_file(tmp_path_factory):
    d = tmp_path_factory.mktemp("job")
    (d / "doc_job.toml").write_text(JOB)
    return d / "doc_job.toml"


def _effort(yaml_file) -> list:
    doc = yaml.safe_load(yaml_file.read_text())
    return [p["effort"] for p in doc["points"]]


def test_report_json_fields_are_documented_and_effort_tensions(job_file, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["run", str(job_file), "--out", str(out), "--effort", "tensions"]) == 0
    capsys.readouterr()
    report = json.loads((out / "report.json").read_text())
    assert (report["format"], report["version"]) == ("mcdpr-job-report", 1)
    assert set(report) == documented_fields("Fields of `report.json` (format")
    task = report["tasks"][0]
    assert task["status"] == "done", task["reason"]
    assert set(task) == documented_fields("Each object in `tasks`:")
    assert set(task["timing"]) == documented_fields("`timing` of a task")
    assert report["effort"] == "tensions"
    efforts = _effort(out / "task_01" / "trajectory.yaml")
    assert efforts and all(len(e) == 4 + 3 * 4 and max(e[:4]) > 0 for e in efforts)  # 4 cables, 4 bases
    assert (out / "report.md").read_text().startswith("# Job doc-job")


def test_run_effort_defaults_to_none(job_file, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["run", str(job_file), "--out", str(out)]) == 0
    capsys.readouterr()
    assert json.loads((out / "report.json").read_text())["effort"] == "none"
    assert all(e == [] for e in _effort(out / "task_01" / "trajectory.yaml"))


def test_effort_is_one_option_for_plan_time_and_run():
    sub = next(a for a in build_parser()._actions if a.dest == "command")

    def effort(cmd):
        act = next(a for a in sub.choices[cmd]._actions if a.dest == "effort")
        return act.default, tuple(act.choices), act.help

    assert effort("run") == effort("plan") == effort("time")
    assert effort("run")[:2] == ("none", ("none", "tensions"))


def test_run_keeps_a_report_json_it_did_not_write(job_file, tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (out / "report.json").write_text('{"my": "notes"}')
    assert main(["run", str(job_file), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "is not a job report" in err[0], err
    assert (out / "report.json").read_text() == '{"my": "notes"}' and sorted(out.iterdir()) == [out / "report.json"]
