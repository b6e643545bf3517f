"""``mcdpr verify``: re-check an exported trajectory at fine resolution (limits, cable
lengths, tensions, base stability, capacity margin, collisions); exit status 1 on any
violation."""

from __future__ import annotations

import json

from planner.errors import InputError


def register(sub) -> None:
    p = sub.add_parser("verify", help="check an exported trajectory (exit 1 on any violation)",
                       description="Independent check of trajectory.json or trajectory.csv against a scenario, at "
                       "every sample and SUBSTEPS points between samples: joint velocity and acceleration limits, "
                       "cable lengths, tensions within limits and in equilibrium, base stability (normalised ZMP "
                       "in [0, 1], no sliding, no lift-off), capacity margin >= margin_min, collisions with the "
                       "real obstacles, diff-drive bases not moving sideways. Prints each violation with its time "
                       "and kind.")
    p.add_argument("trajectory", help="trajectory.json (or .csv) written by mcdpr time")
    p.add_argument("--scenario", required=True, metavar="FILE", help="scenario file or a shipped scenario name")
    p.add_argument("--substeps", type=int, default=4, metavar="N", help="check points per sample interval (default 4)")
    p.add_argument("--json", action="store_true", help="print the report as one JSON object")
    p.set_defaults(func=run)


def run(args) -> int:
    from planner.scenario import load_scenario
    from planner.verify import VerifyOptions, verify_file

    if not 1 <= args.substeps <= 100:
        raise InputError("--substeps", "", f"must be an integer from 1 to 100, got {args.substeps}")
    sc = load_scenario(args.scenario)
    rep = verify_file(args.trajectory, sc, VerifyOptions(substeps=args.substeps))
    if args.json:
        print(json.dumps(rep.to_dict(), indent=1))
    else:
        if rep.ok:
            print(f"{args.trajectory}: OK ({rep.checked} points over {rep.duration:.2f} s; "
                  f"min margin {rep.worst.get('margin_min', float('nan')):.4g})")
        else:
            print(f"{args.trajectory}: {len(rep.violations)} violations")
            for line in rep.lines():
                print(f"  {line}")
    return 0 if rep.ok else 1
