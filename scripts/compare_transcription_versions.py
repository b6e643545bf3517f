"""Transcription and hybrid planners of two source trees side by side (issue 13): for each
scenario and planner, one run of the old tree, then one of this one, in fresh processes
(cold builds), so both see the same machine load.

Each run plans with ``plan_transcription(scenario, seed, time_limit)`` or
``plan_hybrid(scenario, seed, time_limit)`` and reports status, wall time, build and
IPOPT time, iterations and, where the tree records them, the NLP start point's largest
violation, IPOPT's inf_pr at iteration 0 and whether the hybrid returned its seed
unoptimized. Writes ``<out>/before_after.md`` and ``before_after.json``.

Usage: ``python scripts/compare_transcription_versions.py --old /tmp/tx_base
[--scenarios mopick_test mopick_experiment warehouse] [--hybrid-time 60]
[--transcription-time 120] [--seed 1]``
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import subprocess
import sys
from pathlib import Path as FsPath

ROOT = FsPath(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from planner.atomic import write_text_atomic  # noqa: E402

CHILD = r"""
import json, sys, time
from planner.scenario import load_scenario
name, planner, tl, seed = sys.argv[1], sys.argv[2], float(sys.argv[3]), int(sys.argv[4])
sc = load_scenario(name)
t0 = time.perf_counter()
if planner == "hybrid":
    from planner.planning.hybrid import plan_hybrid
    p = plan_hybrid(sc, seed=seed, time_limit=tl)
else:
    from planner.planning.transcription import plan_transcription
    p = plan_transcription(sc, seed=seed, time_limit=tl)
wall = time.perf_counter() - t0
ex = p.extra
tx = ex.get("transcription") or ex
sv = tx.get("start_violation") or {}
print("RESULT " + json.dumps({
    "status": p.status, "wall_s": round(wall, 2), "build_s": round(tx.get("build_time") or 0.0, 2),
    "solve_s": round(tx.get("solve_time") or 0.0, 2), "iterations": tx.get("iterations"),
    "ipopt_status": tx.get("ipopt_status"), "steps": ex.get("steps"),
    "start_violation": sv.get("max"), "inf_pr0": tx.get("inf_pr0"),
    "not_optimized": ex.get("not_optimized"),
    "retry": (ex.get("seed_path") or {}).get("retry") is not None,
    "reason": p.reason[:160]}))
"""


def run(tree: str, name: str, planner: str, time_limit: float, seed: int) -> dict:
    env = {**os.environ, "PYTHONPATH": tree, "NUMBA_CACHE_DIR": f"/tmp/nc_{FsPath(tree).name}"}
    r = subprocess.run([sys.executable, "-c", CHILD, name, planner, str(time_limit), str(seed)], env=env,
                       capture_output=True, text=True, cwd=tree)
    for line in r.stdout.splitlines():
        if line.startswith("RESULT "):
            return json.loads(line[7:])
    return {"status": "error", "reason": (r.stderr or r.stdout)[-300:]}


def fmt(v) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.3g}"
    return str(v)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--old", required=True, help="the old source tree (e.g. a git worktree of the base commit)")
    ap.add_argument("--new", default=str(ROOT))
    ap.add_argument("--scenarios", nargs="+", default=["mopick_test", "mopick_experiment", "warehouse"])
    ap.add_argument("--hybrid-time", type=float, default=60.0)
    ap.add_argument("--transcription-time", type=float, default=120.0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", default=str(ROOT / "results" / "transcription"))
    args = ap.parse_args()
    rows = []
    for name in args.scenarios:
        for planner, tl in (("transcription", args.transcription_time), ("hybrid", args.hybrid_time)):
            for label, tree in (("old", args.old), ("new", args.new)):
                r = {"scenario": name, "planner": planner, "time_limit": tl, "tree": label, **run(tree, name, planner, tl,
                                                                                                   args.seed)}
                rows.append(r)
                print(json.dumps(r), flush=True)
    out = FsPath(args.out)
    out.mkdir(parents=True, exist_ok=True)
    write_text_atomic(out / "before_after.json", json.dumps(rows, indent=1) + "\n")
    cmd = "python scripts/compare_transcription_versions.py " + " ".join(sys.argv[1:])
    cmd = re.sub(r"(?<![\w.])/(home|root|tmp|work)/", r"<\1>/", cmd)  # no machine paths in results
    lines = ["# Transcription and hybrid: old and new code side by side", "",
             f"Command: `{cmd.strip()}`  ",
             f"Machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}; one run each, "
             "fresh process (cold build), old then new; timings on a shared machine vary by about 15 %.", "",
             "| scenario | planner | limit [s] | code | status | wall [s] | build [s] | IPOPT [s] | iters | IPOPT status "
             "| start violation | inf_pr(0) | not optimized |", "|" + "---|" * 13]
    for r in rows:
        lines.append("| " + " | ".join(fmt(r.get(k)) for k in (
            "scenario", "planner", "time_limit", "tree", "status", "wall_s", "build_s", "solve_s", "iterations",
            "ipopt_status", "start_violation", "inf_pr0")) + f" | {'yes: ' + r['not_optimized'][:60] if r.get('not_optimized') else ''} |")
    lines += ["", "start violation: the largest violation of a row or bound of the NLP at its start point (new code "
              "only); inf_pr(0): IPOPT's primal infeasibility at iteration 0, after it pushes the start into the "
              "bounds' interior; not optimized: the hybrid returned its validated seed path (IPOPT's reason)."]
    write_text_atomic(out / "before_after.md", "\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
