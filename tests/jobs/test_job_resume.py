"""Resuming a job (planner/jobs/manifest.py): a real `mcdpr run` subprocess killed while it
plans task 2 leaves a manifest of task 1 only; running again skips task 1 (its files are
not rewritten), continues from the configuration it ended in and plans the rest; a changed
task, a changed scenario and --fresh plan again what they affect, and nothing else."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import tomli_w

from planner.cli.main import main
from planner.scenario.loader import SCENARIOS_DIR

ROOT = Path(__file__).resolve().parents[2]
TASKS = [{"kind": "pick", "station": "A", "payload": 0.2}, {"kind": "place", "station": "B"},
         {"kind": "move", "platform": [1.0, 0.0, 0.5]}]


def _write(d: Path, tasks=TASKS, scenario="scenario.toml") -> Path:
    raw = {"name": "resumed", "scenario": scenario,
           "stations": [{"name": "A", "platform": [1.6, 0.2, 0.5]}, {"name": "B", "platform": [0.4, -0.3, 0.5]}],
           "tasks": tasks, "planner": {"name": "RRTConnect", "time": 5.0, "seed": 3}, "timing": {"method": "toppra"}}
    f = d / "job.toml"
    f.write_text(tomli_w.dumps(raw))
    return f


def _skipped(err: str) -> list[int]:
    return [int(line.split("/")[0].lstrip("[")) for line in err.splitlines() if "done in an earlier run" in line]


def _stamps(out: Path) -> dict[str, int]:
    return {str(p.relative_to(out)): p.stat().st_mtime_ns for p in out.glob("task_*/path.json")}


@pytest.fixture(scope="module")
def killed(tmp_path_factory):
    """A job directory whose run was killed (SIGKILL) while task 2 was being planned."""
    d = tmp_path_factory.mktemp("resume")
    (d / "scenario.toml").write_text((SCENARIOS_DIR / "mopick_experiment.toml").read_text()
                                     .replace('robot = "../robots/', f'robot = "{SCENARIOS_DIR.parent}/robots/'))
    job = _write(d)
    out = d / "out"
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    proc = subprocess.Popen([sys.executable, "-m", "planner", "run", str(job), "--out", str(out)], cwd=d,
                            stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True, env=env)
    seen = []
    try:
        for line in proc.stderr:
            seen.append(line)
            if line.startswith("[2/3]") and line.rstrip().endswith("..."):
                proc.send_signal(signal.SIGKILL)  # mid-task: task 2 has started, not finished
                break
    finally:
        proc.kill()
        proc.wait(timeout=60)
    assert proc.returncode == -signal.SIGKILL, "".join(seen)
    return d, job, out


def test_a_killed_job_resumes_after_its_last_finished_task(killed, capsys):
    d, job, out = killed
    doc = json.loads((out / "manifest.json").read_text())
    assert [e["result"]["status"] for e in doc["tasks"]] == ["done"], "the kill came after task 2 finished"
    assert not (out / "report.json").exists()
    before = _stamps(out)
    assert list(before) == ["task_01/path.json"]
    ended = doc["tasks"][0]["end_bases"]
    assert main(["run", str(job), "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert _skipped(err) == [1], err
    assert _stamps(out)["task_01/path.json"] == before["task_01/path.json"]  # not planned again
    p2 = json.loads((out / "task_02" / "path.json").read_text())
    assert np.allclose(p2["states"][0]["bases"], ended)  # continues from where task 1 ended
    report = json.loads((out / "report.json").read_text())
    assert [t["status"] for t in report["tasks"]] == ["done"] * 3
    assert report["tasks"][1]["payload"] == pytest.approx(0.2)  # and with the load task 1 picked

    # nothing changed: everything skipped, nothing rewritten
    stamps = _stamps(out)
    assert main(["run", str(job), "--out", str(out)]) == 0
    assert _skipped(capsys.readouterr().err) == [1, 2, 3] and _stamps(out) == stamps

    # task 3 changed: tasks 1 and 2 kept, task 3 planned again
    _write(d, TASKS[:2] + [{"kind": "move", "platform": [1.2, 0.1, 0.5]}])
    assert main(["run", str(job), "--out", str(out)]) == 0
    assert _skipped(capsys.readouterr().err) == [1, 2]
    new = _stamps(out)
    assert new["task_01/path.json"] == stamps["task_01/path.json"] and new["task_03/path.json"] != stamps[
        "task_03/path.json"]

    # the scenario changed (a planning setting): every task planned again
    sc = d / "scenario.toml"
    assert "d_min = 0.6\n" in sc.read_text()
    sc.write_text(sc.read_text().replace("d_min = 0.6\n", "d_min = 0.55\n", 1))
    assert main(["run", str(job), "--out", str(out)]) == 0
    assert _skipped(capsys.readouterr().err) == []

    # --fresh plans everything again
    assert main(["run", str(job), "--out", str(out), "--fresh"]) == 0
    assert _skipped(capsys.readouterr().err) == []


def test_a_manifest_someone_else_wrote_is_refused(tmp_path, capsys):
    job = _write(tmp_path, scenario=str(SCENARIOS_DIR / "mopick_experiment.toml"))
    out = tmp_path / "out"
    out.mkdir()
    (out / "manifest.json").write_text('{"mine": 1}')
    assert main(["run", str(job), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "is not a job manifest" in err[0], err
    assert (out / "manifest.json").read_text() == '{"mine": 1}'
