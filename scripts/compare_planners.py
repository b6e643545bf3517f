"""Path lengths of the iterative, transcription and hybrid planners (thesis Fig. 6.15) and
of RRTConnect, on the MoPICK scenarios.

Usage: python scripts/compare_planners.py [--scenarios mopick_test,mopick_experiment,mopick_iterative]
       [--seed 1] [--out results/compare]
Writes OUT/compare.json, OUT/compare.md and OUT/base_lengths.png (per-base path length by
planner and scenario) atomically.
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
#: extra transcription runs with a heavier base-motion weight k4 (the thesis' is 0.6)
K4_SWEEP = (6.0, 60.0)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenarios", default="mopick_test,mopick_experiment,mopick_iterative")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", default="results/compare")
    args = ap.parse_args(argv)
    from planner.planning.path import path_lengths
    from planner.planning.multi_segment import plan_scenario
    from planner.scenario import load_scenario

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for name in args.scenarios.split(","):
        sc = load_scenario(name)
        variants = [(pl, pl, {}) for pl in PLANNERS]
        variants += [(f"transcription k4={k4:g}", "transcription", {"k4": k4}) for k4 in K4_SWEEP]
        for label, planner, opts in variants:
            t0 = time.perf_counter()
            p = plan_scenario(sc, planner, None, args.seed, **opts)
            wall = time.perf_counter() - t0
            L = path_lengths(p, sc.robot.platform.model.pose_coords) if p.ok else None
            rows.append({"scenario": name, "planner": label, "ok": p.ok, "reason": p.reason, "time": wall,
                         "platform_length": L and L.platform, "base_length": L and L.bases,
                         "per_base": list(L.per_base) if p.ok else None,
                         "min_margin": float(p.margins.min()) if p.ok else None,
                         "states": len(p.states), "bases": [b.name for b in sc.robot.bases]})
            print(f"{name} {label}: {p.status} in {wall:.2f} s"
                  + (f", platform {L.platform:.2f} m, bases {L.bases:.2f} m, min mu {p.margins.min():.3f}"
                     if p.ok else f": {p.reason}"), flush=True)
    write_text_atomic(out / "compare.json", json.dumps({"seed": args.seed, "runs": rows}, indent=1))
    lines = ["# Path lengths by planner (thesis Fig. 6.15)", "",
             f"`python scripts/compare_planners.py --seed {args.seed}`; hybrid = RRTConnect path (same seed) as the "
             "transcription's initial guess; transcription k4=K: the transcription with base-motion weight K instead of the "
             "thesis' 0.6 (k3 = 0.4 on the margin). Base length = sum over the bases of each base's path length in x, y.", "",
             "| scenario | planner | status | time [s] | platform path [m] | base paths, total [m] | min mu |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        if r["ok"]:
            lines.append(f"| {r['scenario']} | {r['planner']} | solved | {r['time']:.2f} | {r['platform_length']:.2f} | "
                         f"{r['base_length']:.2f} | {r['min_margin']:.3f} |")
        else:
            lines.append(f"| {r['scenario']} | {r['planner']} | failed: {r['reason']} | {r['time']:.2f} | - | - | - |")
    write_text_atomic(out / "compare.md", "\n".join(lines) + "\n")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    scen = list(dict.fromkeys(r["scenario"] for r in rows))
    fig, axes = plt.subplots(1, len(scen), figsize=(5 * len(scen), 3.6), squeeze=False)
    for ax, name in zip(axes[0], scen):
        rs = [r for r in rows if r["scenario"] == name and r["ok"]]
        if not rs:
            continue
        nb = len(rs[0]["per_base"])
        w = 0.8 / len(rs)
        for k, r in enumerate(rs):
            ax.bar(np.arange(nb) + k * w, r["per_base"], w, label=r["planner"])
        ax.set_xticks(np.arange(nb) + 0.4 - w / 2)
        ax.set_xticklabels(rs[0]["bases"])
        ax.set_ylabel("base path length [m]")
        ax.set_title(name)
        ax.legend(fontsize=7)
    fig.tight_layout()
    save_figure_atomic(fig, out / "base_lengths.png", dpi=110)
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
