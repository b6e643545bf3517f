"""``mcdpr run JOB``: run a warehouse task job (or every job file in a directory): plan each
task, time-parametrize, verify and export, with progress on stderr and a final report."""

from __future__ import annotations

from planner.errors import InputError


def register(sub) -> None:
    p = sub.add_parser("run", help="run a task job (plan, time, verify, export)",
                       description="Run a job file (docs/formats.md, 'Job files') or every *.toml job in a "
                       "directory: each task is planned from where the last ended with the payload it carries, "
                       "time-parametrized, verified and exported; a task that cannot be planned is reported and "
                       "the others still run.")
    p.add_argument("job", help="job file (TOML), a shipped job name, or a directory of job files")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="output directory (default: the job's export.dir, else runs/<name>; for a directory "
                   "of jobs: DIR/<name>)")
    from planner.cli.plan_cmd import add_effort_option

    add_effort_option(p)  # the one definition, shared with plan and time
    p.add_argument("--no-figures", action="store_true",
                   help="write no pictures (per task plan.png, margin.png, viewer.html; the job's report.html)")
    p.set_defaults(func=run)


def run(args) -> int:
    from pathlib import Path

    from planner.jobs.loader import JOBS_DIR, load_job
    from planner.jobs.runner import check_output_dir, check_tasks, job_files, output_dir, run_job

    target = Path(args.job)
    local = target.is_file() or (target.is_dir() and bool(job_files(target)))
    if not local and not target.suffix and (JOBS_DIR / f"{target.name}.toml").exists():
        target = JOBS_DIR / f"{target.name}.toml"
    files = job_files(target) if target.exists() else [target]
    if target.is_dir() and not files:
        raise InputError(str(target), "", "no *.toml job files in this directory")
    jobs = [load_job(f) for f in files]  # every file validated before anything runs
    for job in jobs:
        check_tasks(job)  # and every task's pose (off the floor, out of reach, inside an obstacle)
    outs = [None if args.out is None else (Path(args.out) / job.name if len(jobs) > 1 else Path(args.out))
            for job in jobs]
    seen: dict[Path, str] = {}
    for f, job, out in zip(files, jobs, outs):
        d = output_dir(job, out).resolve()
        if d in seen:
            raise InputError(str(f), "name", f"job {job.name!r} would write into {d}, as {seen[d]} does: give the "
                             "jobs different names or export.dir")
        seen[d] = str(f)
        check_output_dir(job, out)  # a report.json there that is not a job's is not replaced
    all_ok = True
    for job, out in zip(jobs, outs):
        rep = run_job(job, out, effort=args.effort, figures=not args.no_figures)
        done = sum(t.status == "done" for t in rep.tasks)
        print(f"{job.name}: {done}/{len(rep.tasks)} tasks done in {rep.wall_time:.1f} s; report {rep.out}/report.md"
              f"{'' if args.no_figures else ' and report.html'}")
        for t in rep.tasks:
            if t.status == "done":
                dur = "-" if t.duration is None else f"{t.duration:.2f} s"
                print(f"  {t.label}: {t.planner}, planned {t.planning_time:.2f} s, duration {dur}, "
                      f"min mu {t.min_margin:.3f}, {len(t.files)} files")
            else:
                print(f"  {t.label}: {t.status.upper()}: {t.reason}")
        all_ok = all_ok and rep.ok
    return 0 if all_ok else 1
