"""``mcdpr plan``: plan a scenario way-point by way-point with an OMPL planner; writes
DIR/path.json, DIR/plan.png (floor plan) and DIR/margin.png (mu along the path)."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path as FsPath


from planner.errors import InputError


#: largest seed passed to OMPL's random number generator (a 64-bit signed integer)
MAX_SEED = 2 ** 63 - 1


def register(sub) -> None:
    from planner.planning.builtin_planners import names
    from planner.planning.ompl_planner import OBJECTIVES

    PLANNERS = names()  # the shipped ones (registered planners are found when the command runs)
    p = sub.add_parser("plan", help="plan a scenario (OMPL, iterative, transcription or hybrid planner)",
                       description="Plan the scenario's way-points in order with any planner: an OMPL planner "
                       "(segment by segment, each from where the last ended), the thesis' iterative planner, "
                       "the CasADi direct transcription, or the hybrid (an OMPL path as the transcription's "
                       "initial guess); every state keeps the capacity margin >= margin_min, cable lengths "
                       "within limits and no collision.")
    p.add_argument("scenario", help="scenario file (TOML) or a shipped scenario name")
    p.add_argument("--planner", default="RRTConnect", help=f"one of {', '.join(PLANNERS)} or a registered planner (default RRTConnect)")
    p.add_argument("--time", type=float, default=None, metavar="S",
                   help="time limit [s]: per segment for OMPL planners (default: the scenario's), the whole run "
                   "for iterative, IPOPT's for transcription")
    p.add_argument("--objective", default="length", choices=OBJECTIVES, help="optimization objective (default length)")
    p.add_argument("--margin-min", type=float, default=None, metavar="N",
                   help="least capacity margin [N] at every state, instead of the scenario's planning.margin_min")
    p.add_argument("--seed-planner", default=None, metavar="NAME",
                   help="with --planner hybrid: the planner of the initial guess (an OMPL name or iterative; "
                   "default RRTConnect)")
    p.add_argument("--set", action="append", default=None, metavar="KEY=VALUE",
                   help="a planner option, repeatable: for transcription / hybrid a [transcription] field (k3, k4, "
                   "steps, waypoint_steps, dt, ...) or tol, max_iter, margin_repairs; for iterative an "
                   "IterativeOptions field (step, max_iterations, ...); values as in TOML (60, [8, 32, 47], true)")
    p.add_argument("--seed", type=int, default=None, metavar="N", help="random seed (default: random, recorded)")
    p.add_argument("--out", default="results/plan", metavar="DIR", help="output directory (default results/plan)")
    p.add_argument("--no-figures", action="store_true", help="write path.json only")
    p.add_argument("--timing", default=None, choices=("cubic", "toppra", "ruckig"),
                   help="also time-parametrize, verify and export the path with this method")
    p.add_argument("--export", default=None, metavar="DIR",
                   help="where --timing writes trajectory.csv/.json/.yaml (default: the --out directory)")
    p.add_argument("--rate", type=float, default=None, metavar="HZ", help="export rate with --timing (default 100)")
    p.add_argument("--duration", type=float, default=None, metavar="S", help="total time with --timing cubic")
    p.add_argument("--dynamic", action="store_true", help="with --timing toppra: keep the wrench inside the AWS")
    add_effort_option(p)
    p.set_defaults(func=run)


def add_effort_option(p) -> None:
    """``--effort none|tensions``: what the exported JointTrajectory's effort holds."""
    p.add_argument("--effort", default="none", choices=("none", "tensions"),
                   help="JointTrajectory effort in trajectory.yaml and the bag: none (default: what a stock ROS 2 "
                   "joint_trajectory_controller accepts) or tensions (cable tensions [N], 0 for base joints)")


