"""Reproduce thesis 6.2 (one degree of kinematic redundancy, FASTKIT task mode) on the
fastkit_shelf scenario with the thesis' parameters (k2 = 2 k1 = 100, t1, t2 <= 10 s,
masses 1 and 2.5 kg, rho_2 in [1.1, 4] m; the robot file's 150 kg bases, 0-45 N, 0.2 m/s
base and 2 m/s cable speeds).

Writes into the output directory (default results/redundancy):
fig6_3a_time_sets.png, fig6_3b_pareto_front.png, fig6_4..6_7_efficiency_P1..P4.png,
pareto_front.json / .csv (every Pareto point with its schedule, mu and nu along it),
time_sets.json (f2 and the reason of unfeasibility on the whole time grid),
summary.json and summary.md.

Usage: python scripts/reproduce_redundancy.py [--out results/redundancy] [--t-step 0.1]
       [--rho-step 0.01] [--check all|chosen] [--reference]
"""

from __future__ import annotations

import argparse
import sys
import time

from planner.redundancy.report import run_study
from planner.redundancy.study import time_grid
from planner.redundancy.task import task_from_scenario
from planner.scenario import load_scenario


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenario", default="fastkit_shelf")
    ap.add_argument("--out", default="results/redundancy")
    ap.add_argument("--t-step", type=float, default=0.1, help="time grid step [s] (default 0.1, as the thesis' points)")
    ap.add_argument("--rho-step", type=float, default=0.01, help="target rho_2 grid spacing [m]")
    ap.add_argument("--check", choices=["all", "chosen"], default="all",
                    help="twist margin along all Pareto schedules (default) or the chosen ones")
    ap.add_argument("--reference", action="store_true", help="mu along the chosen schedules also by the reference HSM")
    args = ap.parse_args(argv)
    scenario = load_scenario(args.scenario)
    task = task_from_scenario(scenario)
    grid = time_grid(args.t_step, float(task.t_max[0]))
    t0 = time.perf_counter()

    def progress(done, total):
        print(f"\r  segments solved {done}/{total} ({time.perf_counter() - t0:.0f} s)", end="", file=sys.stderr)

    s = run_study(task, grid, grid, args.out, h_target=args.rho_step, check=args.check,
                  reference=args.reference, scenario_name=scenario.name, progress=progress)
    print(file=sys.stderr)
    print(open(f"{args.out}/summary.md", encoding="utf-8").read())
    print(f"total {time.perf_counter() - t0:.1f} s")
    return 0 if s["all_pareto_constraints_ok"] else 1


if __name__ == "__main__":
    raise SystemExit(main())
