"""``mcdpr view FILE``: write the interactive 3-D viewer of a path.json or an exported
trajectory as one self-contained HTML page (:mod:`planner.viz.viewer`)."""

from __future__ import annotations

from pathlib import Path

from planner.errors import InputError


def register(sub) -> None:
    p = sub.add_parser("view", help="write an interactive 3-D viewer page (HTML) of a path or trajectory",
                       description="Write one self-contained HTML page (no network access needed: every script "
                       "inlined) showing in 3-D the floor plan, obstacles, bases, cables coloured by tension, the "
                       "platform, the planned paths and way-points, with play/pause, speed, a time slider, an "
                       "orbiting camera and the capacity margin over time with its binding constraint. Long "
                       "trajectories are thinned for display only (the file is read whole).")
    p.add_argument("file", help="path.json (mcdpr plan) or trajectory.json / trajectory.csv (mcdpr time)")
    p.add_argument("--scenario", default=None, metavar="FILE",
                   help="scenario file or shipped name (default: the one the file records; a CSV records none)")
    p.add_argument("--out", default=None, metavar="FILE.html",
                   help="the page to write (default: FILE with the suffix .html beside it)")
    p.set_defaults(func=run)


def scenario_of(file: str, given: str | None):
    """The scenario of ``file`` (a path.json or a trajectory), as ``mcdpr time`` and ``mcdpr
    verify`` find it: ``given``, else the one the file records."""
    from planner.viz.scene import file_kind

    if file_kind(file) == "path":
        from planner.cli.time_cmd import resolve_scenario
        from planner.planning.path import load_path

        return resolve_scenario(load_path(file), given, file)
    from planner.cli.verify_cmd import scenario_for

    return scenario_for(file, given)


def run(args) -> int:
    from planner.viz.scene import scene_of_file
    from planner.viz.viewer import write_viewer

    out = Path(args.out) if args.out else Path(args.file).with_suffix(".html")
    if out.suffix.lower() not in (".html", ".htm"):
        raise InputError("--out", "", f"expected an .html file, got {out.name!r}")
    if out.resolve() == Path(args.file).resolve():
        raise InputError("--out", "", "would replace the input file")
    sc = scenario_of(args.file, args.scenario)
    scene = scene_of_file(sc, args.file)
    write_viewer(scene, out)
    size = out.stat().st_size / 1e6
    print(f"{args.file}: wrote {out} ({size:.1f} MB; {scene['samples']} samples, {scene['n_frames']} display frames)")
    return 0
