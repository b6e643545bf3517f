"""Path lengths of the iterative, transcription and hybrid planners (thesis Fig. 6.15) and
of RRTConnect, on the MoPICK scenarios, with the thesis' weights and at equal margin.

Usage: python scripts/compare_planners.py [--scenarios mopick_test,mopick_experiment,mopick_iterative]
       [--seed 1] [--out results/compare] [--replot]

Per scenario it runs
- the four planners as the scenario files configure them (transcription and hybrid with
  the thesis' weights k3 = 0.4, k4 = 0.6);
- the comparison at equal margin: the transcription and the hybrid planner (RRTConnect
  seed) required to keep mu >= the iterative path's least margin at every
  step, with base motion weighted k4 = EQUAL_MARGIN_K4;
- a sweep of k4 (K4_SWEEP) at the scenario's margin_min: the trade-off between base path
  length and least margin.
Writes OUT/compare.json, OUT/compare.md, OUT/base_lengths.png (per-base path length by
planner and scenario) and OUT/length_vs_margin.png atomically; ``--replot`` redraws the
figures from OUT/compare.json without planning.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from planner.atomic import save_figure_atomic, write_text_atomic  # noqa: E402

PLANNERS = ("iterative", "transcription", "hybrid", "RRTConnect")
#: base-motion weight of the equal-margin comparison (the thesis' is 0.6)
EQUAL_MARGIN_K4 = 60.0
#: base-motion weights of the trade-off sweep (0.6 is the thesis' run above)
K4_SWEEP = (2.0, 6.0, 20.0, 60.0)
#: labels of the runs drawn as bars in base_lengths.png
BAR_LABELS = ("iterative", "transcription", "transcription, equal margin", "hybrid, equal margin", "RRTConnect")


def _run(sc, label: str, planner: str, seed: int, group: str, **opts) -> dict:
    from planner.planning.multi_segment import plan_scenario
    from planner.planning.path import path_lengths

    t0 = time.perf_counter()
    p = plan_scenario(sc, planner, None, seed, **opts)
    wall = time.perf_counter() - t0
    L = path_lengths(p, sc.robot.platform.model.pose_coords) if p.ok else None
    row = {"scenario": sc.name, "planner": label, "group": group, "options": opts, "ok": p.ok, "reason": p.reason,
           "time": wall, "platform_length": L and L.platform, "base_length": L and L.bases,
           "per_base": list(L.per_base) if p.ok else None,
           "min_margin": float(p.margins.min()) if p.ok else None, "k4": p.extra.get("k4"),
           "margin_repairs": len(p.extra.get("margin_repairs", [])),
           "states": len(p.states), "bases": [b.name for b in sc.robot.bases]}
    print(f"{sc.name} {label}: {p.status} in {wall:.2f} s"
          + (f", platform {L.platform:.2f} m, bases {L.bases:.2f} m, min mu {p.margins.min():.3f}"
             if p.ok else f": {p.reason}"), flush=True)
    return row


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenarios", default="mopick_test,mopick_experiment,mopick_iterative")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", default="results/compare")
    ap.add_argument("--replot", action="store_true", help="redraw the figures from OUT/compare.json")
    args = ap.parse_args(argv)
    from planner.scenario import load_scenario

    out = Path(args.out)
    if args.replot:
        _figures(json.loads((out / "compare.json").read_text())["runs"], out)
        return 0
    out.mkdir(parents=True, exist_ok=True)
    rows, verdicts = [], []
    for name in args.scenarios.split(","):
        sc = load_scenario(name)
        runs = [_run(sc, pl, pl, args.seed, "thesis") for pl in PLANNERS]
        it = runs[0]
        if it["ok"]:
            mu_eq = it["min_margin"]
            eq = {"k4": EQUAL_MARGIN_K4, "margin_min": mu_eq}
            runs.append(_run(sc, "transcription, equal margin", "transcription", args.seed, "equal margin", **eq))
            runs.append(_run(sc, "hybrid, equal margin", "hybrid", args.seed, "equal margin", **eq))
            for r in runs[-2:]:
                if r["ok"]:
                    verdicts.append(f"{name}: {r['planner']} (mu >= {mu_eq:.3f} at every step): bases "
                                    f"{r['base_length']:.2f} m against the iterative planner's {it['base_length']:.2f} m "
                                    f"({r['base_length'] / it['base_length']:.2f}x, "
                                    f"{'shorter' if r['base_length'] < it['base_length'] else 'NOT shorter'})")
                else:
                    verdicts.append(f"{name}: {r['planner']} failed: {r['reason']}")
        else:
            verdicts.append(f"{name}: no equal-margin comparison, the iterative planner failed: {it['reason']}")
        runs += [_run(sc, f"transcription k4={k4:g}", "transcription", args.seed, "sweep", k4=k4) for k4 in K4_SWEEP]
        rows += runs
    write_text_atomic(out / "compare.json", json.dumps({"seed": args.seed, "equal_margin_k4": EQUAL_MARGIN_K4,
                                                        "runs": rows, "verdicts": verdicts}, indent=1))
    lines = ["# Path lengths by planner (thesis Fig. 6.15)", "",
             f"`python scripts/compare_planners.py --seed {args.seed}`. Base length = sum over the bases of each base's "
             "path length in x, y; min mu = least capacity margin over the path's states [N].", "",
             "- iterative, transcription, hybrid, RRTConnect: as the scenario files configure them; the transcription "
             "and hybrid (RRTConnect seed, same seed) with the thesis' weights k3 = 0.4 on the margin, k4 = 0.6 on the "
             "squared base steps.",
             f"- equal margin: the transcription and the hybrid planner (RRTConnect seed) with "
             f"mu >= the iterative path's least margin at every step and k4 = {EQUAL_MARGIN_K4:g}.",
             "- transcription k4=K: base-motion weight K at the scenario's margin_min (the trade-off).", "",
             "## At equal margin", ""] + [f"- {v}" for v in verdicts] + ["",
             "## All runs", "",
             "| scenario | planner | status | time [s] | platform path [m] | base paths, total [m] | min mu | margin repairs |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if r["ok"]:
            lines.append(f"| {r['scenario']} | {r['planner']} | solved | {r['time']:.2f} | {r['platform_length']:.2f} | "
                         f"{r['base_length']:.2f} | {r['min_margin']:.3f} | {r['margin_repairs']} |")
        else:
            lines.append(f"| {r['scenario']} | {r['planner']} | failed: {r['reason']} | {r['time']:.2f} | - | - | - | "
                         f"{r['margin_repairs']} |")
    write_text_atomic(out / "compare.md", "\n".join(lines) + "\n")
    _figures(rows, out)
    print("\n".join(lines))
    return 0


def _figures(rows: list[dict], out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    scen = list(dict.fromkeys(r["scenario"] for r in rows))
    fig, axes = plt.subplots(1, len(scen), figsize=(5 * len(scen), 3.6), squeeze=False)
    for ax, name in zip(axes[0], scen):
        rs = [r for lab in BAR_LABELS for r in rows if r["scenario"] == name and r["ok"] and r["planner"] == lab]
        if not rs:
            continue
        nb = len(rs[0]["per_base"])
        w = 0.8 / len(rs)
        for k, r in enumerate(rs):
            ax.bar(np.arange(nb) + k * w, r["per_base"], w, label=r["planner"])
        ax.set_xticks(np.arange(nb) + 0.4 - w / 2)
        ax.set_xticklabels(rs[0]["bases"])
        ax.set_ylabel("base path length [m]")
        ax.set_ylim(0, 1.45 * max(max(r["per_base"]) for r in rs))  # room for the legend
        ax.set_title(name)
        ax.legend(fontsize=7, ncol=2, loc="upper center")
    fig.tight_layout()
    save_figure_atomic(fig, out / "base_lengths.png", dpi=110)
    plt.close(fig)

    fig, axes = plt.subplots(1, len(scen), figsize=(5 * len(scen), 3.6), squeeze=False)
    for ax, name in zip(axes[0], scen):
        rs = [r for r in rows if r["scenario"] == name and r["ok"]]
        sweep = sorted((r for r in rs if r["planner"] == "transcription" or r["group"] == "sweep"),
                       key=lambda r: r["k4"])
        if sweep:
            ax.plot([r["min_margin"] for r in sweep], [r["base_length"] for r in sweep], "o:", color="tab:orange",
                    label="transcription, k4 sweep (k4 order)")
            for r in sweep:
                ax.annotate(f"k4={r['k4']:g}", (r["min_margin"], r["base_length"]), fontsize=6,
                            xytext=(3, 3), textcoords="offset points")
        styles = {"iterative": dict(marker="s", color="black", ms=8),
                  "RRTConnect": dict(marker="^", color="tab:gray", ms=8),
                  "hybrid": dict(marker="v", color="tab:green", ms=8),
                  "transcription, equal margin": dict(marker="*", color="tab:red", ms=15),
                  "hybrid, equal margin": dict(marker="o", color="tab:purple", ms=9, mfc="none", mew=1.5)}
        for lab, st in styles.items():
            for r in rs:
                if r["planner"] == lab:
                    ax.plot(r["min_margin"], r["base_length"], ls="none", label=lab, **st)
        ax.set_xlabel("least capacity margin mu [N]")
        ax.set_ylabel("base paths, total [m]")
        ax.set_title(name)
        ax.legend(fontsize=7)
    fig.tight_layout()
    save_figure_atomic(fig, out / "length_vs_margin.png", dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
