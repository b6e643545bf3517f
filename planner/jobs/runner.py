"""Run a job: sequence its orders (:mod:`planner.jobs.shift`), plan every task in order
(each from where the last ended, the payload changing the required wrench set),
time-parametrize, verify and export each planned task, and write a final report.

Task k is planned as a one-way-point scenario (the job's scenario with the start moved to
where the robot stands and ``initial_payload`` the load it carries) by
:func:`planner.planning.multi_segment.plan_scenario`, seeded with ``seed + k``, with each
planner of the job's chain (``planner.name``, then ``planner.fallbacks``) until one
succeeds. A task that no planner of the chain plans is reported with the last planner's
reason and skipped: the robot stays where it was with the load it had, and the next task
starts from there; a place whose pick was not planned (or was cancelled) is cancelled
(reported, not planned).
Outputs, per task, in ``OUT/task_<k>/``: ``path.json``, the timing stage's files and the
task's pictures (``plan.png``, ``margin.png``, ``viewer.html``); ``OUT/manifest.json``
after every task (what a re-run skips: :mod:`planner.jobs.manifest`); ``OUT/report.json``,
``OUT/report.md``, ``OUT/report.html`` and ``OUT/timeline.png`` at the end (all written
atomically; report.json is format ``mcdpr-job-report``, fields in docs/formats.md, "Job
reports").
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
    status: str  # done | unplanned | timing_failed | cancelled
    reason: str = ""
    planner: str = ""
    planning_time: float = 0.0
    duration: float | None = None
    min_margin: float | None = None
    payload: float = 0.0
    files: list[str] = field(default_factory=list)
    timing: dict = field(default_factory=dict)
    kind: str = ""
    station: str = ""
    part: str = ""
    #: the sequencing's estimate [s] of the task (order tasks only)
    estimate: float | None = None
    #: every planner tried: {"planner", "time", "ok", "reason", "planning_time"}
    attempts: list[dict] = field(default_factory=list)
    #: per base (robot file order): floor distance [m], driving time [s], driving intervals
    #: [[t0, t1], ...] [s of the task's trajectory]; empty unless done
    base_distance: list[float] = field(default_factory=list)
    base_driving: list[float] = field(default_factory=list)
    base_intervals: list = field(default_factory=list)


@dataclass
class JobReport:
    job: str
    source: str
    out: str
    tasks: list[TaskResult]
    wall_time: float
    effort: str = "none"
    shift: object | None = None  # planner.jobs.shift.ShiftPlan
    n_robot_bases: int = 0
    base_names: list[str] = field(default_factory=list)
    figures: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return all(t.status == "done" for t in self.tasks)

    def timeline(self) -> dict:
        """The shift's timeline (:mod:`planner.jobs.timeline`): ``makespan`` [s], per task
        ``starts`` and ``ends`` [s], per base ``base_distance`` [m], ``base_driving`` and
        ``base_idle`` [s]; ``orders_duration`` [s] the real duration of the orders' tasks; ``late``
        the parts whose place ended after their deadline (or was not done)."""
        from planner.jobs.timeline import schedule

        starts, ends = schedule([t.duration if t.status == "done" else None for t in self.tasks])
        p = self.n_robot_bases
        dist, driving = np.zeros(p), np.zeros(p)
        for t in self.tasks:
            if t.base_distance:
                dist += np.asarray(t.base_distance)
                driving += np.asarray(t.base_driving)
        makespan = float(ends[-1]) if len(ends) else 0.0
        orders = sum(t.duration for t in self.tasks if t.part and t.status == "done" and t.duration is not None)
        deadlines = self.shift.deadlines if self.shift is not None else ()
        late = [t.part for t, d, end in zip(self.tasks, deadlines, ends)
                if d is not None and (t.status != "done" or end > d + 1e-9)]
        return {"makespan": makespan, "starts": starts.tolist(), "ends": ends.tolist(), "late": late,
                "base_distance": dist.tolist(), "base_driving": driving.tolist(),
                "base_idle": (makespan - driving).tolist(), "orders_duration": float(orders)}

    def to_dict(self) -> dict:
        """report.json (format ``mcdpr-job-report``; fields: docs/formats.md, "Job reports")."""
        return {**JOB_REPORT.stamp(), "job": self.job, "source": self.source, "out": self.out, "ok": self.ok,
                "wall_time": self.wall_time, "effort": self.effort,
                "shift": None if self.shift is None else self.shift.to_dict(), "timeline": self.timeline(),
                "bases": list(self.base_names), "figures": list(self.figures),
                "tasks": [dataclasses.asdict(t) for t in self.tasks]}

    def markdown(self) -> str:
        tl = self.timeline()
        lines = [f"# Job {self.job}", "", f"From `{self.source}`; {sum(t.status == 'done' for t in self.tasks)} of "
                 f"{len(self.tasks)} tasks done in {self.wall_time:.1f} s; makespan {tl['makespan']:.1f} s.", ""]
        if self.shift is not None:
            sh = self.shift
            first = tuple(sh.initial_steps) or tuple(sh.steps)
            lines += [f"Orders sequenced ({sh.status}, {sh.solve_time:.2f} s): {' → '.join(first)}.", ""]
            if tuple(sh.steps) != first:
                lines += [f"Executed, re-sequenced on real durations: {' → '.join(sh.steps)}.", ""]
            lines += [f"Re-solved {sh.resolves} times ({sh.resolve_time:.1f} s) on the real durations of the legs "
                      f"planned so far ({sh.measured_legs} legs measured, real / estimated {sh.ratio:.2f}); "
                      f"{sh.resequenced} changed the sequence.", "",
                      "| orders | estimated [s] | refined [s] | real [s] |", "|---|---|---|---|",
                      f"| chosen sequence | {sh.estimate:.1f} | - | - |",
                      f"| executed sequence | {_num(sh.executed_estimate)} | {_num(sh.final_estimate)} | "
                      f"{tl['orders_duration']:.1f} |",
                      f"| written order | {sh.written_estimate:.1f} | - | - |", ""]
            if any(d is not None for d in sh.deadlines):
                lines += [f"Deadlines missed: {', '.join(tl['late']) or 'none'}.", ""]
        lines += ["| base | driven [m] | driving [s] | idle [s] |", "|---|---|---|---|"]
        for name, d, dr, idle in zip(self.base_names, tl["base_distance"], tl["base_driving"], tl["base_idle"]):
            lines.append(f"| {name} | {d:.2f} | {dr:.1f} | {idle:.1f} |")
        lines += ["", "| task | status | planner | planning [s] | start [s] | duration [s] | min mu | files |",
                  "|---|---|---|---|---|---|---|---|"]
        for t, t0 in zip(self.tasks, tl["starts"]):
            dur = "-" if t.duration is None else f"{t.duration:.2f}"
            mu = "-" if t.min_margin is None else f"{t.min_margin:.3f}"
            status = t.status if not t.reason else f"{t.status}: {t.reason}"
            lines.append(f"| {t.label} | {status} | {t.planner} | {t.planning_time:.2f} | {t0:.1f} | {dur} | {mu} | "
                         f"{', '.join(t.files) or '-'} |")
        return "\n".join(lines) + "\n"


def _num(x) -> str:
    return "-" if x is None else f"{x:.1f}"


def task_scenario(scenario: Scenario, task: Task, start, carried: float, after: float | None = None) -> Scenario:
    """The one-way-point scenario of ``task`` from configuration ``start`` carrying
    ``carried`` [kg], and ``after`` [kg] once a pick or place is done (None: a pick's
    payload, 0 after a place)."""
    if after is not None and task.kind in ("pick", "place"):
        payload = float(after)
    else:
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
    from planner.jobs.manifest import read_manifest

    read_manifest(output_dir(job, out))  # a manifest.json there that is not a job's is refused too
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


def dependencies(tasks) -> dict[int, int]:
    """Task index of each place to the index of the pick it depends on: an order's place on
    its order's pick; a written place on the latest written pick before it with no written
    place in between (a written place after no pick depends on nothing)."""
    deps: dict[int, int] = {}
    pick_of: dict[int, int] = {}
    last_pick: int | None = None
    for t in tasks:
        if t.order is not None:
            if t.kind == "pick":
                pick_of[t.order] = t.index
            elif t.kind == "place" and t.order in pick_of:
                deps[t.index] = pick_of[t.order]
        elif t.kind == "pick":
            last_pick = t.index
        elif t.kind == "place":
            if last_pick is not None:
                deps[t.index] = last_pick
            last_pick = None
    return deps


def carrying_after(task: Task, carrying: dict[str, float]) -> dict[str, float]:
    """The parts carried (key to mass [kg]) after ``task`` is done: an order's pick adds its
    part, its place removes it; a written pick carries its payload (on top of any order's
    part still carried), a written place empties the platform."""
    out = dict(carrying)
    if task.order is not None:
        key = f"order:{task.order}"
        if task.kind == "pick":
            out[key] = task.payload
        elif task.kind == "place":
            out.pop(key, None)
    elif task.kind == "pick":
        out["written"] = task.payload
    elif task.kind == "place":
        out.clear()
    return out


def plan_with_fallbacks(sub: Scenario, job: Job, task: Task):
    """Plan ``sub`` (task ``task``'s scenario) with each (planner, time) of the job's
    chain in turn until one succeeds: (the last path, the attempts as
    ``{"planner", "time", "ok", "reason", "planning_time"}``)."""
    from planner.planning.multi_segment import plan_scenario

    attempts = []
    path = None
    for name, budget in job.planner.chain():
        path = plan_scenario(sub, name, budget, job.planner.seed + task.index, job.planner.objective)
        attempts.append({"planner": name, "time": budget, "ok": bool(path.ok), "reason": path.reason or "",
                         "planning_time": float(path.planning_time)})
        if path.ok:
            break
    return path, attempts


def holds_in_place(sub: Scenario, current, carried: float, after: float) -> float | None:
    """The least capacity margin [N] of configuration ``current`` with the load carried in
    and the one carried out [kg] when the task's target is where the platform stands (to
    1e-9 m) and that configuration is valid with both loads; None otherwise (the task is
    planned: the bases may have to change layout)."""
    from planner.planning.validity import ValidityChecker

    target = np.asarray(sub.waypoints[0].platform, dtype=float)
    if not np.allclose(target, np.asarray(current.platform, dtype=float), rtol=0.0, atol=1e-9):
        return None
    mm = sub.planning.margin_min
    checkers = [ValidityChecker(sub, carried, mm)]
    checkers.append(checkers[0].with_payload(after))
    if not all(chk(current) for chk in checkers):
        return None
    return float(min(chk.margin(current) for chk in checkers))


def _base_motion_of(traj_json: str, robot) -> tuple[list[float], list[float], list]:
    """(distance [m], driving time [s], driving intervals) per base of an exported trajectory."""
    from planner.exporters.reader import load_trajectory
    from planner.jobs.timeline import base_motion, moving_intervals

    tr = load_trajectory(traj_json, robot)
    dist, driving = base_motion(tr.t, tr.bases, tr.base_rate)
    return dist.tolist(), driving.tolist(), moving_intervals(tr.t, tr.base_rate)


def run_job(job: Job, out: str | os.PathLike | None = None, progress: Callable[[str], None] | None = None,
            effort: str = "none", figures: bool = True, resume: bool = True) -> JobReport:
    """Run ``job`` (see the module docstring); ``out`` overrides the job's export directory;
    ``progress(line)`` receives one line per task started and finished (default: the
    ``planner.jobs`` logger at INFO, which ``mcdpr`` prints on stderr);
    ``effort`` ("none" or "tensions", as ``mcdpr plan --effort``) is what the exported
    JointTrajectory's effort holds; ``figures`` writes each planned task's plan.png,
    margin.png and viewer.html, the job's report.html and timeline.png
    (:mod:`planner.jobs.pictures`); ``resume`` skips the tasks ``OUT/manifest.json``
    records as done for the same inputs (:mod:`planner.jobs.manifest`; False plans every
    task again)."""
    from planner.exporters.ros import EFFORTS
    from planner.jobs import manifest as mf
    from planner.jobs.shift import check_orders, plan_shift

    if effort not in EFFORTS:
        raise ValueError(f"effort must be one of {EFFORTS}, got {effort!r}")
    say = progress or LOG.info
    check_tasks(job)  # before anything is planned or written
    job = check_orders(job)  # the stations' margins may lower the capacity
    check_output_dir(job, out)
    out_dir = output_dir(job, out)
    previous = mf.read_manifest(out_dir) if resume else {}
    t0 = time.perf_counter()
    job = plan_shift(job)
    if job.shift is not None:
        say(f"{job.name}: {len(job.orders)} orders sequenced ({job.shift.status}): estimated "
            f"{job.shift.estimate:.1f} s, written order {job.shift.written_estimate:.1f} s")
    out_dir.mkdir(parents=True, exist_ok=True)
    sc = job.scenario
    base_key = mf.job_key(job, effort, figures)
    tasks = list(job.tasks)
    deps = dependencies(tasks)
    current, carrying = sc.start, {}
    results: list[TaskResult] = []
    entries: list[dict] = []
    n = len(tasks)
    refiner = None
    if job.shift is not None:
        from planner.jobs.refine import Refiner

        refiner = Refiner(job)
    k = -1
    while k + 1 < len(tasks):
        if refiner is not None and 0 <= k < len(refiner.nodes):  # after order task k
            res = results[k]
            refiner.observe(tasks[k], res.status, res.duration, res.payload,
                            res.status in ("done", "timing_failed"))
            changed = refiner.resequence(k, tasks, [r.status for r in results], float(sum(carrying.values())))
            if changed is not None:
                tasks = changed
                deps = dependencies(tasks)
                say(f"{job.name}: {refiner.events[-1]}")
        k += 1
        task = tasks[k]
        estimates = refiner.task_estimates() if refiner is not None else ()
        head = f"[{task.index + 1}/{n}] {job.name}: {task.label}"
        key = mf.task_key(base_key, task, current.platform, current.bases, carrying)
        old = previous.get(key)
        if mf.reusable(old):
            res = TaskResult(**old["result"])
            current = dataclasses.replace(current, platform=frozen_array(old["end_platform"]),
                                          bases=frozen_array(old["end_bases"]))
            carrying = {k: float(v) for k, v in old["carrying"]}
            say(f"{head}: done in an earlier run (skipped)")
            results.append(res)
            entries.append(old)
            mf.write_manifest(out_dir, job, entries)
            continue
        carried = float(sum(carrying.values()))
        res = TaskResult(task.index, task.label, "unplanned", payload=carried, kind=task.kind,
                         station=task.station or "", part=task.part or "",
                         estimate=estimates[task.index] if task.index < len(estimates) else None)
        dep = deps.get(task.index)
        if dep is not None and results[dep].status in ("unplanned", "cancelled"):
            # the part was never picked (a pick planned but not exported still moved the robot)
            res.status = "cancelled"
            res.reason = f"its pick (task {dep + 1}) was not planned"
            say(f"{head}: CANCELLED: {res.reason}")
            results.append(res)
            entries.append(mf.entry(key, dataclasses.asdict(res), current.platform, current.bases, carrying))
            mf.write_manifest(out_dir, job, entries)
            continue
        say(f"{head} ...")
        after = carrying_after(task, carrying)
        sub = task_scenario(sc, task, current, carried, float(sum(after.values())))
        held = holds_in_place(sub, current, carried, float(sum(after.values())))
        if held is not None:  # already there, and the layout holds the load carried in and out
            res.status, res.planner, res.duration, res.min_margin = "done", "in place", 0.0, held
            res.base_distance = res.base_driving = [0.0] * sc.robot.p
            res.base_intervals = [[] for _ in range(sc.robot.p)]
            carrying = after
            say(f"{head}: done in place (the robot stands there; least margin {held:.3f} with the loads in and out)")
            results.append(res)
            entries.append(mf.entry(key, dataclasses.asdict(res), current.platform, current.bases, carrying))
            mf.write_manifest(out_dir, job, entries)
            continue
        path, attempts = plan_with_fallbacks(sub, job, task)
        res.planner, res.attempts = path.planner, attempts
        res.planning_time = float(sum(a["planning_time"] for a in attempts))
        if not path.ok:
            res.reason = path.reason
            tried = ", ".join(a["planner"] for a in attempts)
            say(f"{head}: NOT PLANNED ({tried}): {path.reason}")
            results.append(res)
            entries.append(mf.entry(key, dataclasses.asdict(res), current.platform, current.bases, carrying))
            mf.write_manifest(out_dir, job, entries)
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
        traj = next((str(f) for f in timing.get("files", []) if str(f).endswith(".json")), None)
        if timing.get("ok", True):
            res.status = "done"
            if traj is not None:
                res.base_distance, res.base_driving, res.base_intervals = _base_motion_of(traj, sc.robot)
        else:
            res.status = "timing_failed"
            res.reason = str(timing.get("reason", ""))
        if figures:
            from planner.jobs.pictures import task_pictures

            try:
                res.files += task_pictures(sub, path, tdir, traj if res.status == "done" else None)
            except Exception as exc:  # noqa: BLE001 - a figure that fails must not lose the job's results
                LOG.warning("%s: %s: pictures not written: %s: %s", job.name, task.label, type(exc).__name__, exc)
        # the robot did the motion (the geometric path is valid) whether or not export worked
        current = path.states[-1].config
        carrying = after
        dur = "-" if res.duration is None else f"{res.duration:.1f} s"
        say(f"{head}: {res.status} by {res.planner} (planned in {res.planning_time:.2f} s, "
            f"duration {dur}, min mu {res.min_margin:.3f})")
        results.append(res)
        entries.append(mf.entry(key, dataclasses.asdict(res), current.platform, current.bases, carrying))
        mf.write_manifest(out_dir, job, entries)
    if refiner is not None and results:
        res = results[-1]
        if len(results) <= len(refiner.nodes):  # the last task was an order's
            refiner.observe(tasks[len(results) - 1], res.status, res.duration, res.payload,
                            res.status in ("done", "timing_failed"))
        job = dataclasses.replace(job, tasks=tuple(tasks), shift=refiner.final(job.shift, tasks))
        if job.shift.resolves:
            say(f"{job.name}: {job.shift.resolves} re-solves on real durations, {job.shift.resequenced} changed the "
                f"sequence; estimated {job.shift.estimate:.1f} s first, {job.shift.final_estimate:.1f} s refined")
    report = JobReport(job.name, job.source, str(out_dir), results, time.perf_counter() - t0, effort,
                       shift=job.shift, n_robot_bases=sc.robot.p, base_names=[b.name for b in sc.robot.bases])
    if figures:
        from planner.jobs.pictures import timeline_figure

        report.figures.append(str(timeline_figure(report, out_dir)))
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
