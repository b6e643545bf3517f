"""Robustness benchmark (issue 13): every planner on rooms the project did not tune for.

Generates ``--rooms`` certified rooms for ``--robot`` (``planner.rooms``, seeds
``--seed`` .. ``--seed + rooms - 1``), then runs the OMPL planners (``--ompl``, budget
``--ompl-time`` s per segment) and the scenario-level planners (``--scenario-planners``,
``--scenario-time`` s) on each with ``mcdpr bench``'s runner (one seed per room, paths kept,
toppra timing of every success). A run is a success when the planner returns a path and
the benchmark's independent re-check accepts it (``verified``); with the timing columns,
when its timed trajectory also passes ``mcdpr verify``'s checks.

A room counts as solvable when some planner solves it; rooms no planner solves get a
generous RRTConnect run (``--generous`` s per segment, 3 seeds); rooms it does not solve
either are reported as not shown solvable, with the reasons, and left out of the rates.

Metrics per run (as MotionBenchMaker and Bench-MR report them): planning time, platform
and base path length, smoothness (Bench-MR's angle-over-length of the platform path:
the sum of its turning angles over its length, rad/m), clearance (least FCL distance
between robot and real obstacles at the states and edge midpoints, m), least capacity
margin (dense re-evaluation, N).

Usage: python scripts/bench_robustness.py [--rooms 50] [--workers 2] [--out results/robustness]
Re-running continues: stored runs of unchanged room files are kept (``--fresh`` starts over).
Writes OUT/rooms/ (the rooms and rooms.json), OUT/bench/ (the runs), OUT/runs.csv,
OUT/summary.md, OUT/summary.json, OUT/robustness.png.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import shutil
import statistics
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

OMPL = ("RRTConnect", "RRTstar", "BITstar")
SCENARIO_LEVEL = ("iterative", "transcription", "hybrid")


def smoothness(platform: np.ndarray) -> float | None:
    """Angle over length [rad/m] of a polyline (k, d) (Bench-MR's AOL): the sum of the
    turning angles between consecutive non-degenerate edges over the total length."""
    d = np.diff(np.asarray(platform, dtype=float), axis=0)
    n = np.linalg.norm(d, axis=1)
    d = d[n > 1e-9]
    n = n[n > 1e-9]
    if len(n) == 0:
        return None
    u = d / n[:, None]
    cos = np.clip(np.sum(u[1:] * u[:-1], axis=1), -1.0, 1.0)
    return float(np.sum(np.arccos(cos)) / np.sum(n))


def clearance(scenario, path) -> float | None:
    """Least distance [m] between the robot and the real obstacles at the path's states
    and edge midpoints (FCL)."""
    from planner.collision.world import CollisionWorld
    from planner.model.config import Configuration
    from planner.planning.validity import interpolate

    world = CollisionWorld(scenario.robot, scenario.obstacles, 0.0, 0.0)
    configs = [Configuration(s.platform, s.bases) for s in path.states]
    best = min(world.obstacle_distance(c) for c in configs)
    for c0, c1 in zip(configs[:-1], configs[1:]):
        P, B = interpolate(c0, c1, np.array([0.5]))
        best = min(best, world.obstacle_distance(Configuration(P[0], B[0])))
    return float(best)


def run_group(rooms: list[Path], planners: list[str], budget: float, out: Path, workers: int, runs: int = 1) -> list[dict]:
    from planner.bench.executors import LocalExecutor
    from planner.bench.runner import run_benchmark
    from planner.bench.spec import BenchRequest

    if not planners or not rooms:
        return []
    req = BenchRequest(scenarios=[str(r) for r in rooms], planners=planners, runs=runs, times=[budget], seed=1,
                       timing="toppra", save_paths=True)
    outcome = run_benchmark(req, out, LocalExecutor(workers), progress=True, report=False)
    return outcome.records


def success(rec: dict) -> bool:
    """The planner returned a path and the benchmark's independent re-check accepted it
    (before timing)."""
    return bool(rec.get("planner_solved", rec.get("solved"))) and rec.get("verified") is True


def timed_ok(rec: dict) -> bool | None:
    """Whether a success's toppra trajectory passed verification (None: not a success)."""
    if not success(rec):
        return None
    return bool(rec.get("trajectory_verified"))


def _load() -> str:
    import os

    try:
        return ", ".join(f"{v:.1f}" for v in os.getloadavg())
    except OSError:
        return "unknown"


def _median(values):
    vals = [v for v in values if v is not None]
    return statistics.median(vals) if vals else None


def _f(v, fmt=".3g"):
    return "-" if v is None else format(v, fmt)


def add_path_metrics(out: Path, rec: dict, scenarios: dict) -> None:
    from planner.planning.path import load_path

    if not success(rec) or not rec.get("path_file") or "smoothness" in rec:
        return
    path = load_path(out / rec["path_file"])
    sc = scenarios[rec["scenario"]]
    rec["smoothness"] = smoothness(np.array([s.platform for s in path.states]))
    rec["clearance"] = clearance(sc, path)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rooms", type=int, default=50)
    ap.add_argument("--seed", type=int, default=1, help="seed of the first room")
    ap.add_argument("--robot", default="mopick")
    ap.add_argument("--ompl", default=",".join(OMPL), help="OMPL planners (comma-separated; '' for none)")
    ap.add_argument("--scenario-planners", default=",".join(SCENARIO_LEVEL), help="scenario-level planners")
    ap.add_argument("--ompl-time", type=float, default=10.0, help="s per segment")
    ap.add_argument("--scenario-time", type=float, default=60.0, help="s per scenario")
    ap.add_argument("--generous", type=float, default=60.0, help="s per segment of the solvability runs")
    ap.add_argument("--scenario-rooms", type=int, default=None,
                    help="run the scenario-level planners on the first N rooms only (default: all)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default="results/robustness")
    ap.add_argument("--fresh", action="store_true", help="discard stored runs")
    args = ap.parse_args(argv)

    from planner.atomic import save_figure_atomic, write_text_atomic
    from planner.rooms import RoomRequest, generate_rooms, write_rooms
    from planner.scenario import load_scenario

    out = Path(args.out)
    if args.fresh and (out / "bench").exists():
        shutil.rmtree(out / "bench")
    t0 = time.perf_counter()
    rooms = generate_rooms(RoomRequest(args.robot, count=args.rooms, seed=args.seed),
                           progress=lambda i, n, r: print(f"room {i}/{n}: {r.name}", file=sys.stderr, flush=True)
                           if i % 10 == 0 or i == n else None)
    files = write_rooms(rooms, out / "rooms", f"scripts/bench_robustness.py --robot {args.robot} --seed {args.seed}",
                        overwrite=True, extra={"robot": args.robot, "count": args.rooms, "seed": args.seed})[:-1]
    gen_time = time.perf_counter() - t0
    ompl = [p for p in args.ompl.split(",") if p]
    scen = [p for p in args.scenario_planners.split(",") if p]
    records = run_group(files, ompl, args.ompl_time, out / "bench" / "ompl", args.workers)
    scen_files = files[:args.scenario_rooms] if args.scenario_rooms else files
    records += run_group(scen_files, scen, args.scenario_time, out / "bench" / "scenario", args.workers)
    solved_rooms = {r["scenario"] for r in records if success(r)}
    unsolved = [f for f in files if f.stem not in solved_rooms]
    generous = run_group(unsolved, ["RRTConnect"], args.generous, out / "bench" / "generous", args.workers, runs=3)
    solvable = solved_rooms | {r["scenario"] for r in generous if success(r)}
    not_shown = {f.stem: [r.get("reason", "")[:200] for r in generous if r["scenario"] == f.stem]
                 for f in unsolved if f.stem not in solvable}

    scenarios = {f.stem: load_scenario(f) for f in files}
    for rec in records:
        sub = "ompl" if rec["planner"] in ompl else "scenario"
        add_path_metrics(out / "bench" / sub, rec, scenarios)

    keys = [f.stem for f in files]
    rows = []
    for planner in ompl + scen:
        recs = [r for r in records if r["planner"] == planner and r["scenario"] in solvable]
        n_rooms = len({r["scenario"] for r in records if r["planner"] == planner})
        ok = [r for r in recs if success(r)]
        timed = [timed_ok(r) for r in ok]
        fails = Counter(f"{r.get('failure')}: {(r.get('reason') or r.get('verify_problem') or '')[:90]}"
                        for r in recs if not success(r))
        fails.update(f"timing/verification: {r.get('trajectory_failure')}: {(r.get('trajectory_problem') or '')[:90]}"
                     for r in recs if timed_ok(r) is False)
        rows.append({
            "planner": planner, "budget_s": args.ompl_time if planner in ompl else args.scenario_time,
            "budget_per": "segment" if planner in ompl else "scenario",
            "rooms": len(recs), "rooms_run": n_rooms, "solved": len(ok), "rate": len(ok) / len(recs) if recs else None,
            "planner_says_solved": sum(1 for r in recs if r.get("planner_solved", r.get("solved"))),
            "timed_verified": sum(1 for t in timed if t), "timed_failed": sum(1 for t in timed if t is False),
            "median_time_s": _median(r["planning_time"] for r in ok),
            "median_platform_length_m": _median(r["platform_length"] for r in ok),
            "median_bases_length_m": _median(r["bases_length"] for r in ok),
            "median_smoothness_rad_per_m": _median(r.get("smoothness") for r in ok),
            "median_clearance_m": _median(r.get("clearance") for r in ok),
            "median_least_margin_N": _median(r["margin_min"] for r in ok),
            "failures": fails.most_common(4),
        })

    runs_csv = io.StringIO()
    cols = ["scenario", "planner", "solved", "verified", "planning_time", "platform_length", "bases_length",
            "smoothness", "clearance", "margin_min", "trajectory_duration", "trajectory_verified", "trajectory_problem",
            "failure", "reason"]
    w = csv.writer(runs_csv)
    w.writerow(cols)
    for r in sorted(records, key=lambda r: (r["scenario"], r["planner"])):
        w.writerow([r.get(c) if not isinstance(r.get(c), float) else f"{r[c]:.6g}" for c in cols])
    write_text_atomic(out / "runs.csv", runs_csv.getvalue())

    diff = {r.name: r.difficulty.as_dict() for r in rooms}
    summary = {"robot": args.robot, "rooms": len(keys), "solvable": len(solvable), "not_shown_solvable": not_shown,
               "generation_time_s": gen_time, "ompl_time_per_segment_s": args.ompl_time,
               "scenario_time_s": args.scenario_time, "generous_time_per_segment_s": args.generous,
               "workers": args.workers, "planners": rows,
               "difficulty_medians": {k: _median(d[k] for d in diff.values()) for k in next(iter(diff.values()))}}
    write_text_atomic(out / "summary.json", json.dumps(summary, indent=1, default=str) + "\n")

    lines = [f"# Robustness: {len(keys)} generated rooms ({args.robot})", "",
             f"Command: `python scripts/bench_robustness.py --rooms {args.rooms} --seed {args.seed} --robot {args.robot} "
             f"--workers {args.workers}" + (f" --scenario-rooms {args.scenario_rooms}" if args.scenario_rooms else "")
             + f"` ({args.workers} workers on this machine; load average {_load()}). Rooms: `{out / 'rooms'}` "
             f"(rooms.json has each room's seed and difficulty). Budgets: OMPL planners {args.ompl_time:g} s per segment, "
             f"scenario-level planners {args.scenario_time:g} s per scenario"
             + (f" on the first {args.scenario_rooms} rooms" if args.scenario_rooms else "") + ", one seed per room.", "",
             f"Solvable rooms (solved by some planner, or by RRTConnect with {args.generous:g} s per segment and 3 seeds): "
             f"**{len(solvable)} of {len(keys)}**. Rates are over the solvable rooms. A success is a path the "
             "benchmark's independent re-check accepts; 'timed + verified' counts successes whose toppra "
             "trajectory also passes verification.", "",
             "| planner | budget | solved | rate | planner said solved | timed + verified | timing failed | median time [s] | "
             "platform length [m] | bases length [m] | smoothness [rad/m] | clearance [m] | least margin [N] |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['planner']} | {r['budget_s']:g} s/{r['budget_per']} | {r['solved']}/{r['rooms']} | "
                     f"{_f(100 * r['rate'] if r['rate'] is not None else None, '.0f')} % | {r['planner_says_solved']} | "
                     f"{r['timed_verified']} | {r['timed_failed']} | {_f(r['median_time_s'])} | "
                     f"{_f(r['median_platform_length_m'])} | {_f(r['median_bases_length_m'])} | "
                     f"{_f(r['median_smoothness_rad_per_m'])} | {_f(r['median_clearance_m'])} | "
                     f"{_f(r['median_least_margin_N'])} |")
    lines += ["", "## Failures (most common per planner)", ""]
    for r in rows:
        if r["failures"]:
            lines.append(f"- **{r['planner']}**: " + "; ".join(f"{k} ({n}x)" for k, n in r["failures"]))
    lines += ["", "## Rooms not shown solvable", ""]
    lines += [f"- {k}: {'; '.join(v) or 'no run'}" for k, v in not_shown.items()] or ["none"]
    dm = summary["difficulty_medians"]
    lines += ["", f"Room difficulty (medians): {dm['obstacles']:g} obstacles, free floor {100 * dm['free_area']:.0f} %, "
              f"least certified margin {dm['least_margin']:.3g} N, {dm['blocked_segments']:g} blocked segments, "
              f"straight path {dm['path_length']:.3g} m. Generation took {gen_time:.1f} s.", ""]
    write_text_atomic(out / "summary.md", "\n".join(lines))

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.2))
    names = [r["planner"] for r in rows]
    rates = [100 * (r["rate"] or 0) for r in rows]
    timed = [100 * r["timed_verified"] / r["rooms"] if r["rooms"] else 0 for r in rows]
    x = np.arange(len(names))
    a1.bar(x - 0.2, rates, 0.4, label="path verified")
    a1.bar(x + 0.2, timed, 0.4, label="timed (toppra) and verified")
    a1.set_xticks(x, names, rotation=20)
    a1.set_ylabel("rooms solved [%]")
    a1.set_ylim(0, 105)
    a1.set_title(f"Success on {len(solvable)} solvable generated rooms"
                 + (f"\n(scenario-level planners: the first {args.scenario_rooms})" if args.scenario_rooms else ""),
                 fontsize=10)
    a1.legend(loc="upper center", fontsize=8, bbox_to_anchor=(0.5, -0.18), ncol=2)
    for planner in names:
        ts = sorted(r["planning_time"] for r in records if r["planner"] == planner and r["scenario"] in solvable
                    and success(r))
        n = max(1, sum(1 for r in records if r["planner"] == planner and r["scenario"] in solvable))
        if ts:
            a2.step([0] + ts, [0] + [100 * (i + 1) / n for i in range(len(ts))], where="post", label=planner)
    a2.set_xscale("symlog", linthresh=1.0)
    a2.set_xlabel("planning time [s] (whole scenario)")
    a2.set_ylabel("rooms solved within [%]")
    a2.set_ylim(0, 105)
    a2.set_title("Solved within a time")
    a2.legend(fontsize=8)
    fig.tight_layout()
    save_figure_atomic(fig, out / "robustness.png", dpi=110)
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
