"""Benchmark: median time per TDA call against scipy's HiGHS LP on the same problem.

For each robot of the thesis study (MoPICK r = 1, planar 2-base r = 2, FASTKIT r = 2) the
configurations are the samples of its test trajectory. Timed, in the same run:

* ``tda``: the full call ``tension_distribution(robot, config)`` (cable geometry, wrench
  matrix, tipping/sliding rows, reduction to lambda-space, exact interval or polygon,
  centroid);
* ``kernel``: ``distribute_tensions(W, w, G, h, ...)`` on prebuilt matrices;
* ``lp``: ``scipy.optimize.linprog(method="highs")`` deciding feasibility of the same
  ``W t = w, G t <= h`` on the same prebuilt matrices (so the LP is not charged for building
  them).

Usage: python scripts/bench_tda.py [--samples N] [--repeat K] [--out results/bench_tda]
Writes ``bench_tda.json`` and ``bench_tda.md``.
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

import numpy as np
from scipy.optimize import linprog

from planner.model.config import Configuration
from planner.statics.snapshot import statics_at
from planner.studies.tda_study import thesis_cases
from planner.tda import distribute_tensions, tension_distribution
from planner.tda.distribute import required_wrench


def _time_each(fn, items, repeat: int) -> np.ndarray:
    """Per-item median over ``repeat`` timings, in seconds."""
    out = np.empty((repeat, len(items)))
    for k in range(repeat):
        for i, it in enumerate(items):
            t0 = time.perf_counter()
            fn(it)
            out[k, i] = time.perf_counter() - t0
    return np.median(out, axis=0)


def bench_case(case, samples: int, repeat: int) -> dict:
    robot = case.robot
    times = np.linspace(0, case.duration, samples)
    items = []
    for t in times:
        cfg = Configuration.of(robot, case.pose(t), case.bases)
        s = statics_at(robot, cfg)
        items.append((cfg, case.payload(t), s, required_wrench(robot, cfg, case.payload(t))))
    ra = robot.arrays
    labels = robot.constraint_labels
    # warm up the compiled kernels
    tension_distribution(robot, items[0][0], items[0][1])

    def full(it):
        return tension_distribution(robot, it[0], it[1])

    def kernel(it):
        s = it[2]
        return distribute_tensions(s.W, it[3], s.G, s.h, ra.t_min, ra.t_max, labels)

    def lp(it):
        s = it[2]
        return linprog(np.zeros(robot.m), A_ub=s.G, b_ub=s.h, A_eq=s.W, b_eq=it[3],
                       bounds=[(None, None)] * robot.m, method="highs")

    t_full = _time_each(full, items, repeat)
    t_kernel = _time_each(kernel, items, repeat)
    t_lp = _time_each(lp, items, repeat)
    agree = sum(bool(full(it).feasible) == (lp(it).status == 0) for it in items)
    med = lambda a: float(np.median(a) * 1e6)
    return {
        "robot": robot.name, "r": robot.r, "configurations": samples,
        "median_us": {"tda": med(t_full), "kernel": med(t_kernel), "lp_highs": med(t_lp)},
        "p90_us": {"tda": float(np.percentile(t_full, 90) * 1e6), "lp_highs": float(np.percentile(t_lp, 90) * 1e6)},
        "speedup_vs_lp": {"tda": float(np.median(t_lp) / np.median(t_full)),
                          "kernel": float(np.median(t_lp) / np.median(t_kernel))},
        "feasibility_agrees_with_lp": f"{agree}/{samples}",
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=400)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--out", default="results/bench_tda")
    args = ap.parse_args()
    rows = []
    for case in thesis_cases():
        print(f"[bench_tda] {case.robot.name}: {args.samples} configurations x {args.repeat} repeats", flush=True)
        rows.append(bench_case(case, args.samples, args.repeat))
    env = {"python": platform.python_version(), "machine": platform.machine(),
           "processor": platform.processor() or platform.machine(), "numpy": np.__version__,
           "scipy": __import__("scipy").__version__, "numba": __import__("numba").__version__}
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    tmp = out / "bench_tda.json.tmp"
    tmp.write_text(json.dumps({"environment": env, "results": rows}, indent=2))
    tmp.replace(out / "bench_tda.json")
    lines = ["# TDA speed against scipy HiGHS LP (same problem, same run)", "",
             f"`python scripts/bench_tda.py --samples {args.samples} --repeat {args.repeat}`", "",
             "| robot | r | median TDA (full call) [us] | median TDA kernel [us] | median HiGHS LP [us] | LP / TDA | feasibility agrees |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        m = r["median_us"]
        lines.append(f"| {r['robot']} | {r['r']} | {m['tda']:.1f} | {m['kernel']:.1f} | {m['lp_highs']:.1f} | "
                     f"{r['speedup_vs_lp']['tda']:.1f}x | {r['feasibility_agrees_with_lp']} |")
    lines += ["", f"Environment: {json.dumps(env)}", ""]
    tmp = out / "bench_tda.md.tmp"
    tmp.write_text("\n".join(lines))
    tmp.replace(out / "bench_tda.md")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
