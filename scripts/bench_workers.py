"""Speed of the benchmark executors, measured in one run of this script:

1. the same benchmark (2 scenarios x 3 planners x 10 seeds) with one worker (runs in this
   process, as ``mcdpr bench`` does by default) and with two local worker processes
   (``--workers 2``; process start-up included); target: two workers <= 0.6 x one
   worker's wall time. Runs of planners that stop at their first solution (RRTConnect)
   must give identical results on both.
2. the Dask path's overhead per run on a ``distributed.LocalCluster`` with one worker
   process: each run submitted alone and waited for, overhead = round trip - the run's
   own wall time in the worker (median and mean over the runs; a warm-up run first), and
   the same batched (all runs at once: (total wall - sum of run wall times) / runs);
   target < 50 ms per run.

Usage: python scripts/bench_workers.py [--runs 10] [--time 1] [--out results/bench_workers]
Writes OUT/bench_workers.json and OUT/bench_workers.md atomically (the run records of each
executor go to temporary directories).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

SCENARIOS = ["mopick_test", "planar_2base"]
#: one planner of each kind: first-solution (RRTConnect), anytime that uses its whole budget
#: (RRTstar), and CPU-bound with numba-parallel batches (iterative: in one process it already
#: uses both cores in part, so it gains less from two worker processes of one thread each)
PLANNERS = ["RRTConnect", "RRTstar", "iterative"]
DETERMINISTIC = ("RRTConnect",)


def timed_benchmark(request, executor, out: Path) -> tuple[float, list[dict]]:
    from planner.bench import run_benchmark

    t0 = time.perf_counter()
    res = run_benchmark(request, out, executor, progress=False, report=False)
    return time.perf_counter() - t0, res.records


def _spin(n: int) -> float:
    t0 = time.perf_counter()
    x = 0
    for i in range(n):
        x += i
    return time.perf_counter() - t0


def parallel_capacity(n: int = 6_000_000) -> dict:
    """How many cores this script actually gets now: the same pure-Python loop alone and
    in two processes at once (other work on the machine shows as a ratio below 2)."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as pool:
        list(pool.map(_spin, [1000, 1000]))  # start both workers
        alone = pool.submit(_spin, n).result()
        both = max(pool.map(_spin, [n, n]))
    return {"one_process_s": alone, "two_processes_s": both, "effective_cores": 2 * alone / both}


