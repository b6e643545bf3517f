"""Many independent jobs at once, on the executors of ``mcdpr bench``
(:mod:`planner.bench.executors`: this process, local worker processes or a Dask cluster),
and the one summary of all their shifts.

:func:`run_job_file` is the picklable function the executors map over :class:`JobItem`
records: it loads the job file, runs it (:func:`planner.jobs.runner.run_job`) and returns
its report.json document; the outcome depends only on the item, so a job gives the same
results alone, in a worker or on a cluster.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from planner.atomic import write_text_atomic
from planner.formats import JOB_SUMMARY


@dataclass(frozen=True)
class JobItem:
    """One job of a batch: its ``file``, ``out`` directory (None: the job's own),
    ``effort``, ``figures`` and ``resume`` (as :func:`planner.jobs.runner.run_job`)."""

    file: str
    out: str | None = None
    effort: str = "none"
    figures: bool = True
    resume: bool = True


def run_job_file(item: JobItem, threads: int | None = None) -> dict:
    """Run the job of ``item`` (numba limited to ``threads`` in this process); its
    report.json document."""
    from planner.bench.execute import set_threads
    from planner.jobs.loader import load_job
    from planner.jobs.runner import run_job

    set_threads(threads)
    rep = run_job(load_job(item.file), item.out, effort=item.effort, figures=item.figures, resume=item.resume)
    return rep.to_dict()


def shift_row(doc: dict) -> dict:
    """The summary row of one report.json document (fields: docs/formats.md, "Many jobs at
    once")."""
    shift = doc.get("shift") or {}
    tl = doc.get("timeline") or {}
    tasks = doc.get("tasks", [])
    return {"job": doc["job"], "out": doc["out"], "ok": doc["ok"], "tasks": len(tasks),
            "done": sum(t["status"] == "done" for t in tasks), "makespan": tl.get("makespan"),
            "orders_estimate": shift.get("estimate"), "orders_real": tl.get("orders_duration") if shift else None,
            "written_estimate": shift.get("written_estimate"), "wall_time": doc["wall_time"]}


def run_batch(items: list[JobItem], executor, progress=None) -> list[dict]:
    """Run ``items`` on ``executor``; their report documents in the order of ``items``.
    ``progress(line)`` gets one line per job finished."""
    docs: dict[str, dict] = {}
    for k, (item, doc) in enumerate(executor.map_unordered(run_job_file, items), start=1):
        docs[item.file] = doc
        if progress:
            row = shift_row(doc)
            progress(f"[{k}/{len(items)} jobs] {row['job']}: {row['done']}/{row['tasks']} tasks done, makespan "
                     f"{row['makespan']:.1f} s")
    return [docs[it.file] for it in items]


def write_summary(docs: list[dict], out_dir: Path) -> tuple[Path, Path]:
    """Write ``out_dir/summary.json`` (format ``mcdpr-job-summary``) and ``summary.md``."""
    rows = [shift_row(d) for d in docs]
    out_dir = Path(out_dir)
    j = write_text_atomic(out_dir / "summary.json", json.dumps({**JOB_SUMMARY.stamp(), "jobs": rows}, indent=1))

    def f(v, fmt=".1f"):
        return "-" if v is None else format(v, fmt)

    lines = ["# Shifts", "", f"{len(rows)} jobs; {sum(r['ok'] for r in rows)} with every task done.", "",
             "| job | done | makespan [s] | orders: estimated [s] | orders: real [s] | written order: estimated [s] | "
             "wall time [s] |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['job']} | {r['done']}/{r['tasks']} | {f(r['makespan'])} | {f(r['orders_estimate'])} | "
                     f"{f(r['orders_real'])} | {f(r['written_estimate'])} | {f(r['wall_time'])} |")
    m = write_text_atomic(out_dir / "summary.md", "\n".join(lines) + "\n")
    return j, m
