"""What a new user's first run costs: from a fresh install to the first planned path.

In one run of this script, on this machine:

1. a fresh virtual environment gets the project installed as a user would (a wheel built
   from this checkout, ``pip install -c constraints.txt``; packages come from pip's cache
   when it has them, so the install time is a lower bound for a machine that downloads);
2. each command below runs cold (an empty numba cache: every kernel is compiled) and then
   warm (the same command again: kernels loaded from the cache), from a directory outside
   the checkout, for this checkout and for a baseline revision (``--baseline REF``, default
   73f95c8, the last commit before the first-run work; run from its source tree with the
   same environment);
3. the time to the first planned path is install + the cold ``mcdpr plan mopick_experiment``.

Target (issue 12): cold first ``mcdpr plan mopick_experiment`` at most 20 s on 2 cores.

Usage: python scripts/bench_first_run.py [--baseline REF|none] [--repeats 1] [--with-job]
       [--out results/first_run]
Writes OUT/first_run.json and OUT/first_run.md atomically.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

BASES = "1.5,1.5,0;-1.5,1.5,0;-1.5,-1.5,0;1.5,-1.5,0"
COMMANDS = {
    "plan mopick_experiment": ["plan", "mopick_experiment", "--time", "5", "--seed", "1", "--out", "plan"],
    "tda mopick": ["tda", "mopick", "--platform", "0.4,0.4,0.4", "--bases", BASES],
}
JOB = {"run warehouse_shift": ["run", "warehouse_shift", "--out", "job"]}


def timed(cmd: list[str], cwd: Path, env: dict) -> tuple[float, subprocess.CompletedProcess]:
    t0 = time.perf_counter()
    r = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True)
    dt = time.perf_counter() - t0
    if r.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed (exit {r.returncode}):\n{r.stderr[-2000:]}")
    return dt, r


def install(tmp: Path) -> tuple[float, Path]:
    """Wheel build + fresh venv + install; (seconds, venv python)."""
    t0 = time.perf_counter()
    whl = tmp / "wheel"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w", str(whl), str(ROOT)], check=True)
    venv = tmp / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    py = venv / "bin" / "python"
    subprocess.run([str(py), "-m", "pip", "install", "-q", "-c", str(ROOT / "constraints.txt"),
                    str(next(whl.glob("*.whl")))], check=True)
    return time.perf_counter() - t0, py


def baseline_tree(ref: str, tmp: Path) -> Path:
    dest = tmp / f"baseline-{ref}"
    dest.mkdir()
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", ref], check=True, capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(dest)], input=archive, check=True)
    return dest


def measure(py: Path, source: Path | None, commands: dict, tmp: Path, label: str, repeats: int) -> dict:
    out = {}
    for name, args in commands.items():
        cold, warm, compiled = [], [], []
        for k in range(repeats):
            work = tmp / f"work-{label}-{k}-{name.replace(' ', '_')}"
            work.mkdir()
            env = {key: v for key, v in os.environ.items() if not key.startswith(("PYTHON", "VIRTUAL_ENV", "MCDPR_"))}
            env["NUMBA_CACHE_DIR"] = str(work / "numba-cache")
            if source is not None:  # the baseline runs from its source tree (its package data lives there)
                env["PYTHONPATH"] = str(source)
            cmd = [str(py), "-m", "planner", *args]
            print(f"{label}: {name} (cold) ...", file=sys.stderr, flush=True)
            dt, r = timed(cmd, work, env)
            cold.append(dt)
            compiled.append(sum(line.startswith("mcdpr:   compiled ") for line in r.stderr.splitlines()))
            dt, _ = timed(cmd, work, env)
            warm.append(dt)
        out[name] = {"cold_s": statistics.median(cold), "warm_s": statistics.median(warm),
                     "cold_runs": cold, "warm_runs": warm, "kernels_announced": compiled[0]}
    return out


def _args_text(args) -> str:
    """The options of this run as typed (defaults left out)."""
    out = ""
    if args.baseline != "73f95c8":
        out += f" --baseline {args.baseline}"
    if args.repeats != 1:
        out += f" --repeats {args.repeats}"
    if args.with_job:
        out += " --with-job"
    if args.out != ROOT / "results" / "first_run":
        out += f" --out {args.out.relative_to(ROOT) if args.out.is_relative_to(ROOT) else args.out}"
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="First-run cost: fresh install to first planned path, cold and warm.")
    ap.add_argument("--baseline", default="73f95c8", help="git revision to compare with, or 'none'")
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--with-job", action="store_true", help="also time the README's main job")
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "first_run")
    args = ap.parse_args(argv)
    from planner.atomic import write_text_atomic

    commands = {**COMMANDS, **(JOB if args.with_job else {})}
    tmp = Path(tempfile.mkdtemp(prefix="mcdpr-first-run-"))
    try:
        print("installing into a fresh virtual environment ...", file=sys.stderr, flush=True)
        install_s, py = install(tmp)
        results = {"this": measure(py, None, commands, tmp, "this", args.repeats)}
        if args.baseline != "none":
            results[args.baseline] = measure(py, baseline_tree(args.baseline, tmp), commands, tmp, args.baseline,
                                             args.repeats)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True,
                          text=True).stdout.strip()
    doc = {"machine": {"cpus": os.cpu_count(), "python": platform.python_version(), "load_after": os.getloadavg()},
           "revision": head, "install_s": install_s, "results": results,
           "first_planned_path_s": install_s + results["this"]["plan mopick_experiment"]["cold_s"]}
    args.out.mkdir(parents=True, exist_ok=True)
    write_text_atomic(args.out / "first_run.json", json.dumps(doc, indent=2) + "\n")
    labels = list(results)
    lines = ["# First run: fresh install to first planned path", "",
             f"Generated by `python scripts/bench_first_run.py{_args_text(args)}` at {head} on "
             f"{os.cpu_count()} CPUs (Python {platform.python_version()}). Cold: an empty numba cache (every kernel "
             "compiled); warm: the same command again (kernels loaded from the cache). Wall times of the whole "
             "command, from a directory outside the checkout. The install (wheel build, fresh venv, "
             f"`pip install -c constraints.txt`, packages from pip's cache) took {install_s:.1f} s; time from a fresh "
             f"install to the first planned path: **{doc['first_planned_path_s']:.1f} s**.", "",
             f"Medians over {args.repeats} run(s) each.", "",
             "| command | " + " | ".join(f"{lab} cold s | {lab} warm s" for lab in labels)
             + (" | cold ratio (this / baseline)" if len(labels) > 1 else "") + " | kernels compiled (this) |",
             "|---|" + "---:|---:|" * len(labels) + ("---:|" if len(labels) > 1 else "") + "---:|"]
    for name in commands:
        row = [f"`mcdpr {name}`"]
        for lab in labels:
            row += [f"{results[lab][name]['cold_s']:.1f}", f"{results[lab][name]['warm_s']:.1f}"]
        if len(labels) > 1:
            row.append(f"{results['this'][name]['cold_s'] / results[labels[1]][name]['cold_s']:.2f}")
        row.append(str(results["this"][name]["kernels_announced"]))
        lines.append("| " + " | ".join(row) + " |")
    write_text_atomic(args.out / "first_run.md", "\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