def dask_overhead(runs: int, time_budget: float) -> dict:
    import distributed

    from planner.bench import BenchRequest, execute_run

    specs = BenchRequest(["planar_2base"], ["RRTConnect"], runs=runs + 1, times=[time_budget],
                         toppra=False).run_specs()
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None,
                                  silence_logs=40) as cluster, distributed.Client(cluster) as client:
        client.submit(execute_run, specs[0], threads=1, pure=False).result()  # warm-up: imports, kernels
        seq = []
        for s in specs[1:]:
            t0 = time.perf_counter()
            rec = client.submit(execute_run, s, threads=1, pure=False).result()
            seq.append(time.perf_counter() - t0 - rec["wall_time"])
        t0 = time.perf_counter()
        recs = client.gather(client.map(execute_run, specs[1:], threads=1, pure=False))
        batch = (time.perf_counter() - t0 - sum(r["wall_time"] for r in recs)) / len(recs)
    return {"runs": runs, "sequential_median_s": statistics.median(seq), "sequential_mean_s": statistics.mean(seq),
            "sequential_max_s": max(seq), "batched_per_run_s": batch,
            "run_wall_median_s": statistics.median(r["wall_time"] for r in recs)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=10)
    ap.add_argument("--time", type=float, default=1.0, help="time budget [s] (per segment for OMPL planners)")
    ap.add_argument("--out", default="results/bench_workers")
    args = ap.parse_args(argv)

    from planner.bench import BenchRequest, LocalExecutor, comparable
    from planner.bench.environment import environment
    from planner.atomic import write_text_atomic as write_atomic

    from planner.bench.environment import load_average

    request = BenchRequest(SCENARIOS, PLANNERS, runs=args.runs, times=[args.time], toppra=False)
    n = len(request.run_specs())
    cap0, load0 = parallel_capacity(), load_average()
    print(f"effective cores now: {cap0['effective_cores']:.2f}; load average {load0}", file=sys.stderr)
    with tempfile.TemporaryDirectory() as tmp:
        t1, rec1 = timed_benchmark(request, LocalExecutor(1), Path(tmp) / "w1")
        print(f"1 worker: {n} runs in {t1:.1f} s", file=sys.stderr)
        t2, rec2 = timed_benchmark(request, LocalExecutor(2), Path(tmp) / "w2")
        print(f"2 workers: {n} runs in {t2:.1f} s ({t2 / t1:.2f} of 1 worker)", file=sys.stderr)
    by1 = {r["id"]: r for r in rec1}
    by2 = {r["id"]: r for r in rec2}
    det = [k for k in by1 if by1[k]["planner"] in DETERMINISTIC]
    same = sum(comparable(by1[k]) == comparable(by2[k]) for k in det)
    cap1, load1 = parallel_capacity(), load_average()
    oh = dask_overhead(20, 0.5)
    print(f"Dask overhead per run: {1000 * oh['sequential_median_s']:.1f} ms (median, one at a time), "
          f"{1000 * oh['batched_per_run_s']:.1f} ms (batched)", file=sys.stderr)

    def per_planner(recs):
        return {p: round(sum(r["wall_time"] for r in recs if r["planner"] == p), 2) for p in PLANNERS}

    solved = {w: sum(1 for r in recs if r["solved"] and r["verified"]) for w, recs in (("1", rec1), ("2", rec2))}
    serial_work = sum(r["wall_time"] for r in rec1)
    result = {
        "benchmark": {"scenarios": SCENARIOS, "planners": PLANNERS, "runs": args.runs, "time_budget": args.time,
                      "total_runs": n},
        "one_worker_s": t1, "two_workers_s": t2, "ratio": t2 / t1, "target_ratio": 0.6,
        "ratio_ok": t2 / t1 <= 0.6, "sum_of_run_wall_times_one_worker_s": serial_work,
        "successful_runs": solved,
        "run_wall_time_sum_by_planner_s": {"one_worker": per_planner(rec1), "two_workers": per_planner(rec2)}, "deterministic_runs_compared": len(det), "deterministic_runs_identical": same,
        "effective_cores_before": cap0, "effective_cores_after": cap1, "load_average_before": load0,
        "load_average_after": load1,
        "dask_overhead": oh, "target_overhead_s": 0.05, "overhead_ok": oh["sequential_median_s"] < 0.05,
        "environment": environment("this script"),
        "command": "python scripts/bench_workers.py " + " ".join(argv if argv is not None else sys.argv[1:]),
    }
    out = Path(args.out)
    write_atomic(out / "bench_workers.json", json.dumps(result, indent=1))
    md = [
        "# Benchmark executors: one worker, two workers, Dask overhead", "",
        f"{n} runs: {', '.join(SCENARIOS)} x {', '.join(PLANNERS)} x {args.runs} seeds, time budget {args.time:g} s "
        f"(per segment for OMPL planners). Host: {result['environment']['cpu']}, {result['environment']['cores']} cores.",
        "",
        "| what | measured | target |", "|---|---|---|",
        f"| 1 worker (in process) | {t1:.1f} s | |",
        f"| 2 local worker processes (start-up included) | {t2:.1f} s = {t2 / t1:.2f} x 1 worker | <= 0.6 x "
        f"({'met' if result['ratio_ok'] else 'NOT met'}) |",
        f"| RRTConnect runs identical on 1 and 2 workers | {same} of {len(det)} | all |",
        f"| Dask overhead per run, one at a time (median / mean / max) | {1000 * oh['sequential_median_s']:.1f} / "
        f"{1000 * oh['sequential_mean_s']:.1f} / {1000 * oh['sequential_max_s']:.1f} ms | < 50 ms "
        f"({'met' if result['overhead_ok'] else 'NOT met'}) |",
        f"| Dask overhead per run, {oh['runs']} runs batched | {1000 * oh['batched_per_run_s']:.1f} ms | |",
        "",
        "Summed run wall times per planner [s] (1 worker / 2 workers): " + ", ".join(
            f"{p} {per_planner(rec1)[p]:.1f} / {per_planner(rec2)[p]:.1f}" for p in PLANNERS)
        + ". A run takes longer in a worker process than in the single process when it parallelises "
          "internally (numba threads: one per worker process with two workers, both cores in one process) or "
          "when other work shares the cores.",
        "",
        f"Effective cores (two pure-Python processes at once against one) before / after the two benchmarks: "
        f"{cap0['effective_cores']:.2f} / {cap1['effective_cores']:.2f}; load average {load0} / {load1} (other work "
        f"on the machine takes cores from the two-worker run).",
        "",
        f"Successful runs: {solved['1']} (1 worker), {solved['2']} (2 workers) of {n}. The Dask overhead is measured "
        f"on a LocalCluster with one worker process with RRTConnect on planar_2base (run wall time median "
        f"{1000 * oh['run_wall_median_s']:.0f} ms): round trip minus the run's own wall time in the worker.",
        "", f"Regenerate: `{result['command'].strip()}`", "",
    ]
    write_atomic(out / "bench_workers.md", "\n".join(md))
    print(f"wrote {out}/bench_workers.json and {out}/bench_workers.md")
    return 0 if result["ratio_ok"] and result["overhead_ok"] and same == len(det) else 1


if __name__ == "__main__":
    raise SystemExit(main())
