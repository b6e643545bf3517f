"""``mcdpr tda``: tension distribution at one configuration."""

from __future__ import annotations

import argparse
import json
import math

import numpy as np

from planner.errors import InputError
from planner.formats import TDA_RESULT

# the analysis modules are imported where they are used: every mcdpr command builds its
# parser from this module, and most never compute a tension distribution


def register(sub) -> None:
    p = sub.add_parser("tda", help="tension distribution at a configuration",
                       description="Tensions by the MCDPR tension distribution (cable limits, base "
                       "tipping and sliding), the slack to each constraint and the normalised ZMP "
                       "of each base, or the constraints in conflict. Exit status 0 whether "
                       "feasible or not, 2 for bad input.")
    add_configuration_arguments(p)
    p.add_argument("--cdpr", action="store_true", help="cable limits only (classical CDPR distribution)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def add_configuration_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("robot", help="robot file (TOML) or a shipped robot name (mopick, fastkit, ...)")
    p.add_argument("--platform", metavar="X,Z|X,Y,Z|...", help="platform pose, coordinates as in the robot's platform model")
    p.add_argument("--bases", metavar="X,Y,YAW;...", help="one pose per base, in file order")
    p.add_argument("--config", metavar="FILE", help="TOML or JSON file with platform, bases, payload, wrench")
    p.add_argument("--payload", metavar="KG", help="carried payload [kg] (default 0)")
    p.add_argument("--wrench", metavar="FX,FY,FZ,MX,MY,MZ",
                   help="external wrench applied to the platform [N, N m], world frame, about the platform origin")


def configuration_from_args(args) -> tuple:
    """(robot, configuration, payload, external wrench) from the shared arguments."""
    from planner.model.config import Configuration, parse_bases, parse_numbers, read_config_file
    from planner.model.loader import load_robot

    robot = load_robot(args.robot)
    data: dict = {}
    src = "command line"
    if args.config:
        data = read_config_file(args.config)
        src = args.config
    if args.platform is not None:
        data["platform"] = parse_numbers(args.platform, "--platform")
    if args.bases is not None:
        data["bases"] = parse_bases(args.bases)
    if args.payload is not None:
        data["payload"] = parse_numbers(args.payload, "--payload", 1)[0]
    if args.wrench is not None:
        data["wrench"] = parse_numbers(args.wrench, "--wrench", 6)
    for f in ("platform", "bases"):
        if f not in data:
            raise InputError(src, f, f"missing: give --{f} or --config FILE")
    config = Configuration.of(robot, data["platform"], data["bases"], source=src)
    payload = data.get("payload", 0.0)
    if isinstance(payload, bool) or not isinstance(payload, (int, float)) or not math.isfinite(payload) or payload < 0:
        raise InputError(src, "payload", f"must be a number >= 0 kg, got {payload!r}")
    wrench = data.get("wrench")
    if wrench is not None:
        try:
            wrench = np.array(wrench, dtype=float).reshape(6)
        except (TypeError, ValueError):
            raise InputError(src, "wrench", "expected six numbers FX,FY,FZ,MX,MY,MZ") from None
        if not np.all(np.isfinite(wrench)):
            raise InputError(src, "wrench", f"must be finite numbers, got {wrench.tolist()}")
    return robot, config, float(payload), wrench


def run(args) -> int:
    from planner.statics.snapshot import statics_at
    from planner.tensions import tension_distribution

    robot, config, payload, wrench = configuration_from_args(args)
    with_bases = not args.cdpr
    s = statics_at(robot, config)
    d = tension_distribution(robot, config, payload, wrench, base_conditions=with_bases, statics=s)
    zn = s.zmp_normalized(d.tensions) if d.feasible else None
    if args.json:
        out = {
            **TDA_RESULT.stamp(),
            "robot": robot.name,
            "feasible": d.feasible,
            "tensions": None if not d.feasible else [float(v) for v in d.tensions],
            "cables": [c.name for c in robot.cables],
            "zmp_normalized": None if zn is None else {b.name: _num(zn[j]) for j, b in enumerate(robot.bases)},
            "conflicts": list(d.conflicts),
            "slack": None if not d.feasible else {k: float(v) for k, v in zip(robot.constraint_labels, s.slack(d.tensions))},
            "method": d.method,
            "degenerate": d.degenerate,
            "base_conditions": with_bases,
            "payload": payload,
        }
        print(json.dumps(out, indent=2))
        return 0
    kind = "MCDPR (cable limits, tipping, sliding)" if with_bases else "classical CDPR (cable limits only)"
    print(f"{robot.name}: {kind}, payload {payload:g} kg")
    if not d.feasible:
        print("infeasible: these constraints cannot hold together:")
        for c in d.conflicts:
            print(f"  {c}")
        return 0
    print(f"feasible ({d.method}{', degenerate' if d.degenerate else ''})")
    print("tensions [N]:")
    for c, t in zip(robot.cables, d.tensions):
        print(f"  {c.name:<10} {t:10.4f}   (limits {c.tension[0]:g} .. {c.tension[1]:g})")
    print("slack to each constraint (>= 0 holds):")
    for k, v in zip(robot.constraint_labels, s.slack(d.tensions)):
        print(f"  {k:<28} {v:12.4f}")
    print("normalised ZMP per base (xi, eta; inside the footprint iff both in [0, 1]):")
    for j, b in enumerate(robot.bases):
        print(f"  {b.name:<10} {zn[j, 0]:8.4f} {zn[j, 1]:8.4f}")
    return 0


def _num(v) -> list | None:
    return [None if not np.isfinite(x) else float(x) for x in v]
