"""How the costs grow with the size of the problem (issue 18 D4), each case against the
smallest one in the same run; a table and log-log figures in OUT (default results/scaling/).

* ``obstacles``: full validity checks per second (collision + cable lengths + capacity
  margin, called from OMPL's motion validator as the planners call it:
  ``scripts/bench_planning.py``'s edge walk) on ``mopick_test`` with N extra shelves (10,
  100, 1,000, 10,000) in rows around the robot's working area, the floor grown to hold
  them; the fitted exponent of checks/s against N says whether the broad phase keeps the
  cost flat (target: >= 50,000 checks/s at 1,000 obstacles). Each case is measured twice
  in the same run: with the broad phase's obstacle grid (as the planners run) and with its
  scan of every obstacle (the grid switched off, the broad phase before it), on the same
  edges, ``--repeats`` times taking turns (the best run of each; medians in scaling.json).
* ``bases``: capacity margin evaluations per second (batched, arrays in and out, and one
  call at a time through ``planner.margin``, whose Python shell builds the required wrench
  set on every call) for robots with 4 to 8 bases on a circle: ``point3`` (one cable per base,
  MoPICK's bases) and ``spatial6`` (two cables per base to a box platform).

* ``floor``: RRTConnect planning time (one payload-free segment, ``--seeds`` seeds, each
  with ``--floor-time`` seconds) on square warehouses of 10 to 100 m a side
  (:func:`square_warehouse`: rows of shelf units with 2.4 m aisles, cross aisles at both
  ends), from the first aisle's west end to the last aisle's east end; median time of the
  solved runs and the share solved, each path re-checked by the validity checker.

Transcription solve time against its step count is measured by
``scripts/bench_transcription_steps.py``.

``--parts`` runs some of the three (default all); the others' rows, commands and loads are
kept from OUT/scaling.json, and the table and figures are written from all three.

Usage: python scripts/bench_scaling.py [--out results/scaling] [--obstacles 10,100,1000,10000]
       [--bases 4,5,6,7,8] [--edges 2000] [--floors 10,20,40,70,100] [--seeds 3]
       [--floor-time 60] [--parts obstacles,bases,floors] [--repeats 3]
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import json
import math
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "scripts"))


def with_shelves(scenario, count: int, seed: int = 1):
    """``scenario`` with ``count`` more shelves (2.2 x 0.8 x 2.0 m boxes) in rows 3.2 m apart
    around its floor (outside it, so its start stays valid), the floor grown to hold them."""
    from planner.scenario.model import Box

    lo, hi = np.asarray(scenario.floor, dtype=float)
    rng = np.random.default_rng(seed)
    pitch_x, pitch_y = 2.6, 3.2
    boxes, ring = [], 0
    while len(boxes) < count:
        ring += 1
        # the ring of rows ring * 3.2 m beyond the original floor
        x0, y0 = lo[0] - ring * pitch_y, lo[1] - ring * pitch_y
        x1, y1 = hi[0] + ring * pitch_y, hi[1] + ring * pitch_y
        xs = np.arange(x0, x1, pitch_x)
        for y in (y0, y1):
            for x in xs:
                boxes.append((x, y))
        ys = np.arange(y0 + pitch_y, y1 - pitch_y + 1e-9, pitch_y)
        for x in (x0, x1):
            for y in ys:
                boxes.append((x, y))
    boxes = boxes[:count]
    rng.shuffle(boxes)
    obstacles = tuple(scenario.obstacles) + tuple(
        Box(f"shelf-{k}", np.array([x, y, 1.0]), np.array([2.2, 0.8, 2.0]), float(rng.choice([0.0, math.pi / 2])))
        for k, (x, y) in enumerate(boxes))
    pts = np.array(boxes) if boxes else np.zeros((0, 2))
    f_lo = np.minimum(lo, pts.min(axis=0) - 2.0) if len(pts) else lo
    f_hi = np.maximum(hi, pts.max(axis=0) + 2.0) if len(pts) else hi
    return dataclasses.replace(scenario, obstacles=obstacles, floor=np.array([f_lo, f_hi]))


@contextlib.contextmanager
def full_scan():
    """Collision worlds built inside scan every obstacle (no obstacle grid: the broad phase
    as it was before the grid)."""
    from planner.collision import broad_phase

    keep = broad_phase.INDEX_MIN_OBSTACLES
    broad_phase.INDEX_MIN_OBSTACLES = sys.maxsize
    try:
        yield
    finally:
        broad_phase.INDEX_MIN_OBSTACLES = keep


def _best_rate(runs: list[dict], kind: str) -> float:
    return max(r[kind]["checks_per_second"] for r in runs)


def _median_rate(runs: list[dict], kind: str) -> float:
    return statistics.median(r[kind]["checks_per_second"] for r in runs)


def obstacle_scaling(counts: list[int], edges: int, repeats: int = 1) -> list[dict]:
    """Each case ``repeats`` times with the grid and with every obstacle scanned, taking
    turns (ABBA); the rows give the best run of each (the least disturbed by other jobs on
    a shared machine; ``*_median`` and ``*_runs``: the median and every run)."""
    from bench_planning import edge_check_rate

    from planner.scenario import load_scenario

    from planner.planning.state_space import StateSpaceMap

    base = load_scenario("mopick_test")
    rows = []
    extent0 = StateSpaceMap(base).space.getMaximumExtent()
    for n in [0] + counts:
        sc = with_shelves(base, n)
        t0 = time.perf_counter()
        # the same spacing in metres as the smallest case (OMPL's resolution is a fraction of the extent)
        resolution = 0.005 * extent0 / StateSpaceMap(sc).space.getMaximumExtent()
        runs = {"grid": [], "scan": []}
        for k in range(repeats):
            for kind in (("grid", "scan") if k % 2 == 0 else ("scan", "grid")):
                with full_scan() if kind == "scan" else contextlib.nullcontext():
                    runs[kind].append(edge_check_rate(sc, edges=edges, resolution=resolution))
        valid = {r["full"]["valid_edges"] for rs in runs.values() for r in rs}
        assert len(valid) == 1, valid  # the same answers with and without the grid

        rows.append({"extra_obstacles": n, "obstacles": len(sc.obstacles), "floor_m": (sc.floor[1] - sc.floor[0]).tolist(),
                     "checks_per_second": _best_rate(runs["grid"], "full"),
                     "scan_checks_per_second": _best_rate(runs["scan"], "full"),
                     "trivial_checks_per_second": _best_rate(runs["grid"], "trivial"),
                     "checks_per_second_median": _median_rate(runs["grid"], "full"),
                     "scan_checks_per_second_median": _median_rate(runs["scan"], "full"),
                     "checks_per_second_runs": [r["full"]["checks_per_second"] for r in runs["grid"]],
                     "scan_checks_per_second_runs": [r["full"]["checks_per_second"] for r in runs["scan"]],
                     "valid_edges": valid.pop(), "seconds": time.perf_counter() - t0})
        print(f"[obstacles] {len(sc.obstacles):6d} obstacles: {rows[-1]['checks_per_second']:10.0f} checks/s "
              f"(every obstacle scanned {rows[-1]['scan_checks_per_second']:.0f}/s, "
              f"trivial checker {rows[-1]['trivial_checks_per_second']:.0f}/s)", flush=True)
    return rows


def square_warehouse(side: float):
    """A square warehouse ``side`` m a side for MoPICK (the shipped warehouse's shelf units,
    2.2 x 0.8 x 2 m, 2.6 m apart along rows 3.2 m apart: 2.4 m aisles; 3.5 m cross aisles at
    both ends), with mopick_test's robot parked at the first aisle's west end and one
    payload-free way-point at the last aisle's east end."""
    from planner.model.config import Configuration
    from planner.scenario import load_scenario
    from planner.scenario.model import Box, Waypoint

    base = load_scenario("warehouse")
    cross = 3.5
    rows_y = np.arange(0.4, side - 0.4 + 1e-9, 3.2)
    xs = np.arange(cross + 1.1, side - cross - 1.1 + 1e-9, 2.6)
    shelves = tuple(Box(f"shelf-{i}-{j}", np.array([x, y, 1.0]), np.array([2.2, 0.8, 2.0]))
                    for i, y in enumerate(rows_y) for j, x in enumerate(xs))
    aisles = (rows_y[:-1] + rows_y[1:]) / 2
    y0, y1 = float(aisles[0]), float(aisles[-1])
    offs = np.array([[0.8, 0.8], [-0.8, 0.8], [-0.8, -0.8], [0.8, -0.8]])
    c0 = np.array([cross / 2, y0])
    bases = np.c_[c0 + offs, np.zeros(4)]
    start = Configuration(np.array([c0[0], c0[1], 0.5]), bases)
    goal = Waypoint(np.array([side - cross / 2, y1, 0.5]), payload=0.0, action=None)
    return dataclasses.replace(base, name=f"square-{side:g}m", obstacles=shelves, start=start, waypoints=(goal,),
                               floor=np.array([[0.0, 0.0], [side, side]]), transcription=None)


