"""Benchmark: the direct transcription planner (planner/planning/transcription) on the
thesis' test scenario (6.4.2: N = 47, N1 = 8, N2 = 32, dt = 0.75 s) and experiment
(6.4.5: N = 26, N1 = 13, dt = 0.5 s), against the thesis' fmincon times (36 min 14 s =
2174 s and 10 min 36 s = 636 s of CPU on an i7-5500U).

Per scenario, in one process:

* ``cold``: the first solve, with the NLP build (CasADi SX + nlpsol) and IPOPT;
* ``warm``: ``--repeats`` further solves from the default guess, reusing the cached
  solver (build skipped); the median is reported;
* ``ompl warm start``: a solve started from an RRTConnect path (seeded), timed without
  the OMPL planning itself.

Each run's time is split into build, IPOPT solve and the rest (initial guess, the
independent check of states and edges, binding names). Ratios: the thesis' time over the
cold total (build + solve + rest) and over the warm total.

Edges: every edge of the cold path and of the OMPL warm start's path is re-checked here
with ``ValidityChecker.motion`` (the payload of the segment of the edge's end state), and
the capacity margin is sampled at ``EDGE_SAMPLES`` points of every edge (its least value
is reported next to the least margin at the steps).

Writes to ``--out`` (default results/transcription), each file atomically (temp + rename):
``bench.json`` and ``bench.md`` (the numbers), ``path_<scenario>.json`` (the cold run's
path), ``plan_<scenario>.png`` (floor plan, via ``planner.viz.plan.plot_plan``),
``margin_<scenario>.png`` and ``velocity_<scenario>.png`` (clamped-spline velocity
profiles of the platform and the bases over the thesis' profile time, as Fig. 6.14/6.20).

Usage: python scripts/bench_transcription.py [--repeats 3] [--out results/transcription]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path as FsPath

import numpy as np

ROOT = FsPath(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from planner.atomic import save_figure_atomic, write_text_atomic  # noqa: E402
from planner.viz.plan import plot_margin, plot_plan  # noqa: E402
from planner.planning.multi_segment import plan_scenario  # noqa: E402
from planner.planning.transcription import path_profile, plan_transcription  # noqa: E402
from planner.planning.transcription import problem as tr_problem  # noqa: E402
from planner.planning.validity import ValidityChecker, interpolate  # noqa: E402
from planner.scenario import load_scenario  # noqa: E402

#: scenario -> thesis fmincon CPU time [s]
THESIS = {"mopick_test": 2174.0, "mopick_experiment": 636.0}
#: the deliverable's aim per scenario [s]
AIM = 10.0
#: margin samples per edge (both ends included)
EDGE_SAMPLES = 21


def _save_fig(fig, path):
    return save_figure_atomic(fig, path, dpi=110, bbox_inches="tight")


def _times(path) -> dict:
    e = path.extra
    rest = e["total_time"] - e["build_time"] - e["solve_time"]
    return {"status": path.status, "reason": path.reason, "ipopt_status": e["ipopt_status"],
            "iterations": e["iterations"], "build": e["build_time"], "solve": e["solve_time"],
            "rest": rest, "total": e["total_time"], "objective": e["objective"],
            "min_margin": float(np.min(path.margins)), "mean_margin": float(np.mean(path.margins))}


def edge_recheck(sc, path) -> dict:
    """Edges of ``path`` re-checked with ``ValidityChecker.motion`` (per-segment payload):
    ``edges``, ``invalid`` (1-based end steps of the rejected edges) and ``edge_min_margin``
    (least capacity margin over ``EDGE_SAMPLES`` samples of every edge)."""
    pay = sc.payloads()
    checkers: dict[float, ValidityChecker] = {}
    cf = path.configurations()
    bad, worst = [], float("inf")
    s = np.linspace(0.0, 1.0, EDGE_SAMPLES)
    for e in range(len(cf) - 1):
        load = pay[path.states[e + 1].segment]
        ch = checkers.setdefault(load, ValidityChecker(sc, load))
        if not ch.motion(cf[e], cf[e + 1]):
            bad.append(e + 2)
        poses, bases = interpolate(cf[e], cf[e + 1], s)
        worst = min(worst, float(np.min(ch.margin_eval.batch(poses, bases, ch.rws(cf[e])))))
    return {"edges": len(cf) - 1, "invalid": bad, "edge_min_margin": worst}


def plot_velocity(sc, path, total_time: float, target: FsPath) -> None:
    """Velocity profiles (thesis Fig. 6.14): platform x, y, z and each base's x, y from the
    clamped splines through the states, over ``total_time``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t, X, V = path_profile(path, total_time, rate=20.0)
    robot = sc.robot
    fig, axes = plt.subplots(1 + robot.p, 1, figsize=(8, 2.0 * (1 + robot.p)), sharex=True)
    for c, name in enumerate(("x", "y", "z")):
        axes[0].plot(t, V[:, c], label=f"v_{name}")
    axes[0].set_ylabel("platform [m/s]")
    axes[0].legend(fontsize=7, ncol=3)
    for j, b in enumerate(robot.bases):
        ax = axes[1 + j]
        ax.plot(t, V[:, 3 + 2 * j], label="v_x")
        ax.plot(t, V[:, 4 + 2 * j], label="v_y")
        ax.plot(t, np.hypot(V[:, 3 + 2 * j], V[:, 4 + 2 * j]), "k--", lw=0.8, label="|v|")
        ax.set_ylabel(f"{b.name} [m/s]")
        ax.legend(fontsize=7, ncol=3)
    axes[-1].set_xlabel("time [s]")
    axes[0].set_title(f"{sc.name}: clamped cubic spline velocities over {total_time:g} s")
    _save_fig(fig, target)
    plt.close(fig)


