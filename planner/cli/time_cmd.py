"""``mcdpr time``: time-parametrize a planned path (cubic, toppra or ruckig), verify it and
export trajectory.csv, trajectory.json and trajectory.yaml (ROS JointTrajectory)."""

from __future__ import annotations

from pathlib import Path as FsPath

from planner.errors import InputError


def register(sub) -> None:
    p = sub.add_parser("time", help="time a planned path and export it for controllers",
                       description="Time-parametrize a path.json from 'mcdpr plan' under the actuators' limits "
                       "(cable speeds, base speeds and yaw rates from the robot file; acceleration and jerk "
                       "limits by default velocity / 0.5 s and acceleration / 0.25 s), verify the result at "
                       "fine resolution and write DIR/trajectory.csv, trajectory.json and trajectory.yaml "
                       "(a ROS trajectory_msgs/JointTrajectory). Nothing is written when the verification "
                       "fails (unless --force).")
    p.add_argument("path", help="path.json written by mcdpr plan")
    p.add_argument("--method", required=True, choices=["cubic", "toppra", "ruckig"],
                   help="clamped cubic splines (thesis baseline), time-optimal toppra, or jerk-limited ruckig")
    p.add_argument("--duration", type=float, default=None, metavar="S",
                   help="total time [s]: cubic over exactly this time; toppra/ruckig slowed down to it (default: fastest)")
    p.add_argument("--dynamic", action="store_true",
                   help="toppra: keep the wrench required by weight and acceleration inside the available wrench set")
    p.add_argument("--drive", choices=["smooth", "stop"], default="smooth",
                   help="cubic/toppra: diff-drive bases follow blended corners with their heading along the "
                   "travel, stopping only at picks, places and reversals (smooth, default), or stop and turn at "
                   "every corner beyond 15 deg (stop, the method before issue 17)")
    p.add_argument("--rate", type=float, default=100.0, metavar="HZ", help="export rate (default 100 Hz)")
    p.add_argument("--scenario", default=None, metavar="FILE",
                   help="scenario file or name (default: the scenario file mcdpr plan recorded in the path, "
                   "else the shipped scenario the path names)")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory")
    p.add_argument("--figures", action="store_true", help="also write DIR/trajectory.png")
    p.add_argument("--force", action="store_true", help="write the files even when the verification fails")
    from planner.cli.plan_cmd import add_effort_option

    add_effort_option(p)
    p.set_defaults(func=run)


def resolve_scenario(path, explicit: str | None, source: str):
    """The scenario of a path: ``explicit`` (file or shipped name), else the scenario file
    ``mcdpr plan`` recorded in the path (``extra["scenario_file"]``, with the
    ``extra["margin_min"]`` it planned with), else the shipped scenario whose name (or
    file stem) the path records."""
    from planner.scenario import load_scenario
    from planner.scenario.loader import SCENARIOS_DIR, with_overrides

    if explicit is not None:
        sc = load_scenario(explicit)
        if path.extra.get("margin_min") is not None:
            sc = with_overrides(sc, source, planning={"margin_min": path.extra["margin_min"]})
        return sc
    recorded = path.extra.get("scenario_file")
    if recorded is not None:
        from planner.shipped import shipped_path

        recorded = str(shipped_path(recorded) or recorded)
        if not FsPath(recorded).is_file():
            shipped = SCENARIOS_DIR / FsPath(recorded).name  # planned on a shipped file elsewhere (a copied path)
            if FsPath(recorded).parent.name != "scenarios" or not shipped.is_file():
                raise InputError(source, "extra.scenario_file", f"the path was planned on {recorded}, which is not "
                                 "here: give --scenario FILE")
            recorded = str(shipped)
        sc = load_scenario(recorded)
        if sc.name != path.scenario:
            raise InputError(source, "scenario", f"the path was planned on scenario {path.scenario!r}, but "
                             f"{recorded} now holds {sc.name!r}: give --scenario FILE")
        if path.extra.get("margin_min") is not None:
            sc = with_overrides(sc, source, planning={"margin_min": path.extra["margin_min"]})
        return sc
    name = path.scenario
    for f in sorted(SCENARIOS_DIR.glob("*.toml")):
        if f.stem == name:
            return load_scenario(f)
    for f in sorted(SCENARIOS_DIR.glob("*.toml")):
        try:
            sc = load_scenario(f)
        except InputError:
            continue
        if sc.name == name:
            return sc
    raise InputError(source, "scenario", f"no shipped scenario is named {name!r}: give --scenario FILE")


def run(args) -> int:
    from planner.planning.path import load_path
    from planner.pipeline import time_and_export

    if not FsPath(args.path).exists():
        raise InputError(args.path, "", "file not found")
    path = load_path(args.path)
    sc = resolve_scenario(path, args.scenario, args.path)
    rep = time_and_export(sc, path, args.method, args.out, rate=args.rate, duration=args.duration,
                          dynamic=args.dynamic, force=args.force, figures=args.figures, effort=args.effort,
                          drive=args.drive)
    print(f"{sc.name}: {rep.message}")
    if not rep.ok:
        for line in rep.verification.lines(20):
            print(f"  {line}")
        if len(rep.verification.violations) > 20:
            print(f"  ... {len(rep.verification.violations) - 20} more")
        return 1
    return 0
