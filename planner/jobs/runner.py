"""Run a job: plan every task in order (each from where the last ended, the payload
changing the required wrench set), time-parametrize, verify and export each planned task,
and write a final report.

Task k is planned as a one-way-point scenario (the job's scenario with the start moved to
where the robot stands and ``initial_payload`` the load it carries) by
:func:`planner.planning.multi_segment.plan_scenario`, seeded with ``seed + k``. A task that
cannot be planned is reported with the planner's reason and skipped: the robot stays where
it was with the load it had, and the next task starts from there. Outputs, per task, in
``OUT/task_<k>/``: ``path.json``, the timing stage's files and the task's pictures
(``plan.png``, ``margin.png``, ``viewer.html``); ``OUT/report.json``, ``OUT/report.md`` and
``OUT/report.html`` at the end (all written atomically; report.json is format
``mcdpr-job-report``, fields in docs/formats.md, "Job reports").
"""

from __future__ import annotations

import dataclasses
import json
import logging
import os
import time
from dataclasses import dataclass, field
from pathlib import Path as FsPath
from typing import Callable

import numpy as np

from planner.atomic import write_text_atomic
from planner.errors import InputError
from planner.formats import JOB_REPORT
from planner.jobs.model import Job, Task
from planner.model.robot import frozen_array
from planner.scenario.model import Scenario, Waypoint

LOG = logging.getLogger("planner.jobs")


@dataclass
class TaskResult:
    """What happened to one task (times in s, ``min_margin`` the least mu along the path)."""

    index: int
    label: str
    status: str  # done | unplanned | timing_failed
    reason: str = ""
    planner: str = ""
    planning_time: float = 0.0
    duration: float | None = None
    min_margin: float | None = None
    payload: float = 0.0
    files: list[str] = field(default_factory=list)
    timing: dict = field(default_factory=dict)


@dataclass
class JobReport:
    job: str
    source: str
    out: str
    tasks: list[TaskResult]
    wall_time: float
    effort: str = "none"

    @property
    def ok(self) -> bool:
        return all(t.status == "done" for t in self.tasks)

    def to_dict(self) -> dict:
        """report.json (format ``mcdpr-job-report``; fields: docs/formats.md, "Job reports")."""
        return {**JOB_REPORT.stamp(), "job": self.job, "source": self.source, "out": self.out, "ok": self.ok,
                "wall_time": self.wall_time, "effort": self.effort, "tasks": [dataclasses.asdict(t) for t in self.tasks]}

    def markdown(self) -> str:
        lines = [f"# Job {self.job}", "", f"From `{self.source}`; {sum(t.status == 'done' for t in self.tasks)} of "
                 f"{len(self.tasks)} tasks done in {self.wall_time:.1f} s.", "",
                 "| task | status | planner | planning [s] | duration [s] | min mu | files |", "|---|---|---|---|---|---|---|"]
        for t in self.tasks:
            dur = "-" if t.duration is None else f"{t.duration:.2f}"
            mu = "-" if t.min_margin is None else f"{t.min_margin:.3f}"
            status = t.status if not t.reason else f"{t.status}: {t.reason}"
            lines.append(f"| {t.label} | {status} | {t.planner} | {t.planning_time:.2f} | {dur} | {mu} | "
                         f"{', '.join(t.files) or '-'} |")
        return "\n".join(lines) + "\n"


def task_scenario(scenario: Scenario, task: Task, start, carried: float) -> Scenario:
    """The one-way-point scenario of ``task`` from configuration ``start`` carrying
    ``carried`` [kg]."""
    payload = task.payload if task.kind == "pick" else (0.0 if task.kind == "place" else None)
    wp = Waypoint(frozen_array(task.platform), payload, task.kind, None)
    return dataclasses.replace(scenario, start=start, waypoints=(wp,), initial_payload=float(carried),
                               transcription=None, name=f"{scenario.name}/{task.index + 1}")


def time_and_export(scenario: Scenario, path, method: str, out_dir: FsPath, rate: float, duration, dynamic: bool,
                    effort: str = "none") -> dict:
    """The timing stage (:func:`planner.timing.time_and_export`: time-parametrize, verify,
    export only what verifies; ``effort`` what the JointTrajectory's effort holds, "none" or
    "tensions"); returns ``{"ok", "reason", "duration", "files", ...}``."""
    from planner.pipeline import time_and_export as run

    rep = run(scenario, path, method, out_dir, rate=rate, duration=duration, dynamic=dynamic, effort=effort)
    files = list(rep.files.values()) if isinstance(rep.files, dict) else list(rep.files)
    return {"ok": bool(rep.ok), "reason": "" if rep.ok else rep.message, "message": rep.message,
            "duration": float(rep.timing.duration), "files": files, "samples": rep.samples,
            "export_time": rep.export_time, "velocity_use": rep.timing.velocity.ratio,
            "acceleration_use": rep.timing.acceleration.ratio}


def check_tasks(job: Job) -> None:
    """Refuse, before any planning, a job with a task whose platform pose no base layout can
    serve (off the floor, outside the cables' reach, inside an obstacle): an
    :class:`InputError` naming the job file, the task and why."""
    from planner.planning.waypoint_checks import check_waypoints

    for task in job.tasks:
        try:
            check_waypoints(task_scenario(job.scenario, task, job.scenario.start, 0.0))
        except InputError as exc:
            problem = exc.problem.replace("way-point 1", "its platform pose", 1)
            raise InputError(job.source, f"tasks[{task.index}]", f"{task.label}: {problem}") from None


