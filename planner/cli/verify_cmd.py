"""``mcdpr verify``: re-check an exported trajectory at fine resolution (limits, cable
lengths, tensions, base stability, capacity margin, collisions); exit status 1 on any
violation."""

from __future__ import annotations

import json

from planner.errors import InputError
from planner.formats import VERIFICATION


def register(sub) -> None:
    p = sub.add_parser("verify", help="check an exported trajectory (exit 1 on any violation)",
                       description="Independent check of trajectory.json or trajectory.csv against a scenario, at "
                       "every sample and SUBSTEPS points between samples: joint velocity and acceleration limits, "
                       "cable lengths, tensions within limits and in equilibrium, base stability (normalised ZMP "
                       "in [0, 1], no sliding, no lift-off), capacity margin >= margin_min, collisions with the "
                       "real obstacles, diff-drive bases not moving sideways. Prints each violation with its time "
                       "and kind.")
    p.add_argument("trajectory", help="trajectory.json (or .csv) written by mcdpr time")
    p.add_argument("--scenario", default=None, metavar="FILE",
                   help="scenario file or a shipped scenario name (default: the scenario trajectory.json records, "
                   "with its margin_min)")
    p.add_argument("--substeps", type=int, default=4, metavar="N", help="check points per sample interval (default 4)")
    p.add_argument("--json", action="store_true", help="print the report as one JSON object")
    p.set_defaults(func=run)


def run(args) -> int:
    from planner.verification import VerifyOptions, verify_file

    if not 1 <= args.substeps <= 100:
        raise InputError("--substeps", "", f"must be an integer from 1 to 100, got {args.substeps}")
    sc = scenario_for(args.trajectory, args.scenario)
    rep = verify_file(args.trajectory, sc, VerifyOptions(substeps=args.substeps))
    if args.json:
        print(json.dumps({**VERIFICATION.stamp(), **rep.to_dict()}, indent=1))
    else:
        if rep.ok:
            print(f"{args.trajectory}: OK ({rep.checked} points over {rep.duration:.2f} s; "
                  f"min margin {rep.worst.get('margin_min', float('nan')):.4g})")
        else:
            print(f"{args.trajectory}: {len(rep.violations)} violations")
            for line in rep.lines():
                print(f"  {line}")
    return 0 if rep.ok else 1


def recorded_scenario(trajectory) -> dict:
    """``metadata.scenario`` of a trajectory.json ({} for a CSV or a file without it)."""
    from pathlib import Path

    from planner.model.loader import read_text

    p = Path(trajectory)
    if p.suffix.lower() != ".json" or not p.is_file():
        return {}
    try:
        doc = json.loads(read_text(p))
    except ValueError:
        return {}
    from planner.formats import TRAJECTORY

    TRAJECTORY.check(doc, str(p))  # a path.json, a report, a newer version: said in one line
    rec = (doc.get("metadata") or {}).get("scenario") if isinstance(doc, dict) else None
    return rec if isinstance(rec, dict) else {}


def scenario_for(trajectory, given: str | None):
    """The scenario to check ``trajectory`` against: ``given``, else the one the file
    records (its file, found again here, with the margin_min it was made with). Given one
    that is not the recorded one, says so in one line on stderr."""
    import sys
    from pathlib import Path

    from planner.scenario import load_scenario
    from planner.scenario.loader import with_overrides
    from planner.shipped import display_path, shipped_path

    rec = recorded_scenario(trajectory)
    if given is not None:
        sc = load_scenario(given)
        if rec:
            here = display_path(sc.source) if Path(sc.source).is_file() else sc.source
            if rec.get("name") != sc.name or (rec.get("file") and rec["file"] != here):
                print(f"mcdpr verify: note: {trajectory} was made for scenario {rec.get('name')!r} "
                      f"({rec.get('file') or rec.get('source')}), checking it against {sc.name!r} ({here})",
                      file=sys.stderr)
        return sc
    if not rec:
        raise InputError(str(trajectory), "metadata.scenario", "the file records no scenario (a CSV does not): "
                         "give --scenario FILE")
    candidates = [shipped_path(rec.get("file") or ""), rec.get("file"), rec.get("source")]
    found = next((str(c) for c in candidates if c and Path(c).is_file()), None)
    if found is None:
        from planner.scenario.loader import SCENARIOS_DIR

        name = Path(str(rec.get("file") or rec.get("source") or "")).name
        shipped = SCENARIOS_DIR / name
        if not (name and shipped.is_file()):
            raise InputError(str(trajectory), "metadata.scenario.file", f"the trajectory was made for "
                             f"{rec.get('file') or rec.get('source')}, which is not here: give --scenario FILE")
        found = str(shipped)
    sc = load_scenario(found)
    if sc.name != rec.get("name"):
        raise InputError(str(trajectory), "metadata.scenario.name", f"made for scenario {rec.get('name')!r}, but "
                         f"{found} now holds {sc.name!r}: give --scenario FILE")
    mu = rec.get("margin_min")
    if isinstance(mu, (int, float)) and float(mu) != sc.planning.margin_min:
        sc = with_overrides(sc, str(trajectory), planning={"margin_min": float(mu)})
    return sc
