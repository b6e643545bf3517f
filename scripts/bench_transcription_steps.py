"""Solve time of the direct transcription against the number of steps N (issue 13,
deliverable 5): one scenario, N from 25 to 250, from the straight-line guess and from one
RRTConnect path (the hybrid's seed, planned once, not timed here), each with a cold build.

Writes ``results/transcription/steps.csv``, ``steps.md`` and ``steps.png`` (log-log), with
the least-squares exponent a of ``time ~ N^a``. The way-point steps are proportional to the
distances between way-points (``default_waypoint_steps``); everything else is the
scenario's ``[transcription]`` table.

Usage: ``python scripts/bench_transcription_steps.py [--scenario mopick_test]
[--steps 25 50 100 150 200 250] [--time-limit 300]``
"""

from __future__ import annotations

import argparse
import csv
import io
import os
import platform
import re
import sys
from pathlib import Path as FsPath

import numpy as np

ROOT = FsPath(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from planner.atomic import save_figure_atomic, write_text_atomic  # noqa: E402
from planner.planning.multi_segment import plan_scenario  # noqa: E402
from planner.planning.transcription import plan_transcription  # noqa: E402
from planner.planning.transcription import problem as tr_problem  # noqa: E402
from planner.planning.transcription.settings import default_waypoint_steps  # noqa: E402
from planner.scenario import load_scenario  # noqa: E402

FIELDS = ("steps", "start", "status", "ipopt_status", "iterations", "n_variables", "n_constraints", "build_s",
          "solve_s", "per_iteration_s", "start_violation", "inf_pr0")


def run(sc, steps: int, initial, time_limit: float) -> dict:
    """One cold solve (cache cleared) with ``steps`` states; a row of the table."""
    tr_problem.clear_cache()
    ws = default_waypoint_steps(sc, 0.12, steps)
    p = plan_transcription(sc, time_limit=time_limit, initial=initial, steps=steps, waypoint_steps=ws)
    e = p.extra
    it = max(int(e["iterations"]), 1)
    return {"steps": steps, "start": e["initial"], "status": p.status, "ipopt_status": e["ipopt_status"],
            "iterations": e["iterations"], "n_variables": e["n_variables"], "n_constraints": e["n_constraints"],
            "build_s": round(e["build_time"], 3), "solve_s": round(e["solve_time"], 3),
            "per_iteration_s": round(e["solve_time"] / it, 4),
            "start_violation": float(f"{e['start_violation']['max']:.3g}"), "inf_pr0": float(f"{e['inf_pr0']:.3g}")}


def exponent(rows: list[dict], key: str) -> float:
    """Least-squares slope of log(key) against log(steps)."""
    n = np.log([r["steps"] for r in rows])
    y = np.log([max(float(r[key]), 1e-9) for r in rows])
    return float(np.polyfit(n, y, 1)[0])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="mopick_test")
    ap.add_argument("--steps", type=int, nargs="+", default=[25, 50, 100, 150, 200, 250])
    ap.add_argument("--time-limit", type=float, default=300.0, help="IPOPT's time limit per solve [s]")
    ap.add_argument("--seed", type=int, default=1, help="RRTConnect seed of the seed path")
    ap.add_argument("--out", default=str(ROOT / "results" / "transcription"))
    args = ap.parse_args()
    sc = load_scenario(args.scenario)
    seed_path = plan_scenario(sc, "RRTConnect", 10.0, args.seed)
    rows = []
    for n in args.steps:
        for initial in (None, seed_path if seed_path.ok else None):
            if initial is None and rows and rows[-1]["steps"] == n:
                continue
            r = run(sc, n, initial, args.time_limit)
            rows.append(r)
            print(r, flush=True)
    out = FsPath(args.out)
    out.mkdir(parents=True, exist_ok=True)
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=FIELDS)
    w.writeheader()
    w.writerows(rows)
    write_text_atomic(out / "steps.csv", buf.getvalue())
    groups = {s: [r for r in rows if r["start"] == s] for s in dict.fromkeys(r["start"] for r in rows)}
    cmd = "python scripts/bench_transcription_steps.py " + " ".join(sys.argv[1:])
    cmd = re.sub(r"(?<![\w.])/(home|root|tmp|work)/", r"<\1>/", cmd)  # no machine paths in results
    lines = [f"# Transcription solve time against the number of steps ({sc.name})", "",
             f"Command: `{cmd.strip()}`  ",
             f"Machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}; "
             "each solve with a cold build; timings on a shared machine vary by about 15 %.", "",
             "| N | start | status | iters | vars | rows | build [s] | solve [s] | s / iter | start violation | "
             "IPOPT inf_pr(0) |", "|" + "---|" * 11]
    for r in rows:
        lines.append(f"| {r['steps']} | {r['start']} | {r['status']} ({r['ipopt_status']}) | {r['iterations']} | "
                     f"{r['n_variables']} | {r['n_constraints']} | {r['build_s']:.2f} | {r['solve_s']:.2f} | "
                     f"{r['per_iteration_s']:.3f} | {r['start_violation']:.3g} | {r['inf_pr0']:.3g} |")
    lines += ["", "Least-squares exponents a of `time ~ N^a`:", ""]
    for s, g in groups.items():
        if len(g) >= 2:
            lines.append(f"- from {s}: solve a = {exponent(g, 'solve_s'):.2f}, build a = {exponent(g, 'build_s'):.2f}, "
                         f"time per iteration a = {exponent(g, 'per_iteration_s'):.2f}")
    lines += ["", "start violation: the largest violation of a row or bound of the NLP at its start point "
              "(`extra['start_violation']`); inf_pr(0): IPOPT's primal infeasibility at iteration 0, after it "
              "pushes the start into the bounds' interior."]
    write_text_atomic(out / "steps.md", "\n".join(lines) + "\n")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    for s, g in groups.items():
        ax.loglog([r["steps"] for r in g], [r["solve_s"] for r in g], "o-", label=f"solve, from {s}")
    g0 = next(iter(groups.values()))
    ax.loglog([r["steps"] for r in g0], [r["build_s"] for r in g0], "s--", label="build")
    ax.set_xlabel("steps N")
    ax.set_ylabel("time [s]")
    ax.set_title(f"transcription, {sc.name}")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    save_figure_atomic(fig, out / "steps.png")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
