"""Benchmark: the compiled capacity margin (planner/wrench/fast_margin.py) against the
reference hyperplane shifting method and Qhull's hull path, with their margins compared.

For each shipped robot, random configurations around its nominal one (platform poses in a
box between the bases, bases jittered; some RWS fall outside the AWS) and two required
wrench sets: ``weight`` (the platform's static wrench, one point) and ``box`` (a box of
half-widths around it, 2^n vertices). Timed in the same run, after warm-up (numba compile
or cache load excluded):

* ``fast batch``: ``capacity_margins(robot, poses, bases, rws)`` on K configurations
  (K = 100,000 for MoPICK), all numba threads; median of several repeats;
* ``fast single``: ``capacity_margin_fast(robot, pose, bases, rws)``, median over
  thousands of calls (each call timed alone);
* ``hsm`` and ``hull``: ``capacity_margin(robot, config, rws, method=...)`` on a subset. That
  call computes two margins (with the base conditions and the cable-limits-only one), so the
  like-for-like reference, ``hsm (bases)`` and ``hull (bases)``, runs the same reference
  functions for the base-condition margin only; ratios are given against both.

Margins: fast against both references on the subset, per RWS: the largest |difference|
where the reference is inside (mu > 0), sign agreement where it is outside, agreement of
-inf (empty tension sets).

Usage: python scripts/bench_margin.py [--quick] [--out results/bench_margin]
Writes ``bench_margin.json`` and ``bench_margin.md`` (each written to a .tmp file, then
renamed).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

import numba
import numpy as np

import planner
from planner.model.config import Configuration
from planner.statics.snapshot import statics_at
from planner.studies.nominal import HALF_WIDTHS, NOMINAL, sample_configurations
from planner.wrench import capacity_margin, required_wrench_set
from planner.wrench.aws_hrep import WrenchFacets, aws_facets
from planner.wrench.aws_vrep import aws_hull
from planner.wrench.capacity_margin import margin_from_facets
from planner.wrench.fast_margin import capacity_margin_fast, capacity_margins, evaluator
from planner.wrench.tension_space import tension_spaces
from planner.atomic import write_text_atomic

ROOT = Path(__file__).resolve().parents[1]

#: (batch K, single-call count, reference subset) per robot
SIZES = {"mopick": (100_000, 3000, 300), "fastkit": (2000, 1000, 40),
         "planar_2base_4cable": (20_000, 2000, 200), "planar_4base_8cable": (5000, 1000, 60),
         "spatial_4base_8cable": (2000, 500, 30)}
QUICK = {"mopick": (20_000, 1000, 60), "fastkit": (300, 200, 6), "planar_2base_4cable": (2000, 300, 30),
         "planar_4base_8cable": (500, 200, 10), "spatial_4base_8cable": (300, 100, 5)}
#: the issue's aims
AIMS = {"mopick": {"batch_per_s": 1_000_000, "single_us": 10.0, "ratio_hull": 50.0},
        "fastkit": {"single_us": 2000.0, "ratio_hull": 50.0}}


def rws_of(robot, P, B, kind: str, name: str) -> np.ndarray:
    """(K, q, n) RWS vertices per configuration."""
    half = HALF_WIDTHS[name] if kind == "box" else None
    return np.array([required_wrench_set(robot, Configuration.of(robot, P[k], B[k]), 0.0, half)
                     for k in range(len(P))])


def reference_bases_only(robot, cfg, rws, method: str) -> float:
    """The reference margin with the base conditions only (what the fast path computes)."""
    s = statics_at(robot, cfg)
    spaces = tension_spaces(robot, s, True)
    if method == "hull":
        hull = aws_hull(s.W, spaces)
        facets = WrenchFacets(hull.normals, hull.offsets, tuple(() for _ in hull.offsets))
    else:
        facets = aws_facets(s.W, spaces, robot.m)
    return margin_from_facets(facets, rws)[0]


def compare(mu: np.ndarray, ref: np.ndarray) -> dict:
    inf_ref, inf_mu = np.isneginf(ref), np.isneginf(mu)
    fin = np.isfinite(ref) & np.isfinite(mu)
    inside = fin & (ref > 0)
    outside = fin & (ref < 0)
    return {
        "configurations": int(len(ref)),
        "inside": int(inside.sum()),
        "max_abs_diff_inside": float(np.abs(mu[inside] - ref[inside]).max(initial=0.0)),
        "outside": int(outside.sum()),
        "sign_agree_outside": int((mu[outside] < 0).sum()),
        "max_abs_diff_outside": float(np.abs(mu[outside] - ref[outside]).max(initial=0.0)),
        "minus_inf_ref": int(inf_ref.sum()),
        "minus_inf_agree": int((inf_ref == inf_mu).sum()),
    }


def bench_robot(name: str, sizes, repeats: int, rng: np.random.Generator, log) -> dict:
    robot = planner.load_robot(name)
    K, n_single, n_ref = sizes
    P, B = sample_configurations(name, K, rng)
    ev = evaluator(robot)
    out = {"robot": robot.name, "file": name, "n": robot.n, "m": robot.m, "p": robot.p,
           "path": "zonotope" if ev.zonotope else "general", "batch_K": K, "single_calls": n_single,
           "reference_configurations": n_ref, "rws": {}}
    for kind in ("weight", "box"):
        rws = rws_of(robot, P, B, kind, name)
        q = rws.shape[1]
        # warm up: compile or load every kernel with the argument types used below
        capacity_margins(robot, P[:4], B[:4], rws[:4])
        capacity_margin_fast(robot, P[0], B[0], rws[0])
        t_batch = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            mu_all = capacity_margins(robot, P, B, rws)
            t_batch.append(time.perf_counter() - t0)
        t_batch = np.array(t_batch)
        ts = np.empty(n_single)
        mu_single = np.empty(n_single)
        for k in range(n_single):
            pk, bk, wk = P[k], B[k], rws[k]
            t0 = time.perf_counter()
            mu_single[k] = capacity_margin_fast(robot, pk, bk, wk)
            ts[k] = time.perf_counter() - t0
        assert np.array_equal(mu_single, mu_all[:n_single]), "batch and single calls differ"
        # references on the first n_ref configurations
        refs = {"hsm": np.empty(n_ref), "hull": np.empty(n_ref)}
        times = {"hsm": np.empty(n_ref), "hull": np.empty(n_ref),
                 "hsm_bases": np.empty(n_ref), "hull_bases": np.empty(n_ref)}
        cfgs = [Configuration.of(robot, P[k], B[k]) for k in range(n_ref)]
        for method in ("hsm", "hull"):
            capacity_margin(robot, cfgs[0], rws[0], method=method)  # warm up
            for k in range(n_ref):
                t0 = time.perf_counter()
                refs[method][k] = capacity_margin(robot, cfgs[k], rws[k], method=method).margin
                times[method][k] = time.perf_counter() - t0
                t0 = time.perf_counter()
                rb = reference_bases_only(robot, cfgs[k], rws[k], method)
                times[method + "_bases"][k] = time.perf_counter() - t0
                assert rb == refs[method][k] or abs(rb - refs[method][k]) < 1e-12
        med_single = float(np.median(ts))
        res = {
            "q": int(q),
            "batch_s_median": float(np.median(t_batch)),
            "batch_s_best": float(t_batch.min()),
            "batch_per_s_median": float(K / np.median(t_batch)),
            "batch_per_s_best": float(K / t_batch.min()),
            "batch_us_per_config": float(np.median(t_batch) / K * 1e6),
            "single_us_median": med_single * 1e6,
            "single_us_mean": float(ts.mean() * 1e6),
            "single_us_p10": float(np.percentile(ts, 10) * 1e6),
            "single_us_p90": float(np.percentile(ts, 90) * 1e6),
            "reference_ms_median": {k: float(np.median(v) * 1e3) for k, v in times.items()},
            "ratio_single": {k: float(np.median(v) / med_single) for k, v in times.items()},
            "ratio_batch": {k: float(np.median(v) / (np.median(t_batch) / K)) for k, v in times.items()},
            "inside_fraction_batch": float(np.mean(mu_all > 0)),
            "vs_hsm": compare(mu_all[:n_ref], refs["hsm"]),
            "vs_hull": compare(mu_all[:n_ref], refs["hull"]),
        }
        out["rws"][kind] = res
        log(f"{name:22s} {kind:6s} batch {res['batch_per_s_median']:12,.0f}/s  single {med_single * 1e6:8.1f} us  "
            f"hsm {res['reference_ms_median']['hsm']:8.2f} ms  hull {res['reference_ms_median']['hull']:8.2f} ms  "
            f"max|d| in {max(res['vs_hsm']['max_abs_diff_inside'], res['vs_hull']['max_abs_diff_inside']):.1e}")
    return out


def aims_of(results: dict) -> list[dict]:
    rows = []
    for name, aim in AIMS.items():
        if name not in results:
            continue
        r = results[name]["rws"]["weight"]
        if "batch_per_s" in aim:
            rows.append({"robot": name, "aim": f">= {aim['batch_per_s']:,} configurations/s batched",
                         "measured": f"{r['batch_per_s_median']:,.0f}/s (best {r['batch_per_s_best']:,.0f}/s)",
                         "met": r["batch_per_s_median"] >= aim["batch_per_s"]})
        rows.append({"robot": name, "aim": f"<= {aim['single_us']:g} us single configuration",
                     "measured": f"{r['single_us_median']:.1f} us", "met": r["single_us_median"] <= aim["single_us"]})
        worst = min(r["ratio_single"]["hull_bases"], r["ratio_batch"]["hull_bases"])
        rows.append({"robot": name, "aim": f">= {aim['ratio_hull']:g}x faster than the hull path",
                     "measured": (f"single {r['ratio_single']['hull_bases']:,.0f}x, batch "
                                  f"{r['ratio_batch']['hull_bases']:,.0f}x (bases-only hull); "
                                  f"{r['ratio_single']['hull']:,.0f}x / {r['ratio_batch']['hull']:,.0f}x "
                                  f"(full capacity_margin call)"),
                     "met": worst >= aim["ratio_hull"]})
        agree = all(r2["vs_" + m]["max_abs_diff_inside"] <= 1e-9
                    and r2["vs_" + m]["sign_agree_outside"] == r2["vs_" + m]["outside"]
                    and r2["vs_" + m]["minus_inf_agree"] == r2["vs_" + m]["configurations"]
                    for r2 in results[name]["rws"].values() for m in ("hsm", "hull"))
        rows.append({"robot": name, "aim": "identical margins (inside 1e-9, outside same sign)",
                     "measured": "yes" if agree else "NO", "met": agree})
    return rows


def markdown(doc: dict) -> str:
    env = doc["environment"]
    lines = ["# Capacity margin: compiled fast path against the reference", "",
             f"Generated by `python scripts/bench_margin.py{' --quick' if doc['quick'] else ''}` on "
             f"{env['cpu_count']} CPUs, numba {env['numba']} with **{env['numba_threads']} threads** "
             f"({env['threading_layer']} layer), Python {env['python']}, numpy {env['numpy']}. "
             f"Load average before / after: {env['loadavg_before']} / {env['loadavg_after']} "
             "(other jobs on the machine slow the batched figures).", "",
             "Times exclude numba compilation (every kernel is warmed up first). *batch*: "
             "`capacity_margins` over K configurations, median of repeats; *single*: "
             "`capacity_margin_fast`, median (mean) over single calls, Python call overhead "
             "included (the general path's cost varies with how many base rows touch the "
             "tension sets, so its mean exceeds its median); *hsm* / *hull*: the reference "
             "`capacity_margin(..., method=...)` (it computes the base-condition and the "
             "cable-limits-only margin), *(bases)*: the same reference functions for the "
             "base-condition margin alone, like for like with the fast path. Ratios: reference "
             "median time over the fast single-call median (and over the batch time per "
             "configuration).", "",
             "| robot | path | RWS | batch K | batch configs/s | batch us/config | single us (mean) | hsm ms | hsm (bases) ms | hull ms | hull (bases) ms | hull (bases) / single | hull (bases) / batch | hull / single |",
             "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in doc["robots"].values():
        for kind, x in r["rws"].items():
            rm = x["reference_ms_median"]
            lines.append(
                f"| {r['robot']} | {r['path']} | {kind} (q={x['q']}) | {r['batch_K']:,} | "
                f"{x['batch_per_s_median']:,.0f} | {x['batch_us_per_config']:.2f} | "
                f"{x['single_us_median']:.1f} ({x['single_us_mean']:.1f}) | "
                f"{rm['hsm']:.2f} | {rm['hsm_bases']:.2f} | {rm['hull']:.2f} | {rm['hull_bases']:.2f} | "
                f"{x['ratio_single']['hull_bases']:,.0f} | {x['ratio_batch']['hull_bases']:,.0f} | "
                f"{x['ratio_single']['hull']:,.0f} |")
    lines += ["", "## Margins against the references (same configurations)", "",
              "| robot | RWS | reference | configs | inside | max abs diff inside | outside | same sign outside | max abs diff outside | -inf (ref) | -inf agree |",
              "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in doc["robots"].values():
        for kind, x in r["rws"].items():
            for m in ("hsm", "hull"):
                c = x["vs_" + m]
                lines.append(f"| {r['robot']} | {kind} | {m} | {c['configurations']} | {c['inside']} | "
                             f"{c['max_abs_diff_inside']:.1e} | {c['outside']} | {c['sign_agree_outside']} | "
                             f"{c['max_abs_diff_outside']:.1e} | {c['minus_inf_ref']} | {c['minus_inf_agree']} |")
    lines += ["", "## Aims", "", "| robot | aim | measured | met |", "|---|---|---|---|"]
    for a in doc["aims"]:
        lines.append(f"| {a['robot']} | {a['aim']} | {a['measured']} | {'yes' if a['met'] else 'no'} |")
    lines += ["", "Outside the AWS the fast path reports the facet-only value, as the reference HSM; "
              "Qhull's facets agree with it except for rounding. Inside, any supporting plane "
              "gives the same minimum, so the fast path and both references agree to round-off.", ""]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small sizes (a smoke run)")
    ap.add_argument("--robots", default=",".join(NOMINAL), help="comma-separated robot files")
    ap.add_argument("--repeats", type=int, default=7, help="repeats of each batch timing")
    ap.add_argument("--seed", type=int, default=2024)
    ap.add_argument("--out", default=str(ROOT / "results" / "bench_margin"))
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(args.seed)
    load_before = [round(x, 2) for x in os.getloadavg()]
    results = {}
    for name in args.robots.split(","):
        sizes = (QUICK if args.quick else SIZES)[name]
        results[name] = bench_robot(name, sizes, args.repeats, rng, lambda s: print(s, flush=True))
    env = {
        "cpu_count": os.cpu_count(), "numba": numba.__version__, "numba_threads": numba.get_num_threads(),
        "threading_layer": numba.threading_layer(), "python": platform.python_version(),
        "numpy": np.__version__, "machine": platform.machine(), "processor": platform.processor(),
        "loadavg_before": load_before, "loadavg_after": [round(x, 2) for x in os.getloadavg()],
    }
    doc = {"quick": args.quick, "seed": args.seed, "environment": env, "robots": results,
           "aims": aims_of(results)}
    write_text_atomic(out / "bench_margin.json", json.dumps(doc, indent=2) + "\n")
    md = markdown(doc)
    write_text_atomic(out / "bench_margin.md", md)
    print(md)
    return 0


if __name__ == "__main__":
    sys.exit(main())
