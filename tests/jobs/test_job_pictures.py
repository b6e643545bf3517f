"""A job's pictures (planner/jobs/pictures.py): per planned task plan.png, margin.png and a
viewer page, listed in the task's files; report.html links every task's viewer and files
(relative links that resolve) and shows its figures; --no-figures writes none of them."""

from __future__ import annotations

import re
from pathlib import Path

from PIL import Image

from planner.jobs.loader import job_from_dict
from planner.jobs.runner import run_job
from planner.scenario.loader import SCENARIOS_DIR

SCEN = str(SCENARIOS_DIR / "mopick_experiment.toml")
JOB = {"name": "pictures", "scenario": SCEN,
       "stations": [{"name": "A", "platform": [1.6, 0.2, 0.5]}, {"name": "B", "platform": [0.4, -0.3, 0.5]}],
       "tasks": [{"kind": "pick", "station": "A", "payload": 0.2}, {"kind": "place", "station": "B"}],
       "planner": {"name": "RRTConnect", "time": 5.0, "seed": 3}, "timing": {"method": "toppra"}}


def test_tasks_get_figures_and_viewer_and_the_job_a_linked_report(tmp_path):
    rep = run_job(job_from_dict(JOB, source="job.toml"), tmp_path, progress=lambda msg: None)
    assert [t.status for t in rep.tasks] == ["done", "done"]
    for k, t in enumerate(rep.tasks, start=1):
        d = tmp_path / f"task_{k:02d}"
        names = [Path(f).name for f in t.files]
        assert names[0] == "path.json" and names[-3:] == ["plan.png", "margin.png", "viewer.html"], names
        for png in ("plan.png", "margin.png"):
            with Image.open(d / png) as im:
                assert im.size[0] > 400 and im.size[1] > 200
        page = (d / "viewer.html").read_text()
        assert '"time_label":"time [s]"' in page  # the viewer of the exported trajectory, not of the path
    html = (tmp_path / "report.html").read_text()
    links = re.findall(r'href="([^"]+)"', html)
    assert "task_01/viewer.html" in links and "task_02/viewer.html" in links
    assert "task_01/trajectory.csv" in links and "task_02/path.json" in links
    for rel in links:
        assert (tmp_path / rel).exists(), rel  # every link resolves, relative to the report
    assert re.findall(r'<img src="([^"]+)"', html).count("task_01/margin.png") == 1
    assert html.count("<tr class='done'>") == 2


def test_no_figures(tmp_path):
    rep = run_job(job_from_dict({**JOB, "tasks": JOB["tasks"][:1]}, source="job.toml"), tmp_path,
                  progress=lambda msg: None, figures=False)
    assert rep.tasks[0].status == "done"
    assert not (tmp_path / "report.html").exists()
    assert not list(tmp_path.glob("task_01/*.png")) and not (tmp_path / "task_01" / "viewer.html").exists()
