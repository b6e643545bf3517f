"""What a re-run of a job may skip: ``OUT/manifest.json`` (format ``mcdpr-job-manifest``),
rewritten atomically after every task once that task's own files are written (each
atomically), so an interrupted job leaves a manifest of the tasks it finished.

Each entry holds a task's key, its result (the report's task object) and the configuration
and load it ended with. The key is a sha256 digest of everything the task's outcome depends
on: the scenario (robot, floor, obstacles, planning settings; :meth:`fingerprint`), the
planner chain, seed and objective, the timing settings, the export's effort and figures
setting, the task itself (kind, target, payload, order, position) and the configuration and
load it starts from. A re-run skips a task whose key matches a ``done`` entry whose files
all still exist, and continues from the entry's end configuration and load; a changed job
file or scenario changes the keys of the tasks it affects (and, through their end
configurations, of the tasks after them), which are planned again.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict
from pathlib import Path

import numpy as np

from planner.atomic import write_text_atomic
from planner.errors import InputError
from planner.formats import JOB_MANIFEST
from planner.jobs.model import Job, Task

NAME = "manifest.json"


def job_key(job: Job, effort: str, figures: bool) -> str:
    """Digest of what every task of ``job`` depends on (see the module docstring)."""
    doc = {"scenario": job.scenario.fingerprint(), "planner": asdict(job.planner), "timing": asdict(job.timing),
           "effort": effort, "figures": bool(figures)}
    return hashlib.sha256(json.dumps(doc, sort_keys=True, default=repr).encode()).hexdigest()


def task_key(base: str, task: Task, platform, bases, carrying: dict) -> str:
    """Digest of ``task`` started at (``platform``, ``bases``) carrying ``carrying`` (part
    key to mass [kg]) under the job digest ``base``."""
    doc = {"base": base, "index": task.index, "kind": task.kind, "target": np.asarray(task.platform).tolist(),
           "station": task.station, "payload": task.payload, "order": task.order, "part": task.part,
           "platform": np.asarray(platform, dtype=float).tolist(), "bases": np.asarray(bases, dtype=float).tolist(),
           "carrying": sorted((str(k), float(v)) for k, v in carrying.items())}
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()


def read_manifest(out_dir: Path) -> dict[str, dict]:
    """The entries of ``out_dir/manifest.json`` by key ({} when there is none); a file that
    is not a job manifest is an :class:`InputError`."""
    f = Path(out_dir) / NAME
    if not f.exists():
        return {}
    try:
        doc = json.loads(f.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError):
        doc = None
    if not JOB_MANIFEST.matches(doc):
        raise InputError(str(f), "", "exists and is not a job manifest: the job would replace it; give another --out")
    JOB_MANIFEST.check(doc, str(f))
    return {e["key"]: e for e in doc.get("tasks", []) if isinstance(e, dict) and "key" in e}


def reusable(entry: dict | None) -> bool:
    """Whether a manifest entry is a done task whose files all still exist."""
    if not entry or entry.get("result", {}).get("status") != "done":
        return False
    return all(Path(f).exists() for f in entry["result"].get("files", []))


def write_manifest(out_dir: Path, job: Job, entries: list[dict]) -> Path:
    """Write ``out_dir/manifest.json`` atomically with ``entries`` (in task order)."""
    doc = {**JOB_MANIFEST.stamp(), "job": job.name, "source": job.source, "tasks": entries}
    return write_text_atomic(Path(out_dir) / NAME, json.dumps(doc, indent=1, default=float))


def entry(key: str, result: dict, platform, bases, carrying: dict) -> dict:
    """A manifest entry: the task's key, result, end configuration and load."""
    return {"key": key, "result": result, "end_platform": np.asarray(platform, dtype=float).tolist(),
            "end_bases": np.asarray(bases, dtype=float).tolist(),
            "carrying": [[str(k), float(v)] for k, v in carrying.items()]}