def floor_scaling(sides: list[float], seeds: int, time_limit: float) -> list[dict]:
    """RRTConnect on :func:`square_warehouse` of each side, ``seeds`` seeds each."""
    from planner.planning.multi_segment import plan_scenario
    from planner.planning.path_check import PathChecker

    rows = []
    for side in sides:
        sc = square_warehouse(side)
        times, solved, failures = [], 0, []
        for seed in range(1, seeds + 1):
            t0 = time.perf_counter()
            path = plan_scenario(sc, "RRTConnect", time_limit, seed)
            dt = time.perf_counter() - t0
            why = path.reason if path.status != "exact" else PathChecker(sc).first_failure(path)
            ok = not why
            if ok:
                solved += 1
                times.append(dt)
            else:
                failures.append(why)
            print(f"[floor] {side:5.0f} m, seed {seed}: {'solved' if ok else 'not solved'} in {dt:.1f} s", flush=True)
        rows.append({"side_m": side, "obstacles": len(sc.obstacles), "seeds": seeds, "time_limit": time_limit,
                     "solved": solved, "median_time": statistics.median(times) if times else None,
                     "times": times, "failures": failures[:3]})
    return rows


def ring_robot(model: str, p: int):
    """A robot of ``p`` bases on a circle of radius 3 m: ``point3`` MoPICK bases with one cable
    each, or ``spatial6`` with two cables per base to a 0.6 x 0.36 x 0.2 m box platform."""
    from planner.model.loader import read_toml, robot_from_dict

    mopick = read_toml(ROOT / "environments" / "robots" / "mopick.toml")
    base = dict(mopick["bases"][0])
    raw = {"name": f"ring-{model}-{p}", "gravity": 9.81, "defaults": {"cable": dict(mopick["defaults"]["cable"])},
           "bases": [], "cables": []}
    if model == "point3":
        raw["platform"] = {"model": "point3", "mass": 1.0}
    else:
        raw["platform"] = {"model": "spatial6", "mass": 5.0, "com": [0.0, 0.0, 0.0], "inertia": [0.071, 0.167, 0.204],
                           "size": [0.6, 0.36, 0.2]}
        raw["defaults"]["cable"]["tension"] = [0.0, 45.0]
    for j in range(p):
        b = dict(base, name=f"B{j + 1}", mass=30.0 if model == "point3" else 150.0)
        raw["bases"].append(b)
        if model == "point3":
            raw["cables"].append({"name": f"c{j + 1}", "base": b["name"], "exit": [0.0, 0.0, 1.6], "anchor": [0.0, 0.0, 0.0]})
        else:
            a = 2 * math.pi * j / p
            for k, dz in enumerate((0.1, -0.1)):
                raw["cables"].append({"name": f"c{j + 1}{k + 1}", "base": b["name"], "exit": [0.0, 0.0, 2.4],
                                      "anchor": [0.3 * math.cos(a), 0.18 * math.sin(a), dz]})
    return robot_from_dict(raw, source=f"<ring {model} {p}>")


