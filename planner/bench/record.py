"""The record of one finished run (a flat JSON object) and its storage: one file per run,
``OUT/runs/<run id>.json``, written atomically (temporary file, then ``os.replace``), so
an interrupted benchmark keeps every finished run and never a half-written one
(:func:`planner.atomic.write_text_atomic`).

Record fields (docs/bench.md, "Run records"): ``format`` (``mcdpr-bench-run``),
``version``, ``id``, ``scenario`` (key), ``scenario_name``, ``scenario_ref``,
``scenario_sha256``, ``planner``, ``seed``, ``time_budget`` [s], ``objective``;
``status`` (``exact``, ``failed``, ``unsupported``: the planner cannot run on this
scenario, ``error``: it raised), ``planner_solved`` (the planner returned an exact path),
``verified`` (the path's re-check passed; None when unsolved), ``verify_problem``;
``timing_method`` (cubic, toppra, ruckig, or None when the benchmark does not time paths),
``trajectory_duration`` [s], ``trajectory_verified`` (the timed trajectory passed the
verifier of ``mcdpr verify``; None without a trajectory), ``trajectory_violations``,
``trajectory_failure`` (a short label: ``timing failed: <error>`` or ``verification:
<violated kinds>``), ``trajectory_problem`` (the error or the first violation),
``timing_note``, ``timing_time`` [s]; ``solved``: the run counts as solved
(:func:`planner.bench.metrics.counts_as_solved`: planner solved, re-check passed and, with
timing, trajectory verified); ``planning_time`` [s] (the planner's own clock), ``wall_time``
[s] (the whole run in the worker, measurements included), ``platform_length`` [m],
``platform_rotation`` [rad], ``bases_length`` [m], ``margin_min``/``margin_mean`` (dense
along the path), ``margin_min_states`` (at the path's states as the planner reported
them), ``n_states``, ``segments``, ``segments_solved``, ``validity_checks``,
``state_checks``, ``failure`` (a category of :data:`planner.bench.metrics.FAILURES`),
``reason`` (the planner's text), ``host``,
``pid``, ``python``, ``path_file``; OMPL's standard measurements
(:func:`planner.bench.metrics.ompl_measurements`; None where the planner does not report
them): ``graph_states``, ``graph_motions``, ``approximate_solution``,
``simplification_time`` [s], ``raw_platform_length`` [m], ``best_cost``, ``progress``
([[t s, best cost, segment], ...], anytime planners), and ``memory`` [MB] (the worker's
resident memory growth over the planning call).
"""

from __future__ import annotations

import json
from pathlib import Path

from planner.atomic import write_text_atomic
from planner.formats import BENCH_RUN

#: fields that depend on the machine's speed or on where the run ran; every other field is
#: a function of the run's spec for deterministic planners (RRTConnect, RRT, KPIECE1, ...)
VOLATILE = ("planning_time", "wall_time", "metrics_time", "timing_time", "host", "pid", "python", "path_file",
            "memory", "simplification_time", "progress")


def comparable(record: dict) -> dict:
    """The record without :data:`VOLATILE` fields (what must agree between executors)."""
    return {k: v for k, v in record.items() if k not in VOLATILE}


def runs_dir(out: Path) -> Path:
    return Path(out) / "runs"


def save_record(out: Path, record: dict) -> Path:
    """Store ``record`` as ``OUT/runs/<id>.json`` (with ``format`` ``mcdpr-bench-run`` and ``version``)."""
    doc = {**BENCH_RUN.stamp(), **{k: v for k, v in record.items() if k not in ("format", "version")}}
    return write_text_atomic(runs_dir(out) / f"{record['id']}.json", json.dumps(doc, indent=1, sort_keys=True))


def load_records(out: Path) -> dict[str, dict]:
    """Every stored record of ``out`` by run id. Unreadable files (a half-written file that
    is not ours, or one whose ``id`` is not its name) are skipped: their runs are done again.
    Records without a format field (older versions) are read as version 1; a record of
    another format or a newer version raises an :class:`InputError` (rather than being run
    again over it)."""
    d = runs_dir(out)
    found: dict[str, dict] = {}
    if not d.is_dir():
        return found
    for f in sorted(d.glob("*.json")):
        if f.name.startswith("."):  # a temporary file of planner.atomic
            continue
        try:
            rec = json.loads(f.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            continue
        if not isinstance(rec, dict):
            continue
        BENCH_RUN.check(rec, str(f), legacy=True)
        if rec.get("id") == f.stem:
            found[f.stem] = rec
    return found
