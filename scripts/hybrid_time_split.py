"""Where a hybrid run's time goes, per room, from the paths a robustness benchmark wrote:
``python scripts/bench_robustness.py ... --scenario-planners hybrid --out DIR`` then
``python scripts/hybrid_time_split.py DIR``.

Per run (``DIR/bench/scenario/paths/*hybrid*.path.json``): planning time, the seed
planner's time, the NLP build, IPOPT, the rest (guess fit, start-point checks, the
independent check, the refit of an accepted iterate, naming the binding constraints), and
the result (optimized, IPOPT's last iterate accepted, or the validated seed returned).
Prints a Markdown table and a one-line summary (the table of
results/robustness_hybrid/notes.md).

Usage: python scripts/hybrid_time_split.py DIR [--budget 60]
"""

from __future__ import annotations

import argparse
import statistics
import sys
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from planner.planning.path import load_path  # noqa: E402


def split(path_json: Path) -> dict:
    """One run's times [s] and result, from its path.json."""
    p = load_path(path_json)
    e = p.extra
    seed = e.get("seed_path", {}) or {}
    tx = e.get("transcription") or e  # a returned seed keeps the transcription's fields apart
    build, solve = float(tx.get("build_time") or 0.0), float(tx.get("solve_time") or 0.0)
    total = float(p.planning_time)
    if e.get("not_optimized"):
        result = "seed returned, not optimized" + (" (build interrupted)" if "NLP build" in e["not_optimized"] else "")
    elif e.get("accepted_iterate"):
        result = "IPOPT's last iterate accepted"
    else:
        result = f"optimized ({e.get('ipopt_status')})"
    seed_t = float(seed.get("planning_time") or 0.0)
    return {"room": path_json.name.split("__")[0], "total": total, "seed": seed_t, "build": build, "solve": solve,
            "other": total - seed_t - build - solve, "result": result}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("dir", help="the --out directory of scripts/bench_robustness.py")
    ap.add_argument("--budget", type=float, default=60.0, help="the hybrid's budget [s], for the count of late runs")
    a = ap.parse_args(argv)
    files = sorted(Path(a.dir).glob("bench/scenario/paths/*__hybrid__*.path.json"))
    if not files:
        print(f"{a.dir}: no hybrid paths under bench/scenario/paths/", file=sys.stderr)
        return 2
    rows = [split(f) for f in files]
    print("| room | planning time | seed (RRTConnect) | NLP build | IPOPT | other | result |")
    print("|---|---:|---:|---:|---:|---:|---|")
    for r in rows:
        print(f"| {r['room']} | {r['total']:.1f} | {r['seed']:.1f} | {r['build']:.1f} | {r['solve']:.1f} | "
              f"{r['other']:.1f} | {r['result']} |")
    builds, totals = [r["build"] for r in rows], [r["total"] for r in rows]
    late = sum(t > a.budget for t in totals)
    print(f"\nNLP build median {statistics.median(builds):.1f} s ({min(builds):.1f}-{max(builds):.1f}); longest run "
          f"{max(totals):.2f} s; over {a.budget:g} s: {late} of {len(rows)}; results: "
          + ", ".join(f"{k} {v}" for k, v in Counter(r["result"] for r in rows).most_common()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
