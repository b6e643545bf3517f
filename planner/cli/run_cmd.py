"""``mcdpr run JOB...``: run warehouse jobs (files, or every job file in a directory):
sequence the orders, plan each task, time-parametrize, verify and export, with progress on
stderr and a final report; several jobs in local workers or on a Dask cluster, with one
summary of their shifts."""

from __future__ import annotations

from planner.errors import InputError


def register(sub) -> None:
    p = sub.add_parser("run", help="run a task job (plan, time, verify, export)",
                       description="Run a job file (docs/formats.md, 'Job files') or every *.toml job in a "
                       "directory: each task is planned from where the last ended with the payload it carries, "
                       "time-parametrized, verified and exported; a task that cannot be planned is reported and "
                       "the others still run.")
    p.add_argument("job", nargs="+", help="job files (TOML), shipped job names, or directories of job files")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="output directory (default: the job's export.dir, else runs/<name>; for several "
                   "jobs: DIR/<name>, and DIR/summary.md and summary.json of all the shifts)")
    p.add_argument("--workers", type=int, default=1, metavar="K",
                   help="run the jobs in K local worker processes (default 1: one after the other here)")
    p.add_argument("--cluster", metavar="tcp://HOST:PORT", help="send the jobs to this Dask scheduler instead")
    p.add_argument("--fresh", action="store_true",
                   help="plan every task again (default: skip the tasks an earlier run into the same directory "
                   "finished for the same inputs, as its manifest.json records)")
    from planner.cli.plan_cmd import add_effort_option

    add_effort_option(p)  # the one definition, shared with plan and time
    p.add_argument("--no-figures", action="store_true",
                   help="write no pictures (per task plan.png, margin.png, viewer.html; the job's report.html)")
    p.set_defaults(func=run)


def _files(args) -> list:
    from pathlib import Path

    from planner.jobs.loader import JOBS_DIR
    from planner.jobs.runner import job_files

    files: list[Path] = []
    for ref in args.job:
        target = Path(ref)
        local = target.is_file() or (target.is_dir() and bool(job_files(target)))
        if not local and not target.suffix and (JOBS_DIR / f"{target.name}.toml").exists():
            target = JOBS_DIR / f"{target.name}.toml"
        found = job_files(target) if target.exists() else [target]
        if target.is_dir() and not found:
            raise InputError(str(target), "", "no *.toml job files in this directory")
        files += [f for f in found if f not in files]
    return files


def run(args) -> int:
    import sys
    from pathlib import Path

    from planner.bench.executors import DaskExecutor, LocalExecutor, WorkerLost
    from planner.jobs.batch import JobItem, run_batch, write_summary
    from planner.jobs.loader import load_job
    from planner.jobs.runner import check_output_dir, check_tasks, output_dir
    from planner.jobs.shift import check_orders

    files = _files(args)
    jobs = [load_job(f) for f in files]  # every file validated before anything runs
    for job in jobs:
        check_tasks(job)  # and every task's pose (off the floor, out of reach, inside an obstacle)
        check_orders(job)  # and every order (stations, masses no layout holds)
    several = len(jobs) > 1
    outs = [None if args.out is None else (Path(args.out) / job.name if several else Path(args.out))
            for job in jobs]
    seen: dict[Path, str] = {}
    for f, job, out in zip(files, jobs, outs):
        d = output_dir(job, out).resolve()
        if d in seen:
            raise InputError(str(f), "name", f"job {job.name!r} would write into {d}, as {seen[d]} does: give the "
                             "jobs different names or export.dir")
        seen[d] = str(f)
        check_output_dir(job, out)  # a report.json there that is not a job's is not replaced
    if args.cluster and args.workers != 1:
        raise InputError("--workers", "", "give either --workers (local processes) or --cluster, not both")
    executor = DaskExecutor(args.cluster) if args.cluster else LocalExecutor(args.workers)
    items = [JobItem(str(Path(f).resolve()), None if out is None else str(Path(out).resolve()), args.effort,
                     not args.no_figures, not args.fresh) for f, out in zip(files, outs)]
    try:
        docs = run_batch(items, executor, progress=(lambda line: print(line, file=sys.stderr)) if several else None)
    except WorkerLost as exc:
        print(f"mcdpr run: error: {exc}; finished tasks are kept (each job's manifest.json), start the same "
              "command again to resume", file=sys.stderr)
        return 1
    finally:
        executor.close()
    all_ok = True
    for doc in docs:
        _print_job(doc, args.no_figures)
        all_ok = all_ok and doc["ok"]
    if several and args.out is not None:
        j, m = write_summary(docs, Path(args.out))
        print(f"summary of {len(docs)} shifts: {m} and {j}")
    return 0 if all_ok else 1


def _print_job(doc: dict, no_figures: bool) -> None:
    tasks = doc["tasks"]
    done = sum(t["status"] == "done" for t in tasks)
    tl = doc["timeline"]
    print(f"{doc['job']}: {done}/{len(tasks)} tasks done in {doc['wall_time']:.1f} s, makespan {tl['makespan']:.1f} s; "
          f"report {doc['out']}/report.md{'' if no_figures else ' and report.html'}")
    sh = doc.get("shift")
    if sh:
        print(f"  orders ({sh['status']}): {' -> '.join(sh['steps'])}")
        print(f"  orders' duration: estimated {sh['estimate']:.1f} s, real {tl['orders_duration']:.1f} s; written "
              f"order estimated {sh['written_estimate']:.1f} s")
        if any(d is not None for d in sh["deadlines"]):
            print(f"  deadlines missed: {', '.join(tl['late']) or 'none'}")
    for t in tasks:
        if t["status"] == "done":
            dur = "-" if t["duration"] is None else f"{t['duration']:.2f} s"
            print(f"  {t['label']}: {t['planner']}, planned {t['planning_time']:.2f} s, duration {dur}, "
                  f"min mu {t['min_margin']:.3f}, {len(t['files'])} files")
        else:
            print(f"  {t['label']}: {t['status'].upper()}: {t['reason']}")
