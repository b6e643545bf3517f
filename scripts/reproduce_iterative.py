"""Reproduce the iterative planner of thesis 6.3 (Algorithms 1 and 2, Figs. 6.10-6.11).

Plans ``mopick_iterative`` (the 6.3 scenario) way-point by way-point with
:func:`planner.planning.iterative.plan_iterative`, checks the result independently (every
state with the validity checker of its segment's payload, every edge at fine resolution
with ``ValidityChecker.motion``), and writes into OUT:

* ``path.json`` (the format of ``mcdpr plan``), ``plan.png`` and ``margin.png`` (drawn by
  ``planner.viz.plan.plot_plan`` / ``plot_margin``, as for the OMPL planner);
* ``phase1_mu.png``: mu at the next way-point against the iteration of Algorithm 1, one
  curve per segment (thesis Fig. 6.10e);
* ``summary.json`` and ``summary.md``: run time, min mu, states, iterations, smoothing
  level and platform search per segment, and the independent check's verdict.

With ``--also`` the other MoPICK scenarios are planned too (``OUT/<scenario>/``, same
files) and listed in the summary.

Usage: python scripts/reproduce_iterative.py [--out results/iterative] [--also mopick_test mopick_experiment]
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from planner.atomic import save_figure_atomic, write_text_atomic
from planner.viz.plan import plot_margin, plot_plan  # noqa: E402
from planner.planning.iterative import plan_iterative  # noqa: E402
from planner.planning.validity import ValidityChecker  # noqa: E402
from planner.scenario import load_scenario  # noqa: E402


def _save(fig, path):
    return save_figure_atomic(fig, path, dpi=110, bbox_inches="tight")


def check(sc, path) -> dict:
    """Independent check of a planned path: states and edges with the validity checker."""
    payloads = sc.payloads()
    checkers = {k: ValidityChecker(sc, payloads[k]) for k in range(len(sc.waypoints))}
    cfgs = path.configurations()
    bad_states, bad_edges, margin_err = [], [], 0.0
    for i, (c, s) in enumerate(zip(cfgs, path.states)):
        ch = checkers[s.segment]
        v = ch.explain(c)
        if not v.valid:
            bad_states.append(f"{i}: {v.reason} {v.detail}")
        margin_err = max(margin_err, abs(v.margin - s.margin))
        if i and not ch.motion(cfgs[i - 1], c):
            bad_edges.append(i)
    ends = []
    for k, wp in enumerate(sc.waypoints):
        idx = [i for i, s in enumerate(path.states) if s.segment == k]
        if idx:
            ends.append(bool(np.allclose(path.states[idx[-1]].platform, wp.platform)))
    return {"states_checked": len(cfgs), "invalid_states": bad_states[:10], "n_invalid_states": len(bad_states),
            "invalid_edges": bad_edges[:10], "n_invalid_edges": len(bad_edges),
            "max_margin_error": margin_err, "segments_end_on_waypoints": all(ends) and bool(ends),
            "valid": not bad_states and not bad_edges}


def plot_phase1(sc, path, target: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.5))
    for st in path.extra.get("segments", []):
        mu = [np.nan if v is None or v < -1e5 else v for v in st.get("mu_history", [])]
        if mu:
            ax.plot(np.arange(1, len(mu) + 1), mu, "-o", ms=3, label=f"to way-point {st['segment'] + 1}")
    ax.axhline(sc.planning.margin_min, color="tab:red", ls="--", label="margin_min")
    ax.set_xlabel("iteration k of Algorithm 1")
    ax.set_ylabel("mu with the platform at the next way-point")
    ax.set_title(f"{sc.name}: greedy base search (thesis Fig. 6.10e)")
    ax.legend(fontsize=7)
    _save(fig, target)
    plt.close(fig)


def run(name: str, out: Path) -> dict:
    sc = load_scenario(name)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    path = plan_iterative(sc)
    wall = time.perf_counter() - t0
    path.to_json(out / "path.json")
    if path.states:
        plot_plan(sc, path, out / "plan.png")
        plot_margin(sc, path, out / "margin.png")
        plot_phase1(sc, path, out / "phase1_mu.png")
    verdict = check(sc, path) if path.states else {"valid": False, "states_checked": 0}
    segs = [{k: st.get(k) for k in ("segment", "iterations", "stop", "samples", "smoothing_level", "platform_search",
                                    "min_margin", "time", "validity_checks", "combinations")}
            for st in path.extra.get("segments", [])]
    return {"scenario": name, "status": path.status, "reason": path.reason, "wall_time": wall,
            "planning_time": path.planning_time, "states": len(path.states),
            "min_margin": float(path.margins.min()) if path.states else None,
            "margin_min": sc.planning.margin_min, "segments": segs, "check": verdict,
            "out": str(out)}


def summary_md(rows: list[dict]) -> str:
    lines = ["# Iterative planner (thesis 6.3, Algorithms 1 and 2)", "",
             "Command: `python scripts/reproduce_iterative.py`", "",
             "| scenario | status | planning time [s] | states | min mu | margin_min | independent check |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        mu = f"{r['min_margin']:.3f}" if r["min_margin"] is not None else "-"
        ok = "valid" if r["check"].get("valid") else "INVALID"
        lines.append(f"| {r['scenario']} | {r['status']} | {r['planning_time']:.2f} | {r['states']} | {mu} | "
                     f"{r['margin_min']:g} | {ok} ({r['check'].get('states_checked', 0)} states and edges) |")
    for r in rows:
        lines += ["", f"## {r['scenario']}", ""]
        if r["reason"]:
            lines += [f"Failed: {r['reason']}", ""]
        lines += ["| segment | iterations | stop | samples | smoothing [m] | platform search | min mu | time [s] |",
                  "|---|---|---|---|---|---|---|---|"]
        for s in r["segments"]:
            lvl = "raw" if s.get("smoothing_level") is None else f"{s['smoothing_level']:g}"
            mm = f"{s['min_margin']:.3f}" if s.get("min_margin") is not None else "-"
            lines.append(f"| {s['segment'] + 1} | {s.get('iterations')} | {s.get('stop')} | {s.get('samples')} | {lvl} | "
                         f"{s.get('platform_search', '-')} | {mm} | {s.get('time', 0):.2f} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default="results/iterative")
    ap.add_argument("--also", nargs="*", default=["mopick_test", "mopick_experiment"],
                    help="other scenarios to plan into OUT/<scenario>/ (default: mopick_test mopick_experiment)")
    args = ap.parse_args(argv)
    out = Path(args.out)
    rows = [run("mopick_iterative", out)]
    for name in args.also:
        rows.append(run(name, out / name))
    out.mkdir(parents=True, exist_ok=True)
    write_text_atomic(out / "summary.json", json.dumps(rows, indent=1))
    write_text_atomic(out / "summary.md", summary_md(rows))
    for r in rows:
        mu = f"{r['min_margin']:.3f}" if r["min_margin"] is not None else "-"
        print(f"{r['scenario']}: {r['status']} in {r['planning_time']:.2f} s, {r['states']} states, min mu {mu}, "
              f"check {'valid' if r['check'].get('valid') else 'INVALID'}" + (f" ({r['reason']})" if r["reason"] else ""))
    return 0 if all(r["status"] == "exact" and r["check"].get("valid") for r in rows) else 1


if __name__ == "__main__":
    raise SystemExit(main())
