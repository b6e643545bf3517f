"""Sequencing a shift, measured (issue 19 D6): a generated shift of N orders (default 20) in
the warehouse scenario and in seeded generated rooms (planner/rooms/), each run twice by
the job runner, once in the sequence the job chooses (CP-SAT on estimated durations,
refined by the real durations as the job runs: planner/jobs/refine.py) and once in the
written order; the real duration of the orders (planned, timed, verified)
against each other and against the estimate, with planning and wall times. Writes
OUT/summary.md, OUT/shift.csv, OUT/shift.json and OUT/shift.png (default results/shift/).

Scenes: ``warehouse`` (environments/scenarios/warehouse.toml; stations: its four station
tables A-D) and ``room-<seed>`` (a MoPICK room of ``planner.rooms.generate`` with five
way-points: the pick table, three free via points and the place table are the stations).
Orders: ``rng = numpy.random.default_rng([seed, scene])``; each order a pick and a place
station drawn without replacement, a mass uniform in 0.1-0.3 kg (rounded to 10 g); no
deadlines or priorities. Each run writes its job outputs to RUNS/<scene>-<variant>/ (default
runs/bench_shift, untracked) and resumes there when started again (the jobs' manifests).

Usage: python scripts/bench_shift.py [--orders 20] [--rooms 2] [--seed 1] [--time 10]
       [--budget 10] [--workers 1] [--out results/shift] [--runs runs/bench_shift]
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import io
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

VARIANTS = ("optimised", "written")


def scene_job(scene: str, orders: int, seed: int, index: int, budget: float, time_limit: float):
    """The job of ``scene`` (see the module docstring) with ``orders`` generated orders."""
    from planner.jobs.loader import load_job
    from planner.jobs.model import Job, Order, PlannerSettings, SequencingSettings, TimingSettings
    from planner.model.robot import frozen_array

    if scene == "warehouse":
        base = load_job("warehouse_orders")
        scenario, stations = base.scenario, dict(base.stations)
    else:
        from planner.rooms.generate import generate_rooms
        from planner.rooms.request import RoomRequest

        room = generate_rooms(RoomRequest("mopick", count=1, seed=int(scene.split("-")[1]), waypoints=5))[0]
        scenario = room.scenario
        stations = {f"S{k + 1}": frozen_array(wp.platform) for k, wp in enumerate(scenario.waypoints)}
    rng = np.random.default_rng([seed, index])
    names = sorted(stations)
    made = []
    for k in range(orders):
        a, b = rng.choice(len(names), 2, replace=False)
        made.append(Order(k, f"part-{k + 1:02d}", round(float(rng.uniform(0.1, 0.3)), 2), names[a], names[b]))
    return Job(f"shift-{scene}", scenario, (), PlannerSettings("RRTConnect", time_limit, seed,
               fallbacks=(("RRTConnect", 3 * time_limit),)), TimingSettings("toppra"), None,
               f"bench_shift:{scene}", tuple(made), stations, SequencingSettings(True, 1, None, budget))


@dataclasses.dataclass(frozen=True)
class Item:
    scene: str
    index: int
    variant: str
    orders: int
    seed: int
    budget: float
    time_limit: float
    runs: str


def run_item(item: Item, threads: int | None = None) -> dict:
    """Sequence and run one (scene, variant); its row."""
    from planner.bench.execute import set_threads
    from planner.jobs.runner import run_job
    from planner.jobs.shift import check_orders, plan_shift

    set_threads(threads)
    job = scene_job(item.scene, item.orders, item.seed, item.index, item.budget, item.time_limit)
    job = check_orders(job)
    t0 = time.perf_counter()
    planned = plan_shift(job, optimize=item.variant == "optimised")
    rep = run_job(planned, Path(item.runs) / f"{item.scene}-{item.variant}", progress=lambda line: None,
                  figures=False)
    tl = rep.timeline()
    tasks = rep.tasks
    return {"scene": item.scene, "variant": item.variant, "orders": item.orders, "tasks": len(tasks),
            "done": sum(t.status == "done" for t in tasks),
            "not_done": [f"{t.label}: {t.status}" for t in tasks if t.status != "done"],
            "not_done_reasons": [f"{t.label}: {t.status}: {t.reason}" for t in tasks if t.status != "done"],
            "estimate": planned.shift.estimate, "written_estimate": planned.shift.written_estimate,
            "real": tl["orders_duration"], "status": planned.shift.status, "solve_time": planned.shift.solve_time,
            "planning_time": sum(t.planning_time for t in tasks), "wall_time": time.perf_counter() - t0,
            "base_distance": sum(tl["base_distance"]), "initial_sequence": list(planned.shift.steps),
            "sequence": list(rep.shift.steps), "final_estimate": rep.shift.final_estimate,
            "executed_estimate": rep.shift.executed_estimate, "resolves": rep.shift.resolves,
            "resequenced": rep.shift.resequenced, "ratio": rep.shift.ratio}


def write_results(rows: list[dict], out: Path, args) -> None:
    from planner.atomic import save_figure_atomic, write_text_atomic
    from planner.viz import pyplot

    out.mkdir(parents=True, exist_ok=True)
    cols = ["scene", "variant", "orders", "tasks", "done", "estimate", "written_estimate", "real", "status",
            "solve_time", "planning_time", "wall_time", "base_distance", "executed_estimate", "final_estimate",
            "resolves", "resequenced", "ratio"]
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=cols, extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: (f"{v:.3f}" if isinstance(v, float) else v) for k, v in r.items()})
    write_text_atomic(out / "shift.csv", buf.getvalue())
    command = "python scripts/bench_shift.py " + " ".join(sys.argv[1:])
    write_text_atomic(out / "shift.json", json.dumps({"command": command.strip(), "rows": rows}, indent=1))
    scenes = list(dict.fromkeys(r["scene"] for r in rows))
    by = {(r["scene"], r["variant"]): r for r in rows}
    lines = ["# A shift's sequence, measured", "", f"`{command.strip()}` (issue 19 D6). {args.orders} orders per "
             "scene; each scene run twice by the job runner: in the sequence CP-SAT chose on the estimated "
             "durations, refined as the job runs (the real durations of the legs planned so far replace their "
             "estimates, the others are calibrated, and the rest of the shift is solved again when a leg changed "
             "by more than 25 %), and in the written order (not refined). Durations are the orders' tasks' real "
             "trajectory durations (planned by RRTConnect, a 3x longer RRTConnect as fallback, timed by toppra, "
             "verified), summed. Estimated (initial): the first sequence on the first estimate; estimated (final): "
             "the executed sequence on the final refined matrix.", "",
             "| scene | sequence | tasks done | estimated (initial) [s] | estimated (final) [s] | real [s] | "
             "real / estimated (initial) | re-solves (changed) | planning [s] | wall [s] | driven by the bases [m] |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for s in scenes:
        for v in VARIANTS:
            r = by.get((s, v))
            if r is None:
                continue
            ratio = r["real"] / r["estimate"] if r["estimate"] > 0 else float("nan")
            lines.append(f"| {s} | {v} ({r['status']}) | {r['done']}/{r['tasks']} | {r['estimate']:.1f} | "
                         f"{r['final_estimate']:.1f} | {r['real']:.1f} | {ratio:.2f} | {r['resolves']} "
                         f"({r['resequenced']}) | {r['planning_time']:.1f} | {r['wall_time']:.0f} | "
                         f"{r['base_distance']:.1f} |")
    lines += ["", "Optimised against written, per scene (real durations compare only when both runs did every "
              "task):", ""]
    for s in scenes:
        o, w_ = by.get((s, "optimised")), by.get((s, "written"))
        if o is None or w_ is None:
            continue
        both = o["done"] == o["tasks"] and w_["done"] == w_["tasks"]
        gain = 100 * (1 - o["real"] / w_["real"]) if w_["real"] > 0 else float("nan")
        lines.append(f"- {s}: estimated {o['estimate']:.1f} s vs {w_['estimate']:.1f} s written "
                     f"({100 * (1 - o['estimate'] / w_['estimate']):.0f} % shorter); real {o['real']:.1f} s vs "
                     f"{w_['real']:.1f} s ({gain:.0f} % shorter)" + ("" if both else
                     f"; NOT comparable: not every task done ({'; '.join(o['not_done'] + w_['not_done'])})"))
    lines += ["", "Sequences (initial, then executed when the refinement changed it):", ""]
    for s in scenes:
        r = by.get((s, "optimised"))
        if r is None:
            continue
        lines.append(f"- {s}: {' → '.join(r['initial_sequence'])}")
        if r["sequence"] != r["initial_sequence"]:
            lines.append(f"  - executed: {' → '.join(r['sequence'])}")
    write_text_atomic(out / "summary.md", "\n".join(lines) + "\n")
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(2.2 + 1.8 * len(scenes), 4))
    x = np.arange(len(scenes))
    bars = [("optimised", "estimate", "#9ec5f0", "optimised: estimated"), ("optimised", "real", "#3b7dd8",
            "optimised: real"), ("written", "estimate", "#f5c08a", "written: estimated"),
            ("written", "real", "#e07b1a", "written: real")]
    for k, (v, key, colour, label) in enumerate(bars):
        vals = [by[(s, v)][key] if (s, v) in by else np.nan for s in scenes]
        ax.bar(x + (k - 1.5) * 0.2, vals, 0.2, color=colour, label=label)
    ax.set_xticks(x, scenes)
    ax.set_ylabel("orders' duration [s]")
    ax.set_title(f"{args.orders}-order shifts: chosen sequence vs written order", fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    save_figure_atomic(fig, out / "shift.png", dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--orders", type=int, default=20)
    ap.add_argument("--rooms", type=int, default=2, help="generated rooms (seeds SEED .. SEED + ROOMS - 1)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--time", type=float, default=10.0, help="RRTConnect's time per task [s] (fallback: 3x)")
    ap.add_argument("--budget", type=float, default=10.0, help="CP-SAT's deterministic time budget")
    ap.add_argument("--workers", type=int, default=1, help="local worker processes")
    ap.add_argument("--no-warehouse", action="store_true")
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "shift")
    ap.add_argument("--runs", type=Path, default=Path("runs") / "bench_shift")
    args = ap.parse_args(argv)
    from planner.bench.executors import LocalExecutor

    scenes = ([] if args.no_warehouse else ["warehouse"]) + [f"room-{args.seed + k}" for k in range(args.rooms)]
    items = [Item(s, i, v, args.orders, args.seed, args.budget, args.time, str(args.runs.resolve()))
             for i, s in enumerate(scenes) for v in VARIANTS]
    rows = []
    t0 = time.perf_counter()
    for k, (item, row) in enumerate(LocalExecutor(args.workers).map_unordered(run_item, items), start=1):
        rows.append(row)
        print(f"[{k}/{len(items)}] {item.scene} {item.variant}: {row['done']}/{row['tasks']} tasks done, orders "
              f"estimated {row['estimate']:.1f} s, real {row['real']:.1f} s, planning {row['planning_time']:.1f} s "
              f"({time.perf_counter() - t0:.0f} s so far)", flush=True)
    order = {(it.scene, it.variant): k for k, it in enumerate(items)}
    rows.sort(key=lambda r: order[(r["scene"], r["variant"])])
    write_results(rows, args.out, args)
    print(f"wrote {args.out}/summary.md, shift.csv, shift.json, shift.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
