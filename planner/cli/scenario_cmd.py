"""``mcdpr scenario generate``: seeded rooms for a robot (or seeded perturbations of a
scene), certified, written as scenario files with an index ``rooms.json``."""

from __future__ import annotations

import re
import sys

from planner.errors import InputError

_RANGE = re.compile(r"^\s*([^-\s][^-]*?)\s*(?:-\s*([^-\s].*?))?\s*$")


def _range(text: str, option: str, kind=float) -> tuple:
    """``"3-7"`` or ``"5"`` -> (lo, hi) of ``kind``."""
    m = _RANGE.match(text or "")
    try:
        if not m:
            raise ValueError
        lo = kind(m.group(1))
        hi = kind(m.group(2)) if m.group(2) is not None else lo
    except ValueError:
        raise InputError(option, "", f"expected LO-HI or one {kind.__name__} value, got {text!r}") from None
    return lo, hi


def _floor(text: str | None) -> tuple[float, float] | None:
    if text is None:
        return None
    parts = re.split(r"[x,\s]+", text.strip())
    try:
        if len(parts) != 2:
            raise ValueError
        return float(parts[0]), float(parts[1])
    except ValueError:
        raise InputError("--floor", "", f"expected LENGTHxWIDTH in m, e.g. 8x5, got {text!r}") from None


def register(sub) -> None:
    p = sub.add_parser("scenario", help="generate scenario files (seeded rooms, perturbed scenes)",
                       description="Scenario tools.")
    ssub = p.add_subparsers(dest="scenario_command", metavar="SUBCOMMAND")
    g = ssub.add_parser("generate", help="seeded random rooms for a robot, or perturbations of a scenario",
                        description="Write COUNT certified rooms (scenario files) and rooms.json (seed, difficulty, "
                        "certified margins of each). Room i comes from seed SEED+i: the same command writes the "
                        "same rooms. Each room: floor, station tables, shelves and pillars, a start, a pick above "
                        "the first station, via points, a place above the second; every way-point certified by a "
                        "base layout valid with the payload carried in and out, which the bases can reach. "
                        "--perturb SCENARIO jitters a scene's obstacles and way-points instead.")
    g.add_argument("--robot", default="mopick", help="robot file or shipped name (default mopick)")
    g.add_argument("--out", required=True, metavar="DIR", help="folder for the scenario files and rooms.json")
    g.add_argument("--count", type=int, default=10, help="rooms to write (default 10)")
    g.add_argument("--seed", type=int, default=0, help="seed of the first room (default 0)")
    g.add_argument("--template", metavar="SCENARIO", help="take [planning] and the start layout's shape from this "
                   "scenario (default: the first shipped scenario of the robot)")
    g.add_argument("--floor", metavar="LxW", help="floor size in m, e.g. 8x5 (default: drawn per room)")
    g.add_argument("--obstacles", metavar="LO-HI", help="obstacles per room, the two station tables included "
                   "(default 3-7; planar robots 2-3)")
    g.add_argument("--waypoints", type=int, default=3, help="way-points per room, >= 2 (default 3: pick, via, place)")
    g.add_argument("--pick-mass", metavar="LO-HI", help="payload picked, kg (default 0.2-0.6 times the platform mass)")
    g.add_argument("--gap", type=float, default=0.7, help="least free space between obstacles, m (default 0.7)")
    g.add_argument("--attempts", type=int, default=40, help="rooms drawn per room written before giving up (default 40)")
    g.add_argument("--perturb", metavar="SCENARIO", help="write perturbations of this scenario instead of random rooms")
    g.add_argument("--jitter", type=float, default=0.3, help="with --perturb: obstacle offset spread, m (default 0.3)")
    g.add_argument("--overwrite", action="store_true", help="replace files already in --out")
    g.add_argument("--quiet", action="store_true", help="no progress lines")
    g.set_defaults(func=run)
    p.set_defaults(func=lambda args: (p.print_help(), 2)[1])


def run(args) -> int:
    from planner.rooms import GenerationError, RoomRequest, generate_rooms, perturb_rooms, write_rooms

    def progress(i, n, room):
        if not args.quiet:
            d = room.difficulty
            print(f"[{i}/{n}] {room.name}: {d.obstacles} obstacles, free {100 * d.free_area:.0f} %, "
                  f"least certified margin {d.least_margin:.3g} N", file=sys.stderr, flush=True)

    if args.count < 1:
        raise InputError("--count", "", f"must be >= 1, got {args.count}")
    try:
        if args.perturb:
            if not 0 < args.jitter < 100:
                raise InputError("--jitter", "", f"must be > 0 m, got {args.jitter}")
            rooms = perturb_rooms(args.perturb, args.count, args.seed, args.jitter, args.attempts, progress)
            how = f"mcdpr scenario generate --perturb {args.perturb} --jitter {args.jitter:g}"
            request = {"perturb": args.perturb, "jitter": args.jitter, "count": args.count, "seed": args.seed}
        else:
            obstacles = _range(args.obstacles, "--obstacles", int) if args.obstacles else None
            req = RoomRequest(args.robot, count=args.count, seed=args.seed, template=args.template,
                              floor=_floor(args.floor), obstacles=obstacles, waypoints=args.waypoints,
                              pick_mass=_range(args.pick_mass, "--pick-mass") if args.pick_mass else None, gap=args.gap, attempts=args.attempts)
            rooms = generate_rooms(req, progress)
            how = f"mcdpr scenario generate --robot {args.robot}"
            request = {"robot": args.robot, "count": args.count, "seed": args.seed, "template": args.template,
                       "floor": req.floor, "obstacles": obstacles, "waypoints": args.waypoints,
                       "pick_mass": req.pick_mass, "gap": args.gap, "attempts": args.attempts}
    except GenerationError as exc:
        raise InputError("mcdpr scenario generate", "", str(exc)) from None
    files = write_rooms(rooms, args.out, how, overwrite=args.overwrite, extra=request)
    print(f"wrote {len(rooms)} rooms and {files[-1]}")
    return 0