def base_scaling(counts: list[int], batch: int = 20000, singles: int = 2000) -> list[dict]:
    import planner
    from planner.model.config import Configuration

    rows = []
    for model in ("point3", "spatial6"):
        for p in counts:
            robot = ring_robot(model, p)
            rng = np.random.default_rng(p)
            ang = 2 * np.pi * np.arange(p) / p
            layout = np.stack([3 * np.cos(ang), 3 * np.sin(ang), ang + np.pi], axis=1)
            n_pose = 3 if model == "point3" else 6
            poses = np.zeros((batch, n_pose))
            poses[:, :2] = rng.uniform(-1.0, 1.0, (batch, 2))
            poses[:, 2] = rng.uniform(0.6, 1.2, batch)
            if model == "spatial6":
                poses[:, 3:] = rng.uniform(-0.1, 0.1, (batch, 3))
            bases = np.broadcast_to(layout, (batch, p, 3)).copy()
            planner.margin(robot, (poses[:100], bases[:100]))  # compile / load the kernels
            planner.margin(robot, Configuration(poses[0], layout))
            t0 = time.perf_counter()
            mu = planner.margin(robot, (poses, bases))
            t_batch = time.perf_counter() - t0
            times = []
            for k in range(singles):
                c = Configuration(poses[k], layout)
                t1 = time.perf_counter()
                planner.margin(robot, c)
                times.append(time.perf_counter() - t1)
            rows.append({"model": model, "bases": p, "cables": robot.m, "batch_per_second": batch / t_batch,
                         "single_us": 1e6 * statistics.median(times), "feasible_share": float(np.mean(mu >= 0))})
            print(f"[bases] {model} {p} bases, {robot.m} cables: {rows[-1]['batch_per_second']:10.0f}/s batched, "
                  f"{rows[-1]['single_us']:.1f} us single", flush=True)
    return rows


