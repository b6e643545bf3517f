"""Run a benchmark and write its results.

``run_benchmark(request, out, executor)`` runs every run of ``request`` that ``out`` does
not hold yet (a finished run is stored as soon as it returns, see
:mod:`planner.bench.record`; starting again resumes), then ``write_reports`` turns the
stored runs into:

* ``OUT/logs/<scenario>_t<budget>.log``: one OMPL-format log per scenario and budget;
* ``OUT/benchmark.db``: the SQLite database of all logs by OMPL's ``ompl_benchmark_statistics``
  (open it in Planner Arena);
* ``OUT/summary.md``, ``OUT/summary.csv``; ``OUT/figures/*.png``; ``OUT/report.html`` (summary and figures);
* ``OUT/bench.json``: the request, seeds, environment (package versions, CPU) and counts.
"""

from __future__ import annotations

import datetime as _dt
import json
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from planner.bench import environment as envmod
from planner.bench.execute import execute_run
from planner.bench.ompl_log import Experiment, log_text
from planner.bench.progress import Progress
from planner.atomic import write_text_atomic as write_atomic
from planner.bench.record import load_records, save_record
from planner.bench.spec import BenchRequest, RunSpec, fmt_time, is_ompl
from planner.errors import InputError
from planner.formats import BENCH_ENVIRONMENT, BENCH_MANIFEST


@dataclass
class BenchOutcome:
    """``executed`` runs this call, ``skipped`` (already stored), every ``records`` of the
    request (stored order: request order), the report ``files``."""

    executed: int
    skipped: int
    records: list[dict]
    files: dict[str, object] = field(default_factory=dict)
    wall_time: float = 0.0


_MISSING = object()


def _current(rec: dict, spec: RunSpec) -> bool:
    """``rec`` was made from the same scenario file with the same timing, by a version that
    records the planner's verdict apart from the solved count (``planner_solved``)."""
    return (rec.get("scenario_sha256") == spec.scenario_sha256 and "planner_solved" in rec
            and rec.get("timing_method", _MISSING) == spec.timing)


def pending(specs: list[RunSpec], stored: dict[str, dict]) -> list[RunSpec]:
    """The runs without a current stored record (:func:`_current`): made from another
    scenario file, with another timing method, or by an older version (run again)."""
    return [s for s in specs if not (s.run_id in stored and _current(stored[s.run_id], s))]


