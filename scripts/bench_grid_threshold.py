"""Where the broad phase's obstacle grid starts to pay (``INDEX_MIN_OBSTACLES`` in
planner/collision/broad_phase.py): the compiled broad phase
(:func:`planner.collision.broad_phase.may_collide_at`, in a compiled loop over
precomputed cable geometry, so Python's per-call cost does not hide the difference) with
the grid and with the scan of every obstacle, side by side on the same states, for
mopick_test with N extra shelves (``scripts/bench_scaling.py``'s generator) and for the
shipped scenarios with the grid forced.

States: uniform in a box around the start (``--spread`` of the state space's extent, as
``scripts/bench_planning.py``'s edge walk draws its end points), those within the bounds,
the same for both; nanoseconds per call are the median of ``--repeats`` passes, the
variants taking turns. ``--edges K`` (K > 0) also measures the full validity check rate of
``scripts/bench_planning.py``'s edge walk (K edges; OMPL calling the compiled check from
Python, as the planners do) on the shipped scenarios, as shipped (the grid from
INDEX_MIN_OBSTACLES obstacles on) and with every obstacle scanned, taking turns (ABBA)
``--repeats`` times (median).

Usage: python scripts/bench_grid_threshold.py [--counts 0,4,8,16,32,64,128,1000] [--states 20000]
       [--spread 0.6] [--repeats 5] [--edges 0]
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
import time
from pathlib import Path

import numpy as np
from numba import njit

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "scripts"))

from planner.collision.broad_phase import may_collide_at  # noqa: E402


@njit(cache=True)
def _loop(A, B, L, U, P, BS, cable_base, tables, out):
    for q in range(A.shape[0]):
        out[q, 0], out[q, 1], out[q, 2] = may_collide_at(A[q], B[q], L[q], U[q], P[q], BS[q], cable_base, tables)


def time_checks(scenario, states: int, spread: float, repeats: int) -> dict:
    from planner.collision.broad_phase import obstacle_grid
    from planner.planning.state_space import StateSpaceMap
    from planner.planning.validity import ValidityChecker
    from planner.statics.frames import platform_frame
    from planner.statics.geometry import cable_geometry

    smap = StateSpaceMap(scenario)
    world = ValidityChecker(scenario).world
    ra = scenario.robot.arrays
    rng = np.random.default_rng(1)
    v0 = smap.config_to_vector(scenario.start)
    half = spread * (smap.high - smap.low) / np.max(smap.high - smap.low)
    geo = [[] for _ in range(6)]
    while len(geo[0]) < states:
        v = np.clip(v0 + rng.uniform(-half, half), smap.low, smap.high)
        if not smap.in_bounds(v):
            continue
        c = smap.vector_to_config(v)
        pose, bases = np.ascontiguousarray(c.platform, dtype=float), np.ascontiguousarray(c.bases, dtype=float)
        a, b, L, u = cable_geometry(ra, pose, bases)
        for lst, x in zip(geo, (a, b, L, u, platform_frame(ra.model_code, pose)[0], bases)):
            lst.append(x)
    geo = [np.ascontiguousarray(np.array(x, dtype=float)) for x in geo]
    grid = obstacle_grid(world.box_table, min_count=0)
    cable_base = np.ascontiguousarray(ra.cable_base, dtype=np.int64)
    variants = {"grid": grid, "scan": (np.zeros(5), np.zeros(1, dtype=np.int64))}
    codes = {name: np.empty((states, 3), dtype=np.int64) for name in variants}
    ts = {name: [] for name in variants}
    for _ in range(repeats + 1):  # the variants in turn; the first pass compiles or loads
        for name, g in variants.items():
            t0 = time.perf_counter()
            _loop(*geo, cable_base, (*world.tables[:11], g, world.tables[12]), codes[name])
            ts[name].append(time.perf_counter() - t0)
    out = {name: 1e9 * float(np.median(t[1:])) / states for name, t in ts.items()}
    assert np.array_equal(codes["grid"], codes["scan"])
    out["cells"] = int(grid[0][3] * grid[0][4])
    out["valid_share"] = float(np.mean(codes["grid"][:, 0] == 0))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--counts", default="0,4,8,16,32,64,128,1000")
    ap.add_argument("--states", type=int, default=20000)
    ap.add_argument("--spread", type=float, default=0.6)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--edges", type=int, default=0)
    args = ap.parse_args(argv)
    from bench_scaling import with_shelves

    from planner.scenario import load_scenario

    print(f"load average {os.getloadavg()[0]:.2f}")
    cases = [(f"mopick_test + {n} shelves", with_shelves(load_scenario("mopick_test"), n))
             for n in (int(v) for v in args.counts.split(",") if v)]
    cases += [(name, load_scenario(name)) for name in ("mopick_iterative", "warehouse", "fastkit_shelf")]
    print(f"{'case':32s} {'obstacles':>9s} {'cells':>6s} {'free':>5s} {'scan [ns]':>10s} {'grid [ns]':>10s}")
    for label, sc in cases:
        r = time_checks(sc, args.states, args.spread, args.repeats)
        print(f"{label:32s} {len(sc.obstacles):9d} {r['cells']:6d} {r['valid_share']:5.2f} {r['scan']:10.0f} "
              f"{r['grid']:10.0f}", flush=True)
    if args.edges > 0:
        edge_walk(args.edges, args.repeats)
    print(f"load average {os.getloadavg()[0]:.2f}")
    return 0


def edge_walk(edges: int, repeats: int) -> None:
    """Full checks/s of bench_planning's edge walk on the shipped scenarios, as shipped and
    with every obstacle scanned, alternating."""
    from bench_planning import SCENARIOS, edge_check_rate
    from bench_scaling import full_scan

    from planner.collision.broad_phase import INDEX_MIN_OBSTACLES
    from planner.scenario import load_scenario

    print(f"\nedge walk, {edges} edges, full checks/s (median of {repeats}); grid from {INDEX_MIN_OBSTACLES} obstacles")
    print(f"{'scenario':20s} {'obstacles':>9s} {'as shipped':>11s} {'every obstacle':>15s}")
    for name in (*SCENARIOS, "warehouse"):
        sc = load_scenario(name)
        rates = {"shipped": [], "scan": []}
        for r in range(repeats):
            for kind in (("shipped", "scan") if r % 2 == 0 else ("scan", "shipped")):  # ABBA: no order bias
                with full_scan() if kind == "scan" else contextlib.nullcontext():
                    rates[kind].append(edge_check_rate(sc, edges=edges)["full"]["checks_per_second"])
        print(f"{name:20s} {len(sc.obstacles):9d} {np.median(rates['shipped']):11.0f} {np.median(rates['scan']):15.0f}",
              flush=True)


if __name__ == "__main__":
    raise SystemExit(main())
