"""``mcdpr redundancy``: the bi-objective redundancy planning of thesis 6.2 (one degree of
kinematic redundancy, FASTKIT task mode) on a scenario; writes the time sets, the Pareto
front and efficiency maps under DIR (default results/redundancy)."""

from __future__ import annotations

import math

from planner.errors import InputError


def register(sub) -> None:
    p = sub.add_parser("redundancy", help="redundancy planning with one moving base (thesis 6.2)",
                       description="Schedule the x-only base along the scenario's pick-and-place path "
                       "(stowed start, then its first two way-points): for every pair of segment times on a "
                       "grid the schedule of rho_2 with the largest mass-weighted mean capacity margin f2 "
                       "(Eq. 6.2) that keeps mu >= 0, nu >= 0, the base and cable speeds and the cable "
                       "lengths within their limits at every path point; then the Pareto front of "
                       "(t1 + t2, f2). Writes figures (Fig. 6.3a, 6.3b, 6.4-6.7), pareto_front.json/.csv, "
                       "time_sets.json, summary.json and summary.md.")
    p.add_argument("scenario", help="scenario file (TOML) or a shipped scenario name (fastkit_shelf)")
    p.add_argument("--out", default="results/redundancy", metavar="DIR", help="output directory (default results/redundancy)")
    p.add_argument("--t-step", type=float, default=0.25, metavar="S", help="step of the t1 and t2 grids [s] (default 0.25)")
    p.add_argument("--t-max", type=float, default=10.0, metavar="S", help="largest segment time [s] (default 10, thesis Eq. 6.11)")
    p.add_argument("--points", type=int, default=50, metavar="K1",
                   help="path points per segment, k2 = 2 k1 (default 50, thesis k2 = 2 k1 = 100)")
    p.add_argument("--rho-step", type=float, default=0.01, metavar="M",
                   help="target spacing of the rho_2 grids of the search [m] (default 0.01)")
    p.add_argument("--rho-range", default="1.1,4.0", metavar="MIN,MAX", help="bounds on rho_2 [m] (default 1.1,4.0, thesis Eq. 6.15)")
    p.add_argument("--masses", default="1,2.5", metavar="M1,M2|scenario",
                   help="total moving mass of each segment [kg] (default 1,2.5, thesis Eq. 6.12; 'scenario': the "
                   "robot's platform mass plus the scenario's payloads)")
    p.add_argument("--rws-box", default=None, metavar="DFX,...,DMZ|scenario",
                   help="half-widths of a box around the required wrench [N, N m] (default none; 'scenario': "
                   "the scenario's planning.rws_box)")
    p.add_argument("--count", type=int, default=4, metavar="N", help="Pareto points to draw efficiency maps for (default 4)")
    p.add_argument("--map-step", type=float, default=0.01, metavar="M", help="rho_2 step of the efficiency maps [m] (default 0.01)")
    p.add_argument("--check", choices=["chosen", "all"], default="chosen",
                   help="compute the twist margin nu along the chosen Pareto schedules only (default) or along all")
    p.add_argument("--reference", action="store_true", help="also recompute mu along the chosen schedules with the reference HSM (slow)")
    p.add_argument("--no-figures", action="store_true", help="write the JSON, CSV and Markdown files only")
    p.set_defaults(func=run)


def _positive(value: float, option: str, unit: str) -> float:
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise InputError(option, "", f"must be a finite number > 0 {unit}, got {value}")
    return float(value)


def _pair(text: str, option: str) -> list[float]:
    parts = [s.strip() for s in str(text).split(",")]
    try:
        vals = [float(s) for s in parts]
    except ValueError:
        raise InputError(option, "", f"expected two comma-separated numbers, got {text!r}") from None
    if len(vals) != 2 or not all(math.isfinite(v) for v in vals):
        raise InputError(option, "", f"expected two finite numbers, got {text!r}")
    return vals


