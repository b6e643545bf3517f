"""Benchmark RRTConnect on the MoPICK scenarios: success rate and median time over seeds
(whole scenario, way-point by way-point, a time limit per segment), plus the validity
check rate of OMPL with the full checker against a trivial checker in the same process.

Usage: python scripts/bench_planning.py [--seeds 20] [--time 10] [--out results/planning]
Writes OUT/bench.json and OUT/bench.md atomically.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

SCENARIOS = ("mopick_test", "mopick_experiment", "mopick_iterative")


def _atomic(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + f".tmp{os.getpid()}")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def check_rate(scenario, seconds: float = 3.0) -> dict:
    """States checked per second by OMPL (RRT growing toward a goal it can never reach,
    edges checked by OMPL's discrete motion validator, for ``seconds``) with the
    full checker and with ``lambda s: True``, on the same space."""
    import numba
    from ompl import geometric as og

    from planner.planning.goals import WaypointGoal
    from planner.planning.ompl_planner import seed_ompl

    class NeverGoal(WaypointGoal):
        def distanceGoal(self, state):
            return 1.0

    from planner.planning.state_space import StateSpaceMap
    from planner.planning.validity import ValidityChecker

    numba.set_num_threads(1)
    smap = StateSpaceMap(scenario)
    checker = ValidityChecker(scenario)
    out = {}
    for kind in ("full", "trivial"):
        seed_ompl(1)
        ss = og.SimpleSetup(smap.space)
        n = [0]
        if kind == "full":
            def valid(s):
                n[0] += 1
                v = smap.vector(s)
                return smap.in_bounds(v) and checker(smap.vector_to_config(v))
        else:
            def valid(s):
                n[0] += 1
                return True
        ss.setStateValidityChecker(valid)
        si = ss.getSpaceInformation()
        st = smap.alloc(scenario.start)
        ss.setStartState(st)
        goal = NeverGoal(si, smap, scenario.waypoints[0].platform, [smap.vector(st)])
        ss.setGoal(goal)
        ss.setPlanner(og.RRT(si))  # default discrete motion validator: every check is a state check
        t0 = time.perf_counter()
        ss.solve(seconds)
        dt = time.perf_counter() - t0
        out[kind] = n[0] / dt
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--time", type=float, default=10.0)
    ap.add_argument("--planner", default="RRTConnect")
    ap.add_argument("--out", default="results/planning")
    ap.add_argument("--scenarios", default=",".join(SCENARIOS))
    args = ap.parse_args(argv)
    from planner.planning.multi_segment import plan_scenario
    from planner.scenario import load_scenario

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    res = {"planner": args.planner, "seeds": args.seeds, "time_per_segment": args.time, "scenarios": {}}
    for name in args.scenarios.split(","):
        sc = load_scenario(name)
        runs = []
        for seed in range(1, args.seeds + 1):
            p = plan_scenario(sc, args.planner, args.time, seed)
            segs = p.extra.get("segments", [])
            rate = [s.get("checks_per_second") for s in segs if s.get("checks_per_second")]
            runs.append({"seed": seed, "ok": p.ok, "time": p.planning_time, "reason": p.reason,
                         "states": len(p.states), "checks_per_second": statistics.median(rate) if rate else None,
                         "segment_times": [s["time"] for s in segs]})
            print(f"{name} seed {seed}: {p.status} {p.planning_time:.2f} s {p.reason}", flush=True)
        ok = [r for r in runs if r["ok"]]
        res["scenarios"][name] = {
            "runs": runs, "success_rate": len(ok) / len(runs),
            "median_time": statistics.median([r["time"] for r in ok]) if ok else None,
            "max_time": max([r["time"] for r in ok]) if ok else None,
            "median_checks_per_second": statistics.median([r["checks_per_second"] for r in runs if r["checks_per_second"]] or [0]),
            "check_rate": check_rate(sc),
        }
        _atomic(out / "bench.json", json.dumps(res, indent=1))
    lines = [f"# {args.planner} on the MoPICK scenarios", "",
             f"{args.seeds} seeds, {args.time:g} s per segment, whole scenario planned way-point by way-point "
             "(time = total over segments, successful runs).", "",
             "| scenario | success | median time [s] | max time [s] | checks/s in planning (full, incl. edge samples) | OMPL checks/s full checker | OMPL checks/s trivial checker |",
             "|---|---|---|---|---|---|---|"]
    for name, r in res["scenarios"].items():
        mt = "-" if r["median_time"] is None else f"{r['median_time']:.2f}"
        xt = "-" if r["max_time"] is None else f"{r['max_time']:.2f}"
        lines.append(f"| {name} | {r['success_rate'] * 100:.0f}% | {mt} | {xt} | {r['median_checks_per_second']:.0f} | "
                     f"{r['check_rate']['full']:.0f} | {r['check_rate']['trivial']:.0f} |")
    fails = [(n, x["seed"], x["reason"]) for n, r in res["scenarios"].items() for x in r["runs"] if not x["ok"]]
    if fails:
        lines += ["", "Failures:", ""] + [f"- {n} seed {s}: {why}" for n, s, why in fails]
    _atomic(out / "bench.md", "\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
