"""Benchmark: the iterative planner's collision pre-filter (``_HitFilter.count``, the
platform-path lattice's inner loop) of this tree against another tree, side by side.

Each tree in fresh processes, taking turns: ``count`` of K random configurations (platform
positions over the floor, bases jittered by 1 m around the start layout) in a room, after a
warm-up, median of 30 calls; the pair counts must agree between the trees.

Usage: python scripts/bench_hit_filter.py --old TREE [--room results/robustness/rooms/room-0007.toml]
       [--configurations 400] [--rounds 2]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
from pathlib import Path as FsPath

ROOT = FsPath(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "scripts"))

from compare_kernel_versions import run_in_tree  # noqa: E402

from planner.scenario import load_scenario  # noqa: E402,F401  (the scripts import the package)

CHILD = r"""
import json, sys, time
import numpy as np
from planner.scenario import load_scenario
from planner.planning.iterative import _HitFilter
sc = load_scenario(sys.argv[1])
K = int(sys.argv[2])
f = _HitFilter(sc)
rng = np.random.default_rng(3)
(x0, y0), (x1, y1) = sc.floor
P = np.c_[rng.uniform(x0, x1, K), rng.uniform(y0, y1, K), rng.uniform(0.2, 1.5, K)]
B = np.repeat(np.asarray(sc.start.bases, float)[None], K, 0)
B[:, :, :2] += rng.uniform(-1, 1, B[:, :, :2].shape)
f.count(P, B)
ts = []
for _ in range(30):
    t0 = time.perf_counter()
    n = f.count(P, B)
    ts.append(time.perf_counter() - t0)
print("RESULT " + json.dumps({"ms": float(np.median(ts) * 1e3), "pairs": int(n.sum()), "obstacles": len(sc.obstacles)}))
"""


def run(tree: str, room: str, k: int) -> dict:
    return run_in_tree(CHILD, tree, [room, str(k)], "hf")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--old", required=True)
    ap.add_argument("--room", default=str(ROOT / "results" / "robustness" / "rooms" / "room-0007.toml"))
    ap.add_argument("--configurations", type=int, default=400)
    ap.add_argument("--rounds", type=int, default=2)
    a = ap.parse_args(argv)
    room = str(FsPath(a.room).resolve())
    res: dict[str, list[dict]] = {"old": [], "new": []}
    load0 = os.getloadavg()[0]
    for r in range(a.rounds):
        for label, tree in (("old", a.old), ("new", str(ROOT))) if r % 2 == 0 else (("new", str(ROOT)), ("old", a.old)):
            res[label].append(run(str(FsPath(tree).resolve()), room, a.configurations))
    if len({x["pairs"] for x in res["old"] + res["new"]}) != 1:
        raise SystemExit(f"the trees count different pairs: {res}")
    o = statistics.median(x["ms"] for x in res["old"])
    n = statistics.median(x["ms"] for x in res["new"])
    print(f"count of {a.configurations} configurations in {FsPath(room).name} ({res['new'][0]['obstacles']} obstacles, "
          f"{res['new'][0]['pairs']} pairs): old {o:.3f} ms, new {n:.3f} ms, old / new {o / n:.1f}x "
          f"(medians over {a.rounds} rounds; load {load0:.2f} -> {os.getloadavg()[0]:.2f})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
