"""Benchmark: median time per TDA call against scipy's HiGHS LP on the same problem.

For each robot of the thesis study (MoPICK r = 1, planar 2-base r = 2, FASTKIT r = 2) the
configurations are the samples of its test trajectory. Timed, in the same run:

* ``tda``: the full call ``tension_distribution(robot, config)`` (Python in, Python out):
  for r <= 2 one compiled call (:mod:`planner.tensions.evaluator`: cable geometry, wrench
  matrix, tipping/sliding rows, QR reduction, exact interval or polygon, centroid);
  ``tda + tensions``: the same call and reading ``.tensions`` of its result (the result's
  arrays are views of the kernel's buffer made on first access); ``tda, bases moving``:
  the call on configurations whose bases differ from the previous call's (the evaluator
  keeps the statics' base-layout part of the last call; the thesis trajectories keep their
  bases still, this shows the call without that);
* ``general``: the same answer step by step, ``general_tension_distribution`` (the path
  every call took before the compiled one: statics, SVD reduction, the same interval and
  polygon functions), the baseline;
* ``kernel``: ``distribute_tensions(W, w, G, h, ...)`` on prebuilt matrices;
* ``lp``: ``scipy.optimize.linprog(method="highs")`` deciding feasibility of the same
  ``W t = w, G t <= h`` on the same prebuilt matrices (so the LP is not charged for building
  them);
* ``batch``: ``TdaEvaluator.batch`` on the configurations repeated to ``--batch`` (arrays in
  and out, all numba threads), configurations per second (median of the repeats); ``batch,
  bases moving``: the same with every configuration's bases moved (as in an export of a
  trajectory that drives the bases).

Agreement: the compiled call against the general path on every configuration (same
feasibility and conflicts, largest tension difference) and feasibility against HiGHS.
Targets (issue 18): single call <= 5 us median for r <= 2, >= 200x HiGHS, batch >= 500,000
MoPICK configurations per second.

Usage: python scripts/bench_tda.py [--samples N] [--repeat K] [--batch K] [--out results/bench_tda]
Writes ``bench_tda.json`` and ``bench_tda.md``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

import numpy as np
from scipy.optimize import linprog

from planner.model.config import Configuration
from planner.statics.snapshot import statics_at
from planner.studies.tda_study import thesis_cases
from planner.tensions import distribute_tensions, tension_distribution
from planner.tensions.distribute import general_tension_distribution, required_wrench
from planner.tensions.evaluator import tda_evaluator


def _time_each(fn, items, repeat: int) -> np.ndarray:
    """Per-item median over ``repeat`` timings, in seconds."""
    out = np.empty((repeat, len(items)))
    for k in range(repeat):
        for i, it in enumerate(items):
            t0 = time.perf_counter()
            fn(it)
            out[k, i] = time.perf_counter() - t0
    return np.median(out, axis=0)


def bench_case(case, samples: int, repeat: int, batch: int) -> dict:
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
    general_tension_distribution(robot, items[0][0], items[0][1])

    def full(it):
        return tension_distribution(robot, it[0], it[1])

    def full_read(it):
        return tension_distribution(robot, it[0], it[1]).tensions

    # the same configurations with bases that move from one call to the next
    moving = [(Configuration(it[0].platform, it[0].bases + 1e-9 * (k % 2)), it[1]) for k, it in enumerate(items)]

    def full_moving(it):
        return tension_distribution(robot, it[0], it[1])

    def general(it):
        return general_tension_distribution(robot, it[0], it[1])

    def kernel(it):
        s = it[2]
        return distribute_tensions(s.W, it[3], s.G, s.h, ra.t_min, ra.t_max, labels)

    def lp(it):
        s = it[2]
        return linprog(np.zeros(robot.m), A_ub=s.G, b_ub=s.h, A_eq=s.W, b_eq=it[3],
                       bounds=[(None, None)] * robot.m, method="highs")

    t_full = _time_each(full, items, repeat)
    t_read = _time_each(full_read, items, repeat)
    t_moving = _time_each(full_moving, moving, repeat)
    t_general = _time_each(general, items, repeat)
    t_kernel = _time_each(kernel, items, repeat)
    t_lp = _time_each(lp, items, repeat)
    agree = sum(bool(full(it).feasible) == (lp(it).status == 0) for it in items)
    same, dt = 0, 0.0
    for it in items:
        a, b = full(it), general(it)
        same += a.feasible == b.feasible and a.conflicts == b.conflicts and a.degenerate == b.degenerate
        if a.feasible and b.feasible:
            dt = max(dt, float(np.max(np.abs(a.tensions - b.tensions))))

    # batch: the configurations repeated to ``batch``, with their wrenches
    ev = tda_evaluator(robot)
    reps = -(-batch // samples)
    P = np.repeat(np.array([it[0].platform for it in items]), reps, axis=0)[:batch]
    B = np.repeat(np.array([it[0].bases for it in items]), reps, axis=0)[:batch]
    w = np.repeat(np.array([it[3] for it in items]), reps, axis=0)[:batch]
    ev.batch(P[:10], B[:10], w[:10])
    rates = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        T, ok = ev.batch(P, B, w)
        rates.append(batch / (time.perf_counter() - t0))
    single_T = np.array([full(it).tensions if full(it).feasible else np.full(robot.m, np.nan) for it in items])
    batch_same = bool(np.allclose(np.repeat(single_T, reps, axis=0)[:batch], T, equal_nan=True, rtol=0, atol=1e-9))
    Bm = B + 1e-9 * (np.arange(batch) % 2)[:, None, None]  # every configuration's bases moved
    rates_moving = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        ev.batch(P, Bm, w)
        rates_moving.append(batch / (time.perf_counter() - t0))
    med = lambda a: float(np.median(a) * 1e6)
    return {
        "robot": robot.name, "r": robot.r, "configurations": samples,
        "median_us": {"tda": med(t_full), "tda_and_tensions": med(t_read), "tda_bases_moving": med(t_moving),
                      "general": med(t_general), "kernel": med(t_kernel), "lp_highs": med(t_lp)},
        "p90_us": {"tda": float(np.percentile(t_full, 90) * 1e6), "lp_highs": float(np.percentile(t_lp, 90) * 1e6)},
        "speedup_vs_lp": {"tda": float(np.median(t_lp) / np.median(t_full)),
                          "tda_and_tensions": float(np.median(t_lp) / np.median(t_read)),
                          "tda_bases_moving": float(np.median(t_lp) / np.median(t_moving)),
                          "general": float(np.median(t_lp) / np.median(t_general)),
                          "kernel": float(np.median(t_lp) / np.median(t_kernel))},
        "speedup_vs_general": float(np.median(t_general) / np.median(t_full)),
        "feasibility_agrees_with_lp": f"{agree}/{samples}",
        "same_as_general": f"{same}/{samples}", "max_tension_difference_N": dt,
        "batch": {"configurations": batch, "per_second": float(np.median(rates)), "same_as_single": batch_same,
                  "per_second_bases_moving": float(np.median(rates_moving))},
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=400)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--batch", type=int, default=200_000, help="configurations per batch timing")
    ap.add_argument("--out", default="results/bench_tda")
    args = ap.parse_args()
    load = list(os.getloadavg())
    rows = []
    for case in thesis_cases():
        print(f"[bench_tda] {case.robot.name}: {args.samples} configurations x {args.repeat} repeats", flush=True)
        rows.append(bench_case(case, args.samples, args.repeat, args.batch))
    env = {"load_average_start": load, "load_average_end": list(os.getloadavg()),
           "python": platform.python_version(), "machine": platform.machine(),
           "processor": platform.processor() or platform.machine(), "numpy": np.__version__,
           "scipy": __import__("scipy").__version__, "numba": __import__("numba").__version__}
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    tmp = out / "bench_tda.json.tmp"
    tmp.write_text(json.dumps({"environment": env, "results": rows}, indent=2))
    tmp.replace(out / "bench_tda.json")
    lines = ["# TDA speed against scipy HiGHS LP (same problem, same run)", "",
             f"`python scripts/bench_tda.py --samples {args.samples} --repeat {args.repeat} --batch {args.batch}` "
             f"(load average {load[0]:.1f} at the start, {os.getloadavg()[0]:.1f} at the end, 2 cores)", "",
             "Targets (issue 18): a call at most 5 us median for r <= 2 and at least 200x HiGHS; the batch at least "
             "500,000 MoPICK configurations per second.", "",
             "Single calls (Python in, Python out), medians over the configurations:", "",
             "| robot | r | TDA call [us] | call + .tensions [us] | call, bases moving [us] | general path [us] "
             "| general / TDA | distribute_tensions on matrices [us] | HiGHS LP [us] | LP / TDA | LP / (call + .tensions) "
             "| same as general | largest tension difference [N] | feasibility agrees with LP |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        m = r["median_us"]
        lines.append(f"| {r['robot']} | {r['r']} | {m['tda']:.2f} | {m['tda_and_tensions']:.2f} | "
                     f"{m['tda_bases_moving']:.2f} | {m['general']:.1f} | {r['speedup_vs_general']:.1f}x | "
                     f"{m['kernel']:.1f} | {m['lp_highs']:.1f} | {r['speedup_vs_lp']['tda']:.0f}x | "
                     f"{r['speedup_vs_lp']['tda_and_tensions']:.0f}x | {r['same_as_general']} | "
                     f"{r['max_tension_difference_N']:.1e} | {r['feasibility_agrees_with_lp']} |")
    lines += ["", "Batched (arrays in and out, all numba threads):", "",
              "| robot | configurations | per second | per second, bases moving | same as the single calls |",
              "|---|---|---|---|---|"]
    for r in rows:
        b = r["batch"]
        lines.append(f"| {r['robot']} | {b['configurations']:,} | {b['per_second']:,.0f} | "
                     f"{b['per_second_bases_moving']:,.0f} | {b['same_as_single']} |")
    lines += ["", f"Environment: {json.dumps(env)}", ""]
    tmp = out / "bench_tda.md.tmp"
    tmp.write_text("\n".join(lines))
    tmp.replace(out / "bench_tda.md")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
