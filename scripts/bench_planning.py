"""Benchmark RRTConnect on the MoPICK scenarios: success rate and median time over seeds
(whole scenario, way-point by way-point, a time limit per segment), plus the validity
check rate of OMPL with the full checker against a trivial checker in the same process.

Usage: python scripts/bench_planning.py [--seeds 20] [--time 10] [--out results/planning]
Writes OUT/bench.json and OUT/bench.md atomically.
"""

from __future__ import annotations

import argparse
from planner.atomic import write_text_atomic
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

SCENARIOS = ("mopick_test", "mopick_experiment", "mopick_iterative")


def _valid_fns(smap, checker, counter):
    from planner.planning.compiled_check import CompiledCheck

    compiled = CompiledCheck(smap, checker)

    def full(s):
        counter[0] += 1
        return compiled.vector(smap.vector(s))

    def trivial(s):
        counter[0] += 1
        return True

    return {"full": full, "trivial": trivial}


def edge_check_rate(scenario, edges: int = 3000, spread: float = 0.6, resolution: float = 0.005) -> dict:
    """States checked per second when OMPL's own DiscreteMotionValidator (C++) walks
    ``edges`` random edges and calls the Python checker for every state along them: each
    edge joins a state near the scenario's start (coordinates perturbed by up to
    ``spread``) to another such state. The full checker stops an edge at its first invalid
    state, the trivial checker (``lambda s: True``) checks every state; both see the same
    edges in the same process. The per-edge Python call to ``checkMotion`` is included."""
    import numba
    from ompl import geometric as og

    from planner.planning.state_space import StateSpaceMap
    from planner.planning.validity import ValidityChecker

    numba.set_num_threads(1)
    smap = StateSpaceMap(scenario)
    checker = ValidityChecker(scenario)
    rng = np.random.default_rng(1)
    v0 = smap.config_to_vector(scenario.start)
    half = spread * (smap.high - smap.low) / np.max(smap.high - smap.low)
    pairs = [(np.clip(v0 + rng.uniform(-half, half), smap.low, smap.high),
              np.clip(v0 + rng.uniform(-half, half), smap.low, smap.high)) for _ in range(edges)]
    out = {}
    for kind in ("full", "trivial"):
        n = [0]
        ss = og.SimpleSetup(smap.space)
        ss.setStateValidityChecker(_valid_fns(smap, checker, n)[kind])
        si = ss.getSpaceInformation()
        si.setStateValidityCheckingResolution(resolution)
        si.setup()
        states = []
        for a, b in pairs:
            s1, s2 = smap.alloc(), smap.alloc()
            smap.set_vector(s1, a)
            smap.set_vector(s2, b)
            states.append((s1, s2))
        for s1, s2 in states[:50]:  # warm-up (compiled code loaded)
            si.checkMotion(s1, s2)
        n[0] = 0
        t0 = time.perf_counter()
        valid_edges = sum(bool(si.checkMotion(s1, s2)) for s1, s2 in states)
        dt = time.perf_counter() - t0
        out[kind] = {"checks_per_second": n[0] / dt, "checks": n[0], "seconds": dt, "valid_edges": valid_edges}
    return out


def rrt_check_rate(scenario, seconds: float = 3.0) -> dict:
    """States checked per second inside a planner: RRT growing toward a goal it can never
    reach, edges checked by OMPL's discrete motion validator, for ``seconds``, with the
    full and the trivial checker on the same space. RRT's own work per iteration (sampling,
    nearest-neighbour queries in a growing tree) is included, and it weighs more with the
    full checker, whose edges stop at the first invalid state (fewer checks per
    iteration)."""
    import numba
    from ompl import geometric as og

    from planner.planning.goals import WaypointGoal
    from planner.planning.ompl_planner import seed_ompl
    from planner.planning.state_space import StateSpaceMap
    from planner.planning.validity import ValidityChecker

    class NeverGoal(WaypointGoal):
        def distanceGoal(self, state):
            return 1.0

    numba.set_num_threads(1)
    smap = StateSpaceMap(scenario)
    checker = ValidityChecker(scenario)
    out = {}
    for kind in ("full", "trivial"):
        seed_ompl(1)
        ss = og.SimpleSetup(smap.space)
        n = [0]
        ss.setStateValidityChecker(_valid_fns(smap, checker, n)[kind])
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
            "edge_check_rate": edge_check_rate(sc),
            "rrt_check_rate": rrt_check_rate(sc),
        }
        write_text_atomic(out / "bench.json", json.dumps(res, indent=1))
    lines = [f"# {args.planner} on the MoPICK scenarios", "",
             f"{args.seeds} seeds, {args.time:g} s per segment, whole scenario planned way-point by way-point "
             "(time = total over segments, successful runs).", "",
             "| scenario | success | median time [s] | max time [s] | full checks/s during planning (states + edge samples) |",
             "|---|---|---|---|---|"]
    for name, r in res["scenarios"].items():
        mt = "-" if r["median_time"] is None else f"{r['median_time']:.3f}"
        xt = "-" if r["max_time"] is None else f"{r['max_time']:.3f}"
        lines.append(f"| {name} | {r['success_rate'] * 100:.0f}% ({sum(x['ok'] for x in r['runs'])}/{len(r['runs'])}) | "
                     f"{mt} | {xt} | {r['median_checks_per_second']:.0f} |")
    lines += ["", "## Validity checks per second from OMPL, full checker against a trivial one (same run)", "",
              "Edges: OMPL's DiscreteMotionValidator (C++) walks 3,000 random edges near the start and calls the "
              "Python checker for each state (`edge_check_rate`). RRT: states checked per second while RRT grows "
              "a tree for 3 s (`rrt_check_rate`; includes RRT's own sampling and nearest-neighbour work, which "
              "weighs more with the full checker since its edges stop at the first invalid state).", "",
              "| scenario | edges: full checker | edges: trivial | ratio | RRT: full checker | RRT: trivial | ratio |",
              "|---|---|---|---|---|---|---|"]
    for name, r in res["scenarios"].items():
        e, q = r["edge_check_rate"], r["rrt_check_rate"]
        ef, et = e["full"]["checks_per_second"], e["trivial"]["checks_per_second"]
        lines.append(f"| {name} | {ef:,.0f} | {et:,.0f} | {et / ef:.0f}x | {q['full']:,.0f} | {q['trivial']:,.0f} | "
                     f"{q['trivial'] / q['full']:.1f}x |")
    fails = [(n, x["seed"], x["reason"]) for n, r in res["scenarios"].items() for x in r["runs"] if not x["ok"]]
    if fails:
        lines += ["", "Failures:", ""] + [f"- {n} seed {s}: {why}" for n, s, why in fails]
    write_text_atomic(out / "bench.md", "\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
