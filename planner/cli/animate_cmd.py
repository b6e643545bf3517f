"""``mcdpr animate FILE --out anim.mp4|anim.gif``: render a path.json or an exported
trajectory to a video (:mod:`planner.viz.animate`), with a progress bar on stderr."""

from __future__ import annotations

import sys
import time
from pathlib import Path

from planner.errors import InputError


def register(sub) -> None:
    p = sub.add_parser("animate", help="render a path or trajectory to an MP4 or GIF animation",
                       description="Render the scene of a path.json or trajectory.json/.csv (floor plan, obstacles, "
                       "bases, cables coloured by tension, platform, planned paths, way-points) frame by frame with "
                       "matplotlib, as MP4 (H.264, ffmpeg from imageio-ffmpeg) or GIF. Frame k shows time "
                       "k * SPEED / FPS.")
    p.add_argument("file", help="path.json (mcdpr plan) or trajectory.json / trajectory.csv (mcdpr time)")
    p.add_argument("--out", required=True, metavar="FILE", help="anim.mp4 or anim.gif")
    p.add_argument("--fps", type=float, default=15.0, metavar="N", help="frames per second of video (default 15)")
    p.add_argument("--view", choices=["top", "side", "iso"], default="iso", help="camera (default iso)")
    p.add_argument("--speed", type=float, default=None, metavar="X",
                   help="seconds of trajectory (a path: states) per second of video (default: 1, or faster so "
                   "that the video lasts at most 20 s)")
    p.add_argument("--size", default="960x720", metavar="WxH", help="frame size in pixels (default 960x720; "
                   "rounded down to multiples of 16)")
    p.add_argument("--scenario", default=None, metavar="FILE",
                   help="scenario file or shipped name (default: the one the file records; a CSV records none)")
    p.set_defaults(func=run)


class ProgressBar:
    """``[#####.....] done/total frames, elapsed, left`` on ``stream``: redrawn in place on a
    terminal, else a line at every tenth."""

    def __init__(self, stream=None, width: int = 30):
        self.stream = stream or sys.stderr
        self.width = width
        self.t0 = time.perf_counter()
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.last_tenth = -1

    def __call__(self, done: int, total: int) -> None:
        tenth = 10 * done // max(total, 1)
        if not self.tty and tenth == self.last_tenth and done != total:
            return
        self.last_tenth = tenth
        el = time.perf_counter() - self.t0
        left = el / done * (total - done) if done else 0.0
        fill = self.width * done // max(total, 1)
        line = f"[{'#' * fill}{'.' * (self.width - fill)}] {done}/{total} frames, {el:.0f} s, ~{left:.0f} s left"
        self.stream.write(("\r\x1b[2K" + line + ("\n" if done == total else "")) if self.tty else line + "\n")
        self.stream.flush()


def parse_size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise InputError("--size", "", f"expected WIDTHxHEIGHT in pixels, e.g. 960x720, got {text!r}") from None
    if not (64 <= w <= 3840 and 64 <= h <= 2160):
        raise InputError("--size", "", f"width 64-3840 and height 64-2160 pixels, got {text!r}")
    return w, h


def run(args) -> int:
    from planner.cli.view_cmd import scenario_of
    from planner.viz.animate import frame_times, default_speed, render_animation
    from planner.viz.scene import scene_of_file

    out = Path(args.out)
    if out.suffix.lower() not in (".mp4", ".gif"):
        raise InputError("--out", "", f"expected an .mp4 or .gif file, got {out.name!r}")
    if not 0 < args.fps <= 120:
        raise InputError("--fps", "", f"must be > 0 and <= 120, got {args.fps:g}")
    if args.speed is not None and not args.speed > 0:
        raise InputError("--speed", "", f"must be > 0, got {args.speed:g}")
    size = parse_size(args.size)
    sc = scenario_of(args.file, args.scenario)
    scene = scene_of_file(sc, args.file)
    speed = default_speed(scene["duration"]) if args.speed is None else args.speed
    n = len(frame_times(0.0, scene["duration"], args.fps, speed))
    if n > 20000:
        raise InputError("--speed", "", f"{n} frames: too many for one animation (at most 20000); raise --speed "
                         "or lower --fps")
    bar = None if getattr(args, "log_quiet", False) else ProgressBar()
    info = render_animation(scene, out, fps=args.fps, view=args.view, speed=speed, size=size, progress=bar)
    print(f"{args.file}: wrote {info.path} ({info.frames} frames, {info.width}x{info.height}, {info.fps:g} fps, "
          f"{info.speed:g}x)")
    return 0
