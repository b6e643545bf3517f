"""Benchmark: the direct transcription's cold start, each run in a fresh Python process.

For each scenario, ``--repeats`` fresh processes per method, the methods interleaved so
that the machine's load falls on both alike:

* ``assembled``: today's build (each part of the NLP differentiated once, its derivatives
  assembled, :mod:`planner.planning.transcription.derivatives`);
* ``inlined``: the baseline, the same program inlined and differentiated by ``nlpsol``
  (``build(..., assembled=False)``, the build before the assembled derivatives).

Each process loads the scenario and calls ``plan_transcription`` once (the default guess);
reported per method: the NLP build, IPOPT, the rest of the call (guess, check, names) and
the call's total (``total_time``), medians over the repeats, the import time apart, and
the ratio of the medians. The scenarios default to ``mopick_test`` (N = 47, the issue's
cold-start case) and ``mopick_experiment``; any scenario name or file may be given
(e.g. a generated room, with ``--time-limit`` to bound IPOPT).

Writes ``cold_start.json`` and ``cold_start.md`` to ``--out`` (default
results/transcription), atomically, with the load average before and after.

Usage: python scripts/bench_transcription_cold.py [--repeats 5] [--scenarios mopick_test ...]
       [--time-limit S] [--out results/transcription]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path as FsPath

ROOT = FsPath(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from planner.atomic import write_text_atomic  # noqa: E402

#: what a fresh process runs: argv = scenario, method, time limit ("" for none)
CHILD = r"""
import functools, json, sys, time
t0 = time.perf_counter()
from planner.api import load_scenario
from planner.planning.transcription import problem as pb
from planner.planning.transcription.planner import plan_transcription
if sys.argv[2] == "inlined":
    pb.build = functools.partial(pb.build, assembled=False)
sc = load_scenario(sys.argv[1])
t1 = time.perf_counter()
limit = float(sys.argv[3]) if sys.argv[3] else None
p = plan_transcription(sc, time_limit=limit)
e = p.extra
print(json.dumps({"import": t1 - t0, "build": e["build_time"], "solve": e["solve_time"], "total": e["total_time"],
                  "iterations": e["iterations"], "status": e["ipopt_status"], "result": p.status,
                  "n_variables": e["n_variables"], "n_constraints": e["n_constraints"]}))
"""

METHODS = ("assembled", "inlined")


def run_child(scenario: str, method: str, time_limit: float | None) -> dict:
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    out = subprocess.run([sys.executable, "-c", CHILD, scenario, method, "" if time_limit is None else str(time_limit)],
                         capture_output=True, text=True, env=env, cwd=ROOT)
    if out.returncode != 0:
        raise SystemExit(f"{scenario} {method}: the child process failed:\n{out.stderr[-2000:]}")
    rec = json.loads(out.stdout.strip().splitlines()[-1])
    rec["rest"] = rec["total"] - rec["build"] - rec["solve"]
    return rec


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--scenarios", nargs="+", default=["mopick_test", "mopick_experiment"])
    ap.add_argument("--time-limit", type=float, default=None)
    ap.add_argument("--out", default=str(ROOT / "results" / "transcription"))
    a = ap.parse_args(argv)
    if a.repeats < 1:
        ap.error("--repeats must be >= 1")
    load0 = os.getloadavg()
    results = {}
    for name in a.scenarios:
        runs = {m: [] for m in METHODS}
        for r in range(a.repeats):
            for m in (METHODS if r % 2 == 0 else METHODS[::-1]):
                rec = run_child(name, m, a.time_limit)
                runs[m].append(rec)
                print(f"{name} {m} {r + 1}/{a.repeats}: build {rec['build']:.2f} s, IPOPT {rec['solve']:.2f} s "
                      f"({rec['iterations']} it, {rec['status']}), total {rec['total']:.2f} s", flush=True)
        med = {m: {k: statistics.median(x[k] for x in runs[m]) for k in ("import", "build", "solve", "rest", "total")}
               for m in METHODS}
        results[name] = {"runs": runs, "median": med,
                         "ratio_build": med["inlined"]["build"] / med["assembled"]["build"],
                         "ratio_total": med["inlined"]["total"] / med["assembled"]["total"],
                         "n_variables": runs["assembled"][0]["n_variables"],
                         "n_constraints": runs["assembled"][0]["n_constraints"]}
    load1 = os.getloadavg()
    out = FsPath(a.out)
    out.mkdir(parents=True, exist_ok=True)
    doc = {"format": "mcdpr-bench-transcription-cold", "version": 1, "repeats": a.repeats,
           "time_limit": a.time_limit, "load_before": load0, "load_after": load1, "scenarios": results}
    write_text_atomic(out / "cold_start.json", json.dumps(doc, indent=1))
    lines = ["# Transcription cold start (fresh process per run)", "",
             f"`python scripts/bench_transcription_cold.py --repeats {a.repeats} --scenarios {' '.join(a.scenarios)}"
             + (f" --time-limit {a.time_limit:g}" if a.time_limit is not None else "") + "`; "
             f"medians of {a.repeats} runs per method, methods interleaved; load average (1 min) "
             f"{load0[0]:.2f} before, {load1[0]:.2f} after. 'inlined' is the baseline: the same program "
             "inlined and differentiated by nlpsol. Import (Python, numpy, CasADi, the package) is apart.", "",
             "| scenario | vars | rows | method | build [s] | IPOPT [s] | rest [s] | total [s] | import [s] |",
             "|---|---:|---:|---|---:|---:|---:|---:|---:|"]
    for name, r in results.items():
        for m in METHODS:
            md = r["median"][m]
            lines.append(f"| {name} | {r['n_variables']} | {r['n_constraints']} | {m} | {md['build']:.2f} | "
                         f"{md['solve']:.2f} | {md['rest']:.2f} | {md['total']:.2f} | {md['import']:.2f} |")
    lines += ["", "| scenario | build: inlined / assembled | total: inlined / assembled |", "|---|---:|---:|"]
    lines += [f"| {n} | {r['ratio_build']:.2f}x | {r['ratio_total']:.2f}x |" for n, r in results.items()]
    write_text_atomic(out / "cold_start.md", "\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