def task_from_args(args):
    """The scenario and the RedundancyTask of the parsed arguments (InputError on bad input)."""
    from planner.model.config import parse_numbers
    from planner.redundancy.task import task_from_scenario
    from planner.scenario import load_scenario

    t_max = _positive(args.t_max, "--t-max", "s")
    step = _positive(args.t_step, "--t-step", "s")
    if step > t_max:
        raise InputError("--t-step", "", f"must not exceed --t-max ({t_max} s), got {step}")
    if abs(t_max / step - round(t_max / step)) > 1e-6:
        raise InputError("--t-step", "", f"--t-max ({t_max} s) must be a multiple of it, got {step}")
    if not (isinstance(args.points, int) and args.points >= 2):
        raise InputError("--points", "", f"need at least 2 points per segment, got {args.points}")
    _positive(args.rho_step, "--rho-step", "m")
    _positive(args.map_step, "--map-step", "m")
    if not (isinstance(args.count, int) and args.count >= 1):
        raise InputError("--count", "", f"need at least 1, got {args.count}")
    lo, hi = _pair(args.rho_range, "--rho-range")
    if not hi > lo:
        raise InputError("--rho-range", "", f"need MIN < MAX, got {args.rho_range!r}")
    masses = "scenario" if args.masses == "scenario" else _pair(args.masses, "--masses")
    if masses != "scenario" and not all(m > 0 for m in masses):
        raise InputError("--masses", "", f"need two masses > 0 kg, got {args.masses!r}")
    box = None
    if args.rws_box is not None:
        box = "scenario" if args.rws_box == "scenario" else parse_numbers(args.rws_box, "--rws-box", 6, nonnegative=True)
    scenario = load_scenario(args.scenario)
    task = task_from_scenario(scenario, masses=masses, rho_bounds=(lo, hi), t_max=t_max,
                              k1=args.points, k2=2 * args.points, rws_box=box)
    return scenario, task, step


def run(args) -> int:
    from planner.redundancy.report import run_study
    from planner.redundancy.study import time_grid

    scenario, task, step = task_from_args(args)
    grid = time_grid(step, float(task.t_max[0]))
    s = run_study(task, grid, grid, args.out, count=args.count, h_target=args.rho_step,
                  map_step=args.map_step, check=args.check, reference=args.reference,
                  figures=not args.no_figures, scenario_name=scenario.name)
    print(f"{s['robot']} / {s['scenario']}: masses {task.masses.tolist()} kg, {task.k2} path points, "
          f"rho_2 in {task.rho_bounds.tolist()} m")
    smallest = ("no feasible times" if s["min_feasible_t1"] is None else
                f"smallest feasible t1 {s['min_feasible_t1']:g} s, t2 {s['min_feasible_t2']:g} s")
    print(f"  grid {len(grid)} x {len(grid)} (t = {grid[0]:g} .. {grid[-1]:g} s): {s['feasible_pairs']} of "
          f"{s['pairs']} pairs feasible; {smallest}")
    for reason, n in s["reasons"].items():
        if n and reason != "feasible":
            print(f"    {n:5d} unfeasible: {reason}")
    if s["pareto_size"]:
        print(f"  Pareto front: {s['pareto_size']} points ({s['pareto_with_largest_t1']} at the largest t1); "
              f"all constraints verified: {'yes' if s['all_pareto_constraints_ok'] else 'NO'}")
    else:
        print("  Pareto front: empty (no feasible pair of times on this grid)")
    if s["fastest"]:
        f, b = s["fastest"], s["best_f2"]
        print(f"    fastest  t1 {f['t1']:g} s, t2 {f['t2']:g} s: f1 {f['f1']:g} s, f2 {f['f2']:.4f}")
        print(f"    best f2  t1 {b['t1']:g} s, t2 {b['t2']:g} s: f1 {b['f1']:g} s, f2 {b['f2']:.4f}")
    for c in s["chosen"]:
        nu = "-" if c["min_nu"] is None else f"{c['min_nu']:.4f}"
        print(f"    {c['label']}: t1 {c['t1']:g} s, t2 {c['t2']:g} s, f2 {c['f2']:.4f}, min mu {c['min_mu']:.4f}, min nu {nu}")
    if s["pareto_with_contacts"]:
        print(f"  note: {s['pareto_with_contacts']} Pareto schedules have contacts (cable-cable or obstacle); "
              "6.2 has no collision constraint, see pareto_front.json")
    sec = s["seconds"]
    print(f"  {s['cells_evaluated']} cells in {sec['solve']:.1f} s, checks {sec['checks']:.1f} s, maps {sec['maps']:.1f} s; "
          f"wrote {args.out}/")
    return 0


__all__ = ["register", "run"]