#: where a job writes when neither --out nor its export.dir says (untracked: in .gitignore)
DEFAULT_RUNS_DIR = FsPath("runs")


def output_dir(job: Job, out: str | os.PathLike | None = None) -> FsPath:
    """The directory ``job`` writes into: ``out``, else its export.dir, else runs/<name>."""
    return FsPath(out or job.out or DEFAULT_RUNS_DIR / job.name)


def check_output_dir(job: Job, out: str | os.PathLike | None = None) -> None:
    """Refuse (an :class:`InputError`) an output directory whose ``report.json`` is not a job
    report (format ``mcdpr-job-report``, or an older version's with ``job`` and ``tasks``):
    a file someone else wrote there is not replaced."""
    f = output_dir(job, out) / "report.json"
    if not f.exists():
        return
    try:
        doc = json.loads(f.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError):
        doc = None
    legacy = isinstance(doc, dict) and "format" not in doc and {"job", "tasks"} <= set(doc)
    if not (JOB_REPORT.matches(doc) or legacy):
        raise InputError(str(f), "", f"exists and is not a job report: job {job.name!r} would replace it; give "
                         "another --out")


def run_job(job: Job, out: str | os.PathLike | None = None, progress: Callable[[str], None] | None = None,
            effort: str = "none", figures: bool = True) -> JobReport:
    """Run ``job`` (see the module docstring); ``out`` overrides the job's export directory;
    ``progress(line)`` receives one line per task started and finished (default: the
    ``planner.jobs`` logger at INFO, which ``mcdpr`` prints on stderr);
    ``effort`` ("none" or "tensions", as ``mcdpr plan --effort``) is what the exported
    JointTrajectory's effort holds; ``figures`` writes each planned task's plan.png,
    margin.png and viewer.html and the job's report.html (:mod:`planner.jobs.pictures`)."""
    from planner.exporters.ros import EFFORTS
    from planner.planning.multi_segment import plan_scenario

    if effort not in EFFORTS:
        raise ValueError(f"effort must be one of {EFFORTS}, got {effort!r}")
    say = progress or LOG.info
    check_tasks(job)  # before anything is planned or written
    check_output_dir(job, out)
    out_dir = output_dir(job, out)
    out_dir.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    sc = job.scenario
    current, carried = sc.start, 0.0
    results: list[TaskResult] = []
    n = len(job.tasks)
    for task in job.tasks:
        say(f"[{task.index + 1}/{n}] {job.name}: {task.label} ...")
        sub = task_scenario(sc, task, current, carried)
        path = plan_scenario(sub, job.planner.name, job.planner.time, job.planner.seed + task.index, job.planner.objective)
        res = TaskResult(task.index, task.label, "unplanned", planner=path.planner, planning_time=path.planning_time,
                         payload=carried)
        if not path.ok:
            res.reason = path.reason
            say(f"[{task.index + 1}/{n}] {job.name}: {task.label}: NOT PLANNED: {path.reason}")
            results.append(res)
            continue
        tdir = out_dir / f"task_{task.index + 1:02d}"
        tdir.mkdir(parents=True, exist_ok=True)
        path.extra = {**path.extra, "job": job.name, "task": task.index + 1, "action": task.kind}
        path.to_json(tdir / "path.json")
        res.files.append(str(tdir / "path.json"))
        res.min_margin = float(np.min(path.margins))
        try:
            timing = time_and_export(sub, path, job.timing.method, tdir, job.timing.rate, job.timing.duration,
                                     job.timing.dynamic, effort)
        except Exception as exc:  # noqa: BLE001 - a timing failure of one task must not lose the others
            timing = {"ok": False, "reason": f"{type(exc).__name__}: {exc}"}
        res.timing = {k: v for k, v in timing.items() if k != "files"}
        res.duration = timing.get("duration")
        res.files += [str(f) for f in timing.get("files", [])]
        if timing.get("ok", True):
            res.status = "done"
        else:
            res.status = "timing_failed"
            res.reason = str(timing.get("reason", ""))
        if figures:
            from planner.jobs.pictures import task_pictures

            traj = next((str(f) for f in timing.get("files", []) if str(f).endswith(".json")), None)
            try:
                res.files += task_pictures(sub, path, tdir, traj if res.status == "done" else None)
            except Exception as exc:  # noqa: BLE001 - a figure that fails must not lose the job's results
                LOG.warning("%s: %s: pictures not written: %s: %s", job.name, task.label, type(exc).__name__, exc)
        # the robot did the motion (the geometric path is valid) whether or not export worked
        current = path.states[-1].config
        carried = task.payload if task.kind == "pick" else (0.0 if task.kind == "place" else carried)
        dur = "-" if res.duration is None else f"{res.duration:.1f} s"
        say(f"[{task.index + 1}/{n}] {job.name}: {task.label}: {res.status} (planned in {path.planning_time:.2f} s, "
            f"duration {dur}, min mu {res.min_margin:.3f})")
        results.append(res)
    report = JobReport(job.name, job.source, str(out_dir), results, time.perf_counter() - t0, effort)
    write_text_atomic(out_dir / "report.json", json.dumps(report.to_dict(), indent=1, default=float))
    write_text_atomic(out_dir / "report.md", report.markdown())
    if figures:
        from planner.jobs.pictures import write_report_html

        write_report_html(report, out_dir)
    return report


def job_files(target: str | os.PathLike) -> list[FsPath]:
    """The job files of a batch: ``target`` itself, or every ``*.toml`` in a directory."""
    p = FsPath(target)
    if p.is_dir():
        return sorted(p.glob("*.toml"))
    return [p]