def run(args) -> int:
    # (on a machine's first run cli.main has started the kernel-compiling helper already)
    from planner.cli.planner_options import apply, parse_set
    from planner.planning.multi_segment import check_planner_name, solve_scenario
    from planner.scenario import load_scenario

    check_planner_name(args.planner)
    if args.export is not None and args.timing is None:
        raise InputError("--export", "", "needs --timing METHOD (cubic, toppra or ruckig)")
    if args.time is not None and not (math.isfinite(args.time) and args.time > 0):
        raise InputError("--time", "", f"must be a finite number > 0 s, got {args.time}")
    if args.seed is not None and not 0 <= args.seed <= MAX_SEED:
        raise InputError("--seed", "", f"must be an integer from 0 to {MAX_SEED}, got {args.seed}")
    if args.timing is None:
        for flag, given in (("--dynamic", args.dynamic), ("--rate", args.rate is not None),
                            ("--duration", args.duration is not None)):
            if given:
                raise InputError(flag, "", "needs --timing METHOD (cubic, toppra or ruckig)")
    rate = 100.0 if args.rate is None else args.rate
    if args.timing is not None:  # the timing stage's limits, checked before planning
        from planner.timing.rates import check_duration, check_rate

        check_rate(rate)
        if args.duration is not None:
            check_duration(args.duration)
    options = parse_set(getattr(args, "set", None))
    sc = load_scenario(args.scenario)
    if getattr(args, "margin_min", None) is not None:
        from planner.scenario.loader import with_overrides

        sc = with_overrides(sc, "--margin-min", planning={"margin_min": args.margin_min})
    sc, opts = apply(sc, args.planner, options)
    if getattr(args, "seed_planner", None) is not None:
        if args.planner != "hybrid":
            raise InputError("--seed-planner", "", f"only with --planner hybrid (got --planner {args.planner})")
        try:
            check_planner_name(args.seed_planner)
        except InputError as exc:
            raise InputError("--seed-planner", "", exc.problem) from None
        opts = dataclasses.replace(opts, seed_planner=args.seed_planner)
    if args.planner == "transcription":
        opts = dataclasses.replace(opts, progress=_ipopt_progress)
    elif args.planner == "hybrid":
        opts = dataclasses.replace(opts, transcription=dataclasses.replace(opts.transcription, progress=_ipopt_progress))
    path = solve_scenario(sc, args.planner, args.time, args.seed, args.objective, opts).path
    # what `mcdpr time` needs to find this scenario again (the file, and an overridden margin)
    from planner.shipped import display_path, shipped_path

    if shipped_path(sc.source) is not None:  # environments/scenarios/NAME.toml: found again on any machine
        path.extra["scenario_file"] = sc.source
    elif FsPath(sc.source).is_file():
        path.extra["scenario_file"] = display_path(FsPath(sc.source).resolve())
    if getattr(args, "margin_min", None) is not None:
        path.extra["margin_min"] = sc.planning.margin_min
    out = FsPath(args.out)
    out.mkdir(parents=True, exist_ok=True)
    path.to_json(out / "path.json")
    written = [out / "path.json"]
    if not getattr(args, "no_figures", False) and path.states:
        from planner.viz.plan import plot_margin, plot_plan

        plot_plan(sc, path, out / "plan.png")
        plot_margin(sc, path, out / "margin.png")
        written += [out / "plan.png", out / "margin.png"]
    files = ", ".join(str(f) for f in written)
    if not path.ok:
        print(f"{sc.name}: {path.planner} seed {path.seed}: FAILED after {path.planning_time:.2f} s: {path.reason}; "
              f"wrote {files}")
        return 1
    mu = path.margins
    print(f"{sc.name}: {path.planner} seed {path.seed}: {len(sc.waypoints)} way-points, {len(path.states)} states "
          f"in {path.planning_time:.2f} s; min margin {mu.min():.3f} (>= {sc.planning.margin_min:g})"
          f"{_repairs(path)}; wrote {files}")
    if args.timing is not None:
        from planner.pipeline import time_and_export

        rep = time_and_export(sc, path, args.timing, FsPath(args.export or args.out), rate=rate,
                              duration=args.duration, dynamic=args.dynamic, effort=args.effort)
        print(rep.message)
        if rep.ok and not getattr(args, "no_figures", False) and path.states:
            from planner.exporters.reader import load_trajectory
            from planner.viz.plan import plot_margin

            files = rep.files if isinstance(rep.files, dict) else {}
            if files.get("json"):  # the margin over time now that the path has one
                plot_margin(sc, path, out / "margin.png", load_trajectory(files["json"], sc.robot))
        if not rep.ok:
            for line in rep.verification.lines()[:20]:
                print(f"  {line}")
            return 1
    return 0


def _ipopt_progress(iteration: int, objective: float, seconds: float) -> None:
    import sys

    print(f"  IPOPT: iteration {iteration}, objective {objective:.6g}, {seconds:.0f} s", file=sys.stderr, flush=True)


def _repairs(path) -> str:
    n = len(path.extra.get("margin_repairs", []))
    return f" after {n} margin repair{'s' if n > 1 else ''}" if n else ""