def run_benchmark(request: BenchRequest, out, executor, progress: bool = True,
                  on_record: Callable[[dict], None] | None = None, report: bool = True,
                  title: str | None = None) -> BenchOutcome:
    """Run what is missing of ``request`` into ``out`` with ``executor``
    (:mod:`planner.bench.executors`), then write the reports (unless ``report=False``).
    ``on_record`` is called after each stored record. Interrupting (KeyboardInterrupt)
    keeps every stored run."""
    import time

    out = Path(out)
    specs = request.run_specs()
    out.mkdir(parents=True, exist_ok=True)
    stored = load_records(out)
    todo = pending(specs, stored)
    env = envmod.environment(executor.describe())
    env["command"] = command_line(request, out, _workers_option(executor))
    manifest = _read_manifest(out)
    inv = {"started": env["date"], "finished": None, "executed": 0, "skipped": len(specs) - len(todo),
           "interrupted": True, "environment": env}
    manifest["invocations"].append(inv)
    _write_manifest(out, manifest, request, len(specs), len(specs) - len(todo), env["command"])
    bar = Progress(len(todo), len(specs) - len(todo), enabled=progress)
    t0 = time.perf_counter()
    executed = 0
    try:
        for _, rec in executor.map_unordered(execute_run, todo):
            path = rec.pop("path", None)
            if path is not None:
                name = f"{rec['id']}.path.json"
                write_atomic(out / "paths" / name, json.dumps(path, indent=1))
                rec["path_file"] = f"paths/{name}"
            save_record(out, rec)
            executed += 1
            bar.update(rec)
            if on_record is not None:
                on_record(rec)
        inv["interrupted"] = False
    finally:
        bar.close()
        executor.close()
        inv.update(executed=executed, wall_time=time.perf_counter() - t0, load_average_end=envmod.load_average(),
                   finished=_dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"))
        stored = load_records(out)  # once: each record is a file to parse (41 MB for the shipped benchmark)
        n_done = sum(1 for s in specs if s.run_id in stored)
        _write_manifest(out, manifest, request, len(specs), n_done, env["command"])
    records = [stored[s.run_id] for s in specs if s.run_id in stored]
    outcome = BenchOutcome(executed, len(specs) - len(todo), records, wall_time=time.perf_counter() - t0)
    if report:
        ran = [i for i in manifest["invocations"] if i.get("executed")]
        last = {**ran[-1]["environment"], "load_average_end": ran[-1].get("load_average_end")} if ran else env
        outcome.files = write_reports(out, request, records, last, title or out.name)
    return outcome


def command_line(request: BenchRequest, out, workers: str = "") -> str:
    """The ``mcdpr bench`` command that makes (or resumes) this benchmark."""
    parts = ["mcdpr", "bench", *request.scenarios, "--planners", ",".join(request.planners),
             "--runs", str(request.runs), "--time", ",".join(fmt_time(t) for t in request.times)]
    if request.seed != 1:
        parts += ["--seed", str(request.seed)]
    if request.objective != "length":
        parts += ["--objective", request.objective]
    if request.timing != "toppra":
        parts += ["--timing", request.timing or "none"]
    if request.save_paths:
        parts.append("--save-paths")
    if workers:
        parts.append(workers)
    return " ".join([*parts, "--out", str(out)])


def _workers_option(executor) -> str:
    n = getattr(executor, "workers", 1)
    if hasattr(executor, "address"):
        return f"--cluster {executor.address}"
    return f"--workers {n}" if n != 1 else ""


def _read_manifest(out: Path) -> dict:
    """OUT/bench.json as a previous start left it (format ``mcdpr-bench``, or an older
    version's without a format field), or a new one when there is none; a bench.json of
    another format, of a newer version, or not JSON raises an :class:`InputError` (it is not
    replaced)."""
    f = out / "bench.json"
    if not f.exists():
        return {"invocations": []}
    try:
        m = json.loads(f.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise InputError(str(f), "", f"not a benchmark manifest ({exc.__class__.__name__}: {exc}); choose another "
                         "--out") from None
    BENCH_MANIFEST.check(m, str(f), legacy=True)
    if not isinstance(m.get("invocations"), list):
        raise InputError(str(f), "invocations", "not a benchmark manifest (no list of invocations); choose another "
                         "--out")
    return m


def _write_manifest(out: Path, manifest: dict, request: BenchRequest, total: int, done: int, command: str) -> None:
    """OUT/bench.json: the request, seeds, counts, the command, and every invocation (start,
    end, runs executed, environment: package versions, CPU, load)."""
    manifest.update({
        **BENCH_MANIFEST.stamp(), "request": request.to_dict(), "seeds": request.seeds, "runs_total": total,
        "runs_done": done, "command": command,
        "time_budget_meaning": "OMPL planners: time limit per segment [s]; iterative, transcription, hybrid: "
                               "their time limit [s]",
    })
    order = ["format", "version", "request", "seeds", "runs_total", "runs_done", "command", "time_budget_meaning",
             "invocations"]
    write_atomic(out / "bench.json", json.dumps({k: manifest[k] for k in order}, indent=1))


#: what "solved" (success) means in every report of a benchmark with timing, and without
SOLVED_MEANING = ("the planner returned an exact path, every state and edge re-checked valid, and the path timed "
                  "as mcdpr plan --timing does passed the trajectory verifier")
SOLVED_MEANING_UNTIMED = "the planner returned an exact path and every state and edge re-checked valid (not timed)"


def _timing_text(request: BenchRequest) -> str:
    from planner.timing.rates import DEFAULT_RATE

    if not request.timing:
        return "none (paths not timed)"
    return (f"{request.timing} at {DEFAULT_RATE:g} Hz (robot file's velocity limits, default acceleration limits, "
            f"no dynamic constraint), verified as mcdpr verify checks an export; nothing written")


def _load_text(env: dict) -> str:
    """The machine's load (1-minute average) when the last runs started and ended: planners
    stopped by their time limit solve fewer runs on a busy machine."""
    start, end = env.get("load_average"), env.get("load_average_end")
    if not start:
        return ""
    text = f"; load average (1 min) {start[0]:g} when the last runs started"
    return text + (f", {end[0]:g} when they ended" if end else "")


def _setup_text(sc, spec_ref: str, sha: str, request: BenchRequest, budget: float, env: dict) -> str:
    return "\n".join([
        f"mcdpr benchmark (mcdpr-planner {env['packages'].get('mcdpr-planner')})",
        f"scenario {sc.name} from {spec_ref} (sha256 {sha})",
        f"robot {sc.robot.name}: {sc.robot.p} bases, {sc.robot.m} cables, platform {sc.robot.platform.model.name}",
        f"way-points {len(sc.waypoints)}, payloads per segment {sc.payloads()} kg, margin_min {sc.planning.margin_min:g}",
        f"time budget {budget:g} s: per segment for OMPL planners, per run for iterative/transcription/hybrid",
        f"objective {request.objective} (OMPL planners); seeds {request.seed}..{request.seed + request.runs - 1}",
        f"timing: {_timing_text(request)}",
        "planner solved = exact path returned; correct solution = every state and edge re-checked with the validity "
        "checker; trajectory verified = the timed trajectory passed the verifier of mcdpr verify",
        f"solved = {SOLVED_MEANING if request.timing else SOLVED_MEANING_UNTIMED}",
        "time = the planner's planning time; margin min/mean = capacity margin sampled densely along the path",
        f"executor: {env.get('executor')}",
    ])


def _common(planner: str, request: BenchRequest, budget: float) -> dict[str, str]:
    timing = {"timing": request.timing or "none"}
    if is_ompl(planner):
        from planner.planning.ompl_planner import DEFAULT_RANGE

        return {"range": f"{DEFAULT_RANGE:g}", "objective": request.objective,
                "time limit per segment": f"{budget:g}", "simplify": "1", **timing}
    return {"time limit": f"{budget:g}", **timing}


def experiment_properties(sc, budget: float) -> dict[str, tuple[str, object]]:
    """The experiment (problem) properties of one scenario at one budget [s], named apart
    from every run property (``required_margin`` is the scenario's margin_min; the runs'
    ``margin_min`` is the least margin measured along a path)."""
    return {"waypoints": ("INTEGER", len(sc.waypoints)),
            "required_margin": ("REAL", float(sc.planning.margin_min)),
            "payload_max": ("REAL", float(max(sc.payloads() + [0.0]))),
            "time_budget": ("REAL", float(budget))}


def environment_document(env: dict) -> dict:
    """environment.json: format ``mcdpr-bench-environment``, then :func:`environment`'s
    fields, the ``command`` and ``load_average_end`` (None where not known)."""
    return {**BENCH_ENVIRONMENT.stamp(), **{k: v for k, v in env.items() if k not in ("format", "version")},
            "command": env.get("command"), "load_average_end": env.get("load_average_end")}


def write_reports(out, request: BenchRequest, records: list[dict], env: dict | None = None,
                  title: str = "benchmark") -> dict[str, object]:
    """OMPL logs, database, summary and figures of ``records`` (those of ``request``)."""
    from planner.bench.database import build_database, table_counts
    from planner.viz.bench import write_figures
    from planner.bench.summary import success, summarize, write_summary
    from planner.bench.execute import _scenario
    from planner.bench.spec import file_sha256, portable_ref, resolve_scenario_file

    out = Path(out)
    env = env or envmod.environment()
    keys = [resolve_scenario_file(s).stem for s in request.scenarios]
    logs = []
    for ref, key in zip(request.scenarios, keys):
        sc = _scenario(portable_ref(ref))
        sha = file_sha256(resolve_scenario_file(ref))
        for t in request.times:
            by_planner = {p: [r for r in records if r["scenario"] == key and r["planner"] == p
                              and r["time_budget"] == t and r.get("status") != "unsupported"]
                          for p in request.planners}
            if not any(by_planner.values()):
                continue
            exp = Experiment(
                name=f"{key}_t{fmt_time(t)}s", host=env["host"], planners=by_planner,
                common={p: _common(p, request, t) for p in request.planners},
                setup=_setup_text(sc, portable_ref(ref), sha, request, t, env), cpuinfo=envmod.cpuinfo_text(env),
                seed=request.seed, time_limit=t, runs=request.runs, version=env["packages"].get("ompl") or "",
                start=_dt.datetime.now(),
                properties=experiment_properties(sc, t))
            logs.append(write_atomic(out / "logs" / f"{key}_t{fmt_time(t)}.log", log_text(exp)))
    files: dict[str, object] = {"logs": logs}
    if logs:
        files["database"] = build_database(logs, out / "benchmark.db")
        files["tables"] = table_counts(files["database"])
    rows = summarize(records, keys, request.planners, request.times)
    n_ok = sum(1 for r in records if success(r))
    n_planner = sum(1 for r in records if r.get("planner_solved", r.get("solved")))
    solved = SOLVED_MEANING if request.timing else SOLVED_MEANING_UNTIMED
    pre = (f"{len(records)} runs ({n_ok} successful, {n_planner} solved by the planner) of {request.runs} seeds "
           f"({request.seed}...{request.seed + request.runs - 1}) x {len(request.planners)} planners x {len(keys)} "
           f"scenarios x {len(request.times)} budgets. Budget: time limit per segment for OMPL planners, per run for "
           f"the scenario-level planners. Success (solved): {solved}; planner solved: the planner returned an exact "
           f"path. Timing: {_timing_text(request)}. "
           f"Times: medians and quartiles of the successful runs' planning times. Lengths, margins: medians over "
           f"the successful runs (min/mean mu sampled densely along the path). Checks: validity checks the "
           f"planner reports (median over all runs). Host {env['host']}, {env['cpu']}, {env['cores']} cores; "
           f"{env.get('executor')}{_load_text(env)}.\n\nRegenerate (resumes; delete the directory to start over): "
           f"`{env.get('command') or command_line(request, out)}`")
    files["summary"] = write_summary(out, rows, f"Benchmark {title}", pre)
    files["figures"] = write_figures(out, records, keys, request.planners, request.times, success)
    from planner.bench.report_html import write_report_html

    files["report"] = write_report_html(out, (out / "summary.md").read_text(encoding="utf-8"), files["figures"])
    # of the last invocation that ran runs (docs/bench.md, "environment.json")
    write_atomic(out / "environment.json", json.dumps(environment_document(env), indent=1))
    return files