PARTS = ("obstacles", "bases", "floors")


def _commit() -> str | None:
    import subprocess

    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True,
                              timeout=10).stdout.strip() or None
    except (OSError, subprocess.SubprocessError):
        return None


def exponent(x, y) -> float:
    """Least-squares slope of log y against log x."""
    lx, ly = np.log(np.asarray(x, dtype=float)), np.log(np.asarray(y, dtype=float))
    if len(lx) < 2:
        return float("nan")
    return float(np.polyfit(lx, ly, 1)[0])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="results/scaling")
    ap.add_argument("--obstacles", default="10,100,1000,10000")
    ap.add_argument("--bases", default="4,5,6,7,8")
    ap.add_argument("--edges", type=int, default=2000)
    ap.add_argument("--repeats", type=int, default=3, help="runs of each obstacle case (the best is shown)")
    ap.add_argument("--floors", default="10,20,40,70,100")
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--floor-time", type=float, default=60.0)
    ap.add_argument("--parts", default="obstacles,bases,floors",
                    help="the parts to run (the others are kept from OUT/scaling.json)")
    args = ap.parse_args(argv)
    from planner.atomic import write_text_atomic
    from planner.collision.broad_phase import INDEX_MIN_OBSTACLES
    from planner.viz import pyplot

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    parts = [v for v in args.parts.split(",") if v]
    unknown = set(parts) - set(PARTS)
    if unknown:
        ap.error(f"unknown parts {sorted(unknown)} (choose from {', '.join(PARTS)})")
    old = json.loads((out / "scaling.json").read_text()) if (out / "scaling.json").exists() else {}
    command = "python scripts/bench_scaling.py " + " ".join(argv if argv is not None else sys.argv[1:])
    results, runs = {}, {}
    for part in PARTS:
        if part not in parts:
            if part not in old:
                ap.error(f"{out / 'scaling.json'} has no {part} rows to keep: run that part too")
            results[part] = old[part]
            runs[part] = old.get("runs", {}).get(part) or {"command": old.get("command"),
                                                            "load_average": old.get("load_average")}
            continue
        l0 = os.getloadavg()
        if part == "obstacles":
            results[part] = obstacle_scaling([int(v) for v in args.obstacles.split(",") if v], args.edges,
                                             args.repeats)
        elif part == "bases":
            results[part] = base_scaling([int(v) for v in args.bases.split(",") if v])
        else:
            results[part] = floor_scaling([float(v) for v in args.floors.split(",") if v], args.seeds, args.floor_time)
        runs[part] = {"command": command, "commit": _commit(), "load_average": [l0, os.getloadavg()]}
    obs, bas, flo = results["obstacles"], results["bases"], results["floors"]
    ref = obs[0]["checks_per_second"]
    with_extra = [r for r in obs if r["extra_obstacles"] > 0]
    e_obs = exponent([r["obstacles"] for r in with_extra], [r["checks_per_second"] for r in with_extra])
    e_b = {m: exponent([r["bases"] for r in bas if r["model"] == m], [1.0 / r["batch_per_second"] for r in bas
                                                                      if r["model"] == m]) for m in ("point3", "spatial6")}
    solved_floors = [r for r in flo if r["median_time"] is not None]
    e_f = exponent([r["side_m"] for r in solved_floors], [r["median_time"] for r in solved_floors])
    doc = {"runs": runs, "obstacles": obs, "bases": bas, "floors": flo,
           "exponents": {"checks_per_second_vs_obstacles": e_obs,
                         **{f"seconds_per_margin_vs_bases_{m}": v for m, v in e_b.items()},
                         "rrtconnect_seconds_vs_floor_side": e_f}}
    write_text_atomic(out / "scaling.json", json.dumps(doc, indent=1))
    lines = ["# Scaling", ""]
    for part in PARTS:
        run = runs[part]
        load = run.get("load_average") or [[float("nan")], [float("nan")]]
        at = f" at {run['commit']}" if run.get("commit") else ""
        lines.append(f"- {part}: `{run['command']}`{at}; load average {load[0][0]:.1f} at the start, "
                     f"{load[1][0]:.1f} at the end (2-core machine).")
    e_scan = None
    if all("scan_checks_per_second" in r for r in obs):
        e_scan = exponent([r["obstacles"] for r in with_extra], [r["scan_checks_per_second"] for r in with_extra])
        doc["exponents"]["scan_checks_per_second_vs_obstacles"] = e_scan
    write_text_atomic(out / "scaling.json", json.dumps(doc, indent=1))
    lines += ["", "## Validity checks against the number of obstacles (MoPICK, mopick_test plus shelves)", "",
              "Checks/s with the broad phase's obstacle grid (as the planners run; from "
              f"{INDEX_MIN_OBSTACLES} obstacles on) and, on the same edges in the same run, with its scan of "
              "every obstacle (the grid switched off: the broad phase before it); the best of "
              f"{len(obs[0].get('checks_per_second_runs', [0]))} runs each, taking turns (the least disturbed by "
              "other jobs; medians in scaling.json).", "",
              "| obstacles | floor [m] | checks/s | of the smallest case | every obstacle scanned [checks/s] | "
              "trivial checker [checks/s] |",
              "|---:|---|---:|---:|---:|---:|"]
    for r in obs:
        scan = f"{r['scan_checks_per_second']:.0f}" if "scan_checks_per_second" in r else "-"
        lines.append(f"| {r['obstacles']} | {r['floor_m'][0]:.0f} x {r['floor_m'][1]:.0f} | {r['checks_per_second']:.0f} | "
                     f"{r['checks_per_second'] / ref:.2f} | {scan} | {r['trivial_checks_per_second']:.0f} |")
    lines += ["", f"Fitted exponent of checks/s against the obstacle count (cases with shelves): {e_obs:+.3f} "
              "(0: flat)" + (f"; every obstacle scanned: {e_scan:+.3f}." if e_scan is not None else "."), "",
              "## Capacity margin against the number of bases", "",
              "| platform | bases | cables | batched [configurations/s] | single call [us] | feasible share |",
              "|---|---:|---:|---:|---:|---:|"]
    for r in bas:
        lines.append(f"| {r['model']} | {r['bases']} | {r['cables']} | {r['batch_per_second']:.0f} | "
                     f"{r['single_us']:.1f} | {r['feasible_share']:.2f} |")
    lines += ["", "Fitted exponents of the time per batched margin against the base count: " +
              ", ".join(f"{m} {v:+.2f}" for m, v in e_b.items()), "",
              "## RRTConnect against the floor size (square warehouse, one payload-free segment)", "",
              "| side [m] | shelf units | solved | median time of the solved [s] | budget [s] | first failure |",
              "|---:|---:|---:|---:|---:|---|"]
    for r in flo:
        med = "-" if r["median_time"] is None else f"{r['median_time']:.1f}"
        lines.append(f"| {r['side_m']:g} | {r['obstacles']} | {r['solved']}/{r['seeds']} | {med} | {r['time_limit']:g} | "
                     f"{(r['failures'][0][:120] if r['failures'] else '-')} |")
    lines += ["", f"Fitted exponent of the median planning time against the side (solved sizes): {e_f:+.2f}", ""]
    write_text_atomic(out / "scaling.md", "\n".join(lines))
    plt = pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(15, 4), layout="constrained")
    ax = axes[0]
    ax.loglog([r["obstacles"] for r in obs], [r["checks_per_second"] for r in obs], "o-",
              label="full validity check (obstacle grid)")
    if e_scan is not None:
        ax.loglog([r["obstacles"] for r in obs], [r["scan_checks_per_second"] for r in obs], "^-", color="tab:red",
                  label=f"every obstacle scanned (exponent {e_scan:+.2f})")
    ax.loglog([r["obstacles"] for r in obs], [r["trivial_checks_per_second"] for r in obs], "s--",
              label="trivial checker (OMPL's edge walk alone)")
    ax.axhline(50000, color="grey", lw=0.8, ls=":", label="target 50,000/s")
    ax.set_xlabel("obstacles in the scenario")
    ax.set_ylabel("states checked per second [1/s]")
    ax.set_title(f"Validity checks vs obstacles (exponent {e_obs:+.2f})")
    ax.legend(fontsize=8)
    ax = axes[1]
    for m, mk in (("point3", "o-"), ("spatial6", "s-")):
        rs = [r for r in bas if r["model"] == m]
        ax.loglog([r["bases"] for r in rs], [1e6 / r["batch_per_second"] for r in rs], mk, label=f"{m}, batched")
        ax.loglog([r["bases"] for r in rs], [r["single_us"] for r in rs], mk.replace("-", "--"), label=f"{m}, single call")
    counts = sorted({r["bases"] for r in bas})
    ax.set_xticks(counts, [str(c) for c in counts])
    ax.minorticks_off()
    ax.set_xlabel("bases (point3: 1 cable each; spatial6: 2 each)")
    ax.set_ylabel("time per capacity margin [us]")
    ax.set_title("Capacity margin vs bases")
    ax.legend(fontsize=8)
    ax = axes[2]
    ax.loglog([r["side_m"] for r in solved_floors], [r["median_time"] for r in solved_floors], "o-",
              label="median of the solved runs")
    for r in flo:
        ax.annotate(f"{r['solved']}/{r['seeds']}", (r["side_m"], r["median_time"] or r["time_limit"]), fontsize=8,
                    textcoords="offset points", xytext=(4, 4))
    ax.axhline(flo[0]["time_limit"] if flo else 60, color="grey", lw=0.8, ls=":", label="budget per run")
    ax.set_xticks([r["side_m"] for r in flo], [f"{r['side_m']:g}" for r in flo])
    ax.minorticks_off()
    ax.set_xlabel("warehouse side [m] (annotated: runs solved)")
    ax.set_ylabel("RRTConnect planning time [s]")
    ax.set_title(f"RRTConnect vs floor size (exponent {e_f:+.2f})")
    ax.legend(fontsize=8)
    fig.savefig(out / "scaling.png", dpi=110)
    plt.close(fig)
    print(f"written to {out}/ (scaling.md, scaling.json, scaling.png)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