def bench(name: str, repeats: int, out: FsPath) -> dict:
    sc = load_scenario(name)
    tr_problem.clear_cache()
    cold = plan_transcription(sc)
    warm = [plan_transcription(sc) for _ in range(repeats)]
    ompl = plan_scenario(sc, "RRTConnect", 10.0, seed=1)
    from_ompl = plan_transcription(sc, initial=ompl) if ompl.ok else None
    cold.to_json(out / f"path_{name}.json")
    plot_plan(sc, cold, out / f"plan_{name}.png")
    plot_margin(sc, cold, out / f"margin_{name}.png")
    plot_velocity(sc, cold, float(cold.extra["profile_time"]), out / f"velocity_{name}.png")
    c = _times(cold)
    w = [_times(p) for p in warm]
    warm_total = statistics.median(x["total"] for x in w)
    warm_solve = statistics.median(x["solve"] for x in w)
    thesis = THESIS[name]
    return {
        "scenario": name, "steps": cold.extra["steps"], "waypoint_steps": cold.extra["waypoint_steps"],
        "dt": cold.extra["dt"], "n_variables": cold.extra["n_variables"], "n_constraints": cold.extra["n_constraints"],
        "cold": c, "warm": w, "warm_median_total": warm_total, "warm_median_solve": warm_solve,
        "ompl_warm_start": None if from_ompl is None else {**_times(from_ompl), **edge_recheck(sc, from_ompl)},
        "edges": edge_recheck(sc, cold),
        "ompl_status": ompl.status, "thesis_fmincon_s": thesis,
        "ratio_cold": thesis / c["total"], "ratio_warm": thesis / warm_total,
        "within_aim_cold": c["total"] <= AIM, "check": cold.extra["check"],
    }


def markdown(results: list[dict], meta: dict) -> str:
    lines = ["# Direct transcription benchmark (thesis 6.4)", "",
             f"Command: `{meta['command']}`  ", f"Machine: {meta['machine']}  ",
             f"Thesis: fmincon CPU time on an i7-5500U; aim here: each scenario in at most {AIM:g} s.", "",
             "| scenario | N | vars | rows | status | iters | build [s] | solve [s] | rest [s] | cold total [s] | "
             "warm total (median) [s] | thesis [s] | ratio cold | ratio warm | min mu | valid edges | "
             "min mu on edges |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        c, ed = r["cold"], r["edges"]
        lines.append(f"| {r['scenario']} | {r['steps']} | {r['n_variables']} | {r['n_constraints']} | {c['status']} "
                     f"({c['ipopt_status']}) | {c['iterations']} | {c['build']:.2f} | {c['solve']:.2f} | {c['rest']:.2f} | "
                     f"{c['total']:.2f} | {r['warm_median_total']:.2f} | {r['thesis_fmincon_s']:.0f} | "
                     f"{r['ratio_cold']:.0f}x | {r['ratio_warm']:.0f}x | {c['min_margin']:.3f} | "
                     f"{ed['edges'] - len(ed['invalid'])}/{ed['edges']} | {ed['edge_min_margin']:.3f} |")
    lines += ["", "Warm start from an RRTConnect path (OMPL planning time not included):", ""]
    for r in results:
        o = r["ompl_warm_start"]
        if o is None:
            lines.append(f"- {r['scenario']}: OMPL {r['ompl_status']}, no warm start")
        else:
            lines.append(f"- {r['scenario']}: {o['status']} ({o['ipopt_status']}), {o['iterations']} iterations, "
                         f"solve {o['solve']:.2f} s, objective {o['objective']:.4f} (default guess "
                         f"{r['cold']['objective']:.4f}), valid edges {o['edges'] - len(o['invalid'])}/{o['edges']}")
    lines += ["", "Independent check of the cold runs (states and edges): "
              + "; ".join(f"{r['scenario']}: {r['check']}" for r in results), "",
              f"Valid edges: `ValidityChecker.motion` on every edge, re-run by this script with the payload of "
              f"the edge's segment; min mu on edges: the least capacity margin over {EDGE_SAMPLES} samples of "
              f"every edge.", ""]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=3, help="warm (cached) solves per scenario (default 3)")
    ap.add_argument("--out", default=str(ROOT / "results" / "transcription"), help="output directory")
    args = ap.parse_args(argv)
    out = FsPath(args.out)
    out.mkdir(parents=True, exist_ok=True)
    meta = {"command": "python scripts/bench_transcription.py " + " ".join(argv if argv is not None else sys.argv[1:]),
            "machine": f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
                       f"Python {platform.python_version()}",
            "date": time.strftime("%Y-%m-%d %H:%M:%S")}
    results = [bench(name, args.repeats, out) for name in THESIS]
    write_text_atomic(out / "bench.json", json.dumps({"meta": meta, "results": results}, indent=1))
    write_text_atomic(out / "bench.md", markdown(results, meta))
    print(markdown(results, meta))
    return 0 if all(r["cold"]["status"] == "exact" and not r["edges"]["invalid"] for r in results) else 1


if __name__ == "__main__":
    raise SystemExit(main())
