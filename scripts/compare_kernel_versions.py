"""The compiled kernels of two source trees side by side: capacity margin (single calls and
batches), TDA (single calls and batches) and full validity checks per second, each tree in
fresh processes, the trees alternating so that both see the same machine load.

Measured per tree and round (after a warm-up that compiles or loads the kernels):

* ``margin single [us]``: median of ``capacity_margin_fast(robot, pose, bases, rws)`` over
  2,000 random configurations around the robot's nominal one
  (:func:`planner.studies.nominal.sample_configurations`), each call timed alone;
* ``margin batch [1/s]``: ``capacity_margins`` on 100,000 of them, all numba threads, best of 3;
* ``tda single [us]`` and ``tda batch [1/s]``: ``tension_distribution`` at the same
  configurations with the platform's weight, and the TDA evaluator's ``batch`` (r <= 2 robots);
* ``checks/s``: the full validity checks per second of OMPL's edge walk on ``mopick_test``
  (``scripts/bench_planning.py: edge_check_rate``).

Reported: the median over the rounds per tree and the ratio new / old. Use it to show that a
refactoring of the kernels costs nothing (issue 14 D5): ``--old`` is a checkout of the
revision before the change (``git worktree add /tmp/old REV``).

Usage: python scripts/compare_kernel_versions.py --old /tmp/old [--rounds 3] [--robots mopick,fastkit]
       [--out results/compare/kernels.md]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path as FsPath

ROOT = FsPath(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from planner.atomic import write_text_atomic  # noqa: E402

CHILD = r"""
import json, sys, time
import numpy as np
sys.path.insert(0, sys.argv[3] + "/scripts")
from planner.api import load_robot
from planner.model.config import Configuration
from planner.studies.nominal import sample_configurations
from planner.wrench.fast_margin import capacity_margin_fast, capacity_margins
from planner.tensions import tension_distribution
from planner.tensions.evaluator import tda_evaluator
from planner.tensions.distribute import required_wrench
name = sys.argv[1]
out = {}
if name == "checks":
    from bench_planning import edge_check_rate
    from planner.scenario import load_scenario
    r = edge_check_rate(load_scenario("mopick_test"), edges=int(sys.argv[2]))
    out["checks/s"] = r["full"]["checks_per_second"]
else:
    robot = load_robot(name)
    rng = np.random.default_rng(7)
    P, B = sample_configurations(name, 100000, rng)
    cfg0 = Configuration.of(robot, P[0], B[0])
    w0 = required_wrench(robot, cfg0, 0.0)
    rws = np.asarray(w0, dtype=float)[None]
    capacity_margin_fast(robot, P[0], B[0], rws)
    capacity_margins(robot, P[:10], B[:10], rws)
    ts = []
    for k in range(2000):
        t0 = time.perf_counter()
        capacity_margin_fast(robot, P[k], B[k], rws)
        ts.append(time.perf_counter() - t0)
    out["margin single [us]"] = float(np.median(ts) * 1e6)
    best = 0.0
    for _ in range(3):
        t0 = time.perf_counter()
        capacity_margins(robot, P, B, rws)
        best = max(best, len(P) / (time.perf_counter() - t0))
    out["margin batch [1/s]"] = best
    if robot.r <= 2:
        cfgs = [Configuration.of(robot, P[k], B[k]) for k in range(2000)]
        tension_distribution(robot, cfgs[0], 0.0)
        ts = []
        for c in cfgs:
            t0 = time.perf_counter()
            tension_distribution(robot, c, 0.0)
            ts.append(time.perf_counter() - t0)
        out["tda single [us]"] = float(np.median(ts) * 1e6)
        ev = tda_evaluator(robot)
        W = np.repeat(np.asarray(w0, dtype=float)[None], len(P), axis=0)
        ev.batch(P[:10], B[:10], W[:10])
        best = 0.0
        for _ in range(3):
            t0 = time.perf_counter()
            ev.batch(P, B, W)
            best = max(best, len(P) / (time.perf_counter() - t0))
        out["tda batch [1/s]"] = best
print("RESULT " + json.dumps(out))
"""


def run_in_tree(code: str, tree: str, args: list[str], cache: str) -> dict:
    """Run ``code`` in a fresh Python process importing the package of ``tree`` (numba's
    cache under /tmp/nc_<cache>_<tree name>) with ``args``; the JSON of its last
    ``RESULT {...}`` line, or SystemExit with its stderr when it fails."""
    env = {**os.environ, "PYTHONPATH": tree, "NUMBA_CACHE_DIR": f"/tmp/nc_{cache}_{FsPath(tree).name}"}
    p = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, env=env, cwd=tree)
    lines = [ln for ln in p.stdout.splitlines() if ln.startswith("RESULT ")]
    if p.returncode != 0 or not lines:
        raise SystemExit(f"{tree} {' '.join(args)}: the child failed:\n{p.stderr[-2000:]}")
    return json.loads(lines[-1][7:])


def run(tree: str, case: str, edges: int) -> dict:
    return run_in_tree(CHILD, tree, [case, str(edges), tree], "cmp")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--old", required=True, help="the source tree to compare against")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--robots", default="mopick,fastkit,planar_2base_4cable")
    ap.add_argument("--edges", type=int, default=3000, help="edges of the validity-check walk")
    ap.add_argument("--out", default=str(ROOT / "results" / "compare" / "kernels.md"))
    a = ap.parse_args(argv)
    old, new = str(FsPath(a.old).resolve()), str(ROOT)
    cases = [*(r for r in a.robots.split(",") if r), "checks"]
    load0 = os.getloadavg()
    res: dict = {t: {c: [] for c in cases} for t in ("old", "new")}
    for r in range(a.rounds):
        for c in cases:
            for label, tree in (("old", old), ("new", new)) if r % 2 == 0 else (("new", new), ("old", old)):
                res[label][c].append(run(tree, c, a.edges))
                print(f"round {r + 1} {c} {label}: {res[label][c][-1]}", flush=True)
    load1 = os.getloadavg()
    rev = subprocess.run(["git", "-C", old, "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    lines = ["# Compiled kernels: this tree against an older one, side by side", "",
             f"`python scripts/compare_kernel_versions.py --old <checkout of {rev or a.old}> --rounds {a.rounds} "
             f"--robots {a.robots} --edges {a.edges}`; "
             f"medians over {a.rounds} rounds of fresh processes, the trees alternating; load average (1 min) "
             f"{load0[0]:.2f} before, {load1[0]:.2f} after.", "",
             "| case | measure | old | new | new / old |", "|---|---|---:|---:|---:|"]
    summary = {}
    for c in cases:
        for key in res["old"][c][0]:
            o = statistics.median(x[key] for x in res["old"][c])
            n = statistics.median(x[key] for x in res["new"][c])
            summary[f"{c}: {key}"] = {"old": o, "new": n}
            lines.append(f"| {c} | {key} | {o:,.2f} | {n:,.2f} | {n / o:.3f} |")
    lines += ["", "For times ([us]) below 1 is faster; for rates ([1/s], checks/s) above 1 is faster."]
    out = FsPath(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    write_text_atomic(out, "\n".join(lines) + "\n")
    write_text_atomic(out.with_suffix(".json"), json.dumps({"old": res["old"], "new": res["new"], "summary": summary,
                                                             "load_average": [load0, load1]}, indent=1))
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
