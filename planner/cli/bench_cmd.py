"""``mcdpr bench``: every planner on every scenario for N seeds; OMPL logs, the Planner
Arena database, a summary table and figures under ``--out`` (see :mod:`planner.bench`).
Starting the same command again resumes: finished runs are kept and not repeated."""

from __future__ import annotations

import math

import sys
from pathlib import Path

from planner.errors import InputError


def register(sub) -> None:
    p = sub.add_parser("bench", help="benchmark planners across scenarios",
                       description="Run every planner on every scenario for --runs seeds (seed, seed+1, ...) at "
                       "each time budget; each run is stored as it finishes (start again to resume). Writes OMPL "
                       "benchmark logs, OMPL's SQLite database for Planner Arena (benchmark.db), summary.md/.csv, "
                       "figures/ and bench.json (request, seeds, environment) under --out.")
    p.add_argument("scenarios", nargs="*", metavar="SCENARIO",
                   help="scenario files or shipped names (default: mopick_test mopick_experiment mopick_iterative planar_2base)")
    p.add_argument("--planners", default="RRTConnect", metavar="A,B,...",
                   help="OMPL planner names and/or iterative, transcription, hybrid (default RRTConnect)")
    p.add_argument("--runs", type=int, default=10, metavar="N", help="seeds per planner and scenario (default 10)")
    p.add_argument("--time", default="5", metavar="S[,S2,...]",
                   help="time budget(s) [s]: per segment for OMPL planners, per run for the others (default 5)")
    p.add_argument("--seed", type=int, default=1, metavar="N", help="first seed (default 1)")
    p.add_argument("--objective", default="length", help="OMPL optimization objective: length, margin, both (default length)")
    p.add_argument("--workers", type=int, default=1, metavar="K", help="local worker processes (default 1: this process)")
    p.add_argument("--cluster", metavar="tcp://HOST:PORT", help="send the runs to this Dask scheduler instead")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory, e.g. results/bench/NAME")
    p.add_argument("--timing", default=None, choices=("toppra", "cubic", "ruckig", "none"),
                   help="time every solved path with this method and verify the trajectory as mcdpr plan --timing "
                   "does; a run counts as solved only when it passes (default toppra; none: paths not timed)")
    p.add_argument("--no-toppra", action="store_true", help="same as --timing none")
    p.add_argument("--save-paths", action="store_true", help="also write each run's path.json under DIR/paths")
    p.add_argument("--quiet", action="store_true", help="no progress line")
    p.set_defaults(func=run)


DEFAULT_SCENARIOS = ["mopick_test", "mopick_experiment", "mopick_iterative", "planar_2base"]


def parse_times(text: str) -> list[float]:
    try:
        vals = [float(x) for x in str(text).split(",") if x.strip()]
    except ValueError:
        raise InputError("--time", "", f"expected seconds like 5 or 1,5, got {text!r}") from None
    if not vals:
        raise InputError("--time", "", f"expected seconds like 5 or 1,5, got {text!r}")
    bad = [v for v in vals if not (math.isfinite(v) and v > 0)]
    if bad:
        raise InputError("--time", "", f"budgets must be finite numbers > 0 s, got {bad[0]}")
    return vals


def request_from_args(args):
    from planner.bench.spec import BenchRequest

    planners = [p.strip() for p in str(args.planners).split(",") if p.strip()]
    timing = getattr(args, "timing", None)
    if args.no_toppra and timing not in (None, "none"):
        raise InputError("--no-toppra", "", f"means --timing none, but --timing {timing} is given")
    timing = None if args.no_toppra or timing == "none" else (timing or "toppra")
    return BenchRequest(scenarios=list(args.scenarios) or list(DEFAULT_SCENARIOS), planners=planners,
                        runs=args.runs, times=parse_times(args.time), seed=args.seed, objective=args.objective,
                        timing=timing, save_paths=args.save_paths).validate()


def run(args) -> int:
    from planner.bench.executors import DaskExecutor, LocalExecutor, WorkerLost
    from planner.bench.runner import run_benchmark

    request = request_from_args(args)
    if args.cluster and args.workers != 1:
        raise InputError("--workers", "", "give either --workers (local processes) or --cluster, not both")
    executor = DaskExecutor(args.cluster) if args.cluster else LocalExecutor(args.workers)
    out = Path(args.out)
    try:
        res = run_benchmark(request, out, executor, progress=not args.quiet)
    except WorkerLost as exc:
        print(f"mcdpr bench: error: {exc}; finished runs are kept in {out}/runs, start the same command again to "
              f"resume", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"mcdpr bench: interrupted; finished runs are kept in {out}/runs, start the same command again to "
              f"resume", file=sys.stderr)
        return 130
    from planner.bench.summary import success

    ok = sum(1 for r in res.records if success(r))
    n_ids = len(request.run_specs())
    timed = "" if request.timing is None else f" (trajectory timed by {request.timing} and verified)"
    print(f"{len(res.records)} of {n_ids} runs stored in {out} ({res.executed} run now, {res.skipped} kept); "
          f"{ok} successful{timed}; wrote {out}/summary.md, {out}/benchmark.db, {out}/figures/")
    return 0
