"""Animations of a scene (:func:`planner.viz.scene.build_scene`): the viewer's picture drawn
by matplotlib's 3-D axes frame by frame, written as MP4 (H.264 by the ffmpeg binary of the
``imageio-ffmpeg`` package) or GIF (Pillow).

Frame k shows the scene at time ``t0 + k * speed / fps`` (``speed``: seconds of the time
axis per second of video), k = 0 .. floor(duration * fps / speed), so the last frame is at
most one frame step before the end; the motion between display frames is interpolated
linearly, as in the viewer. World frame, z up, metres; tensions coloured relative to each
cable's limits (blue at t_min, green mid-range, red at t_max, grey where the TDA has no
solution).
"""

from __future__ import annotations

import logging
import math
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from planner.viz import pyplot

LOG = logging.getLogger("planner.viz")

#: camera of each --view: (elevation, azimuth) [deg]
VIEWS = {"top": (90.0, -90.0), "side": (0.0, -90.0), "iso": (28.0, -60.0)}
#: tension colour ramp, as the viewer's (t_min, mid, t_max)
RAMP = ("#2166ac", "#1a9850", "#d73027")
PALETTE = ("#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf")
#: the longest video made without --speed [s]: longer time axes play faster
DEFAULT_VIDEO_SECONDS = 20.0


@dataclass
class AnimationInfo:
    """What was written: ``frames``, ``width`` x ``height`` [px], ``fps``, ``speed`` (time
    axis per video second) and ``path``."""

    path: Path
    frames: int
    width: int
    height: int
    fps: float
    speed: float


def frame_times(t0: float, duration: float, fps: float, speed: float) -> np.ndarray:
    """Times of the animation's frames: ``t0 + k * speed / fps`` up to ``t0 + duration``."""
    n = int(math.floor(duration * fps / speed + 1e-9)) + 1
    return t0 + np.arange(n) * speed / fps


def default_speed(duration: float, longest: float = DEFAULT_VIDEO_SECONDS) -> float:
    """1 (real time), or faster so that ``duration`` plays within ``longest`` seconds."""
    return 1.0 if duration <= longest else duration / longest


class _Interp:
    """The scene's display frames, linearly interpolated at any time."""

    def __init__(self, frames: dict):
        self.t = np.asarray(frames["t"], dtype=float)
        self.platform = np.asarray(frames["platform"], dtype=float)
        self.bases = np.asarray(frames["bases"], dtype=float)
        self.exits = np.asarray(frames["exits"], dtype=float)
        self.anchors = np.asarray(frames["anchors"], dtype=float)
        self.tension = np.array([[np.nan if v is None else v for v in row] for row in frames["tension"]], dtype=float)

    def at(self, t: float):
        k = int(np.clip(np.searchsorted(self.t, t, side="right") - 1, 0, len(self.t) - 1))
        j = min(k + 1, len(self.t) - 1)
        a = 0.0 if j == k else float(np.clip((t - self.t[k]) / (self.t[j] - self.t[k]), 0.0, 1.0))

        def mix(x):
            return (1 - a) * x[k] + a * x[j]
        return mix(self.platform), mix(self.bases), mix(self.exits), mix(self.anchors), mix(self.tension)


def _circle(r: float, n: int = 24) -> np.ndarray:
    s = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    return np.c_[r * np.cos(s), r * np.sin(s)]


def _prism(outline: np.ndarray, z0: float, z1: float) -> list[np.ndarray]:
    """Faces (side quads, bottom, top) of a vertical prism over a 2-D outline (n, 2)."""
    n = len(outline)
    faces = [np.array([[*outline[i], z0], [*outline[(i + 1) % n], z0], [*outline[(i + 1) % n], z1], [*outline[i], z1]])
             for i in range(n)]
    faces.append(np.c_[outline, np.full(n, z0)])
    faces.append(np.c_[outline, np.full(n, z1)])
    return faces


def _box_outline(o: dict) -> np.ndarray:
    hx, hy = 0.5 * o["size"][0], 0.5 * o["size"][1]
    c, s = math.cos(o["yaw"]), math.sin(o["yaw"])
    local = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
    return np.asarray(o["center"][:2]) + local @ np.array([[c, s], [-s, c]])


def _base_outline(b: dict) -> np.ndarray:
    return np.asarray(b["footprint"], dtype=float) if b.get("footprint") else _circle(b["radius"] or 0.1, 20)


def _to_world(outline: np.ndarray, pose: np.ndarray) -> np.ndarray:
    c, s = math.cos(pose[2]), math.sin(pose[2])
    return outline @ np.array([[c, s], [-s, c]]) + pose[:2]


def tension_colors(tension: np.ndarray, cables: list[dict]):
    """RGBA colours (m, 4) of tensions [N] relative to each cable's limits (NaN: grey)."""
    from matplotlib.colors import LinearSegmentedColormap

    cmap = LinearSegmentedColormap.from_list("tension", RAMP)
    out = []
    for v, c in zip(tension, cables):
        if not np.isfinite(v):
            out.append((0.6, 0.6, 0.6, 1.0))
        else:
            out.append(cmap(float(np.clip((v - c["t_min"]) / max(c["t_max"] - c["t_min"], 1e-9), 0.0, 1.0))))
    return out, cmap


def render_animation(scene: dict, target: str | os.PathLike, fps: float = 15.0, view: str = "iso",
                     speed: float | None = None, size: tuple[int, int] = (960, 720),
                     progress: Callable[[int, int], None] | None = None) -> AnimationInfo:
    """Write the animation of ``scene`` to ``target`` (.mp4 or .gif, atomically) at ``fps``
    frames per second, camera ``view`` (top, side, iso), ``speed`` seconds of the time axis
    per video second (default :func:`default_speed`), ``size`` (width, height) [px];
    ``progress(done, total)`` after each frame."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    target = Path(target)
    kind = target.suffix.lower()
    if kind not in (".mp4", ".gif"):
        raise ValueError(f"expected an .mp4 or .gif target, got {target.name!r}")
    if view not in VIEWS:
        raise ValueError(f"view must be one of {sorted(VIEWS)}, got {view!r}")
    if not fps > 0:
        raise ValueError(f"fps must be > 0, got {fps}")
    w, h = (int(size[0]) // 16 * 16, int(size[1]) // 16 * 16)  # H.264 macro blocks
    duration = float(scene["duration"])
    speed = default_speed(duration) if speed is None else float(speed)
    times = frame_times(float(scene["frames"]["t"][0]), duration, fps, speed)
    it = _Interp(scene["frames"])
    plt = pyplot()
    fig = plt.figure(figsize=(w / 100, h / 100), dpi=100)
    ax = fig.add_axes((0.0, 0.0, 0.78, 0.88), projection="3d")
    (x0, y0), (x1, y1) = scene["floor"]
    tops = [1.0] + [o["size"][2] / 2 + o["center"][2] if o["shape"] == "box" else o["height"] for o in scene["obstacles"]]
    zmax = 1.1 * max(max(tops), float(np.nanmax(it.exits[:, :, 2])), float(np.nanmax(it.platform[:, 2])))
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_zlim(0.0, zmax)
    ax.set_box_aspect((x1 - x0, y1 - y0, zmax), zoom=1.05)
    from matplotlib.ticker import MaxNLocator

    ax.zaxis.set_major_locator(MaxNLocator(3))
    ax.view_init(*VIEWS[view])
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    if view == "top":
        ax.set_zticks([])
    elif view == "side":
        ax.set_yticks([])
    ax.plot([x0, x1, x1, x0, x0], [y0, y0, y1, y1, y0], [0] * 5, ls="--", color="0.5", lw=0.8)
    for o in scene["obstacles"]:
        if o["shape"] == "box":
            z0, z1 = o["center"][2] - o["size"][2] / 2, o["center"][2] + o["size"][2] / 2
            faces = _prism(_box_outline(o), z0, z1)
        else:
            faces = _prism(_circle(o["radius"], 24) + np.asarray(o["center"][:2]), 0.0, o["height"])
        ax.add_collection3d(Poly3DCollection(faces, facecolor="0.62", edgecolor="0.45", lw=0.3, alpha=0.85))
    pp = np.asarray(scene["paths"]["platform"], dtype=float)
    ax.plot(pp[:, 0], pp[:, 1], pp[:, 2], color="k", lw=1.0, alpha=0.7)
    for j, bp in enumerate(scene["paths"]["bases"]):
        bp = np.asarray(bp, dtype=float)
        ax.plot(bp[:, 0], bp[:, 1], np.zeros(len(bp)), color=PALETTE[j % 9], lw=0.8, alpha=0.8)
    for wpt in scene["waypoints"]:
        px, py, pz = wpt["position"]
        ax.scatter([px], [py], [pz], marker="*", s=70, color="#ffbf00", edgecolor="k", lw=0.4, depthshade=False)
        ax.text(px, py, pz + 0.04 * zmax, wpt["label"], fontsize=7, color="#7a5200")
    outlines = [_base_outline(b) for b in scene["bases"]]
    bodies = []
    for j in range(len(scene["bases"])):
        pc = Poly3DCollection([], facecolor=PALETTE[j % 9], edgecolor="none", alpha=0.5)
        ax.add_collection3d(pc)
        bodies.append(pc)
    headings = [ax.plot([], [], [], color="k", lw=1.2)[0] for _ in scene["bases"]]
    cables = [ax.plot([], [], [], lw=2.0)[0] for _ in scene["cables"]]
    plat = ax.plot([], [], [], "o", color="#d62728", ms=6, mec="k", mew=0.5)[0]
    fig.text(0.02, 0.96, scene.get("title", ""), fontsize=10, weight="bold", va="center")
    clock = fig.text(0.02, 0.92, "", fontsize=9, va="center", family="monospace")
    _, cmap = tension_colors(np.zeros(0), [])
    handles = [Line2D([], [], color=PALETTE[j % 9], lw=6, alpha=0.5, label=f"base {b['name']} (body, heading)")
               for j, b in enumerate(scene["bases"])]
    handles += [Line2D([], [], color="#d62728", marker="o", ls="", label="platform"),
                Line2D([], [], color="k", lw=1, label="planned platform path"),
                Line2D([], [], color="#ffbf00", marker="*", ls="", mec="k", label="way-point"),
                Patch(facecolor="0.62", label="obstacle"),
                Line2D([], [], color="0.5", ls="--", label="floor bounds"),
                Line2D([], [], color="0.6", lw=2, label="cable, no TDA solution")]
    fig.legend(handles=handles, loc="upper left", bbox_to_anchor=(0.78, 0.86), fontsize=7, frameon=False,
               title="legend", title_fontsize=8)
    cax = fig.add_axes((0.81, 0.12, 0.15, 0.025))
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize

    cb = fig.colorbar(ScalarMappable(Normalize(0, 1), cmap), cax=cax, orientation="horizontal")
    cb.set_ticks([0, 0.5, 1], labels=["t_min", "mid", "t_max"])
    cb.ax.tick_params(labelsize=7)
    cb.set_label("cable tension (relative to limits)", fontsize=7)
    label = scene.get("time_label", "time [s]")
    unit = " s" if label.startswith("time") else ""
    name = label.replace(" [s]", "")
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = target.with_name(f".{target.stem}.tmp{os.getpid()}{kind}")
    writer = _Writer(tmp, kind, w, h, fps)
    try:
        for k, t in enumerate(times):
            P, B, E, A, T = it.at(float(t))
            for j, pc in enumerate(bodies):
                hgt = scene["bases"][j]["height"]
                pc.set_verts(_prism(_to_world(outlines[j], B[j]), 0.0, hgt))
                r = float(np.max(np.linalg.norm(outlines[j], axis=1)))
                hx, hy = B[j, 0] + 1.3 * r * math.cos(B[j, 2]), B[j, 1] + 1.3 * r * math.sin(B[j, 2])
                headings[j].set_data_3d([B[j, 0], hx], [B[j, 1], hy], [hgt, hgt])
            colors, _ = tension_colors(T, scene["cables"])
            for i, ln in enumerate(cables):
                ln.set_data_3d([E[i, 0], A[i, 0]], [E[i, 1], A[i, 1]], [E[i, 2], A[i, 2]])
                ln.set_color(colors[i])
            plat.set_data_3d([P[0]], [P[1]], [P[2]])
            clock.set_text(f"{name} {t:7.2f}{unit} / {times[0] + duration:.2f}{unit}   ({speed:g}x)")
            fig.canvas.draw()
            rgb = np.asarray(fig.canvas.buffer_rgba())[:, :, :3]
            writer.add(rgb)
            if progress is not None:
                progress(k + 1, len(times))
        writer.close()
        os.replace(tmp, target)
    except BaseException:
        writer.abort()
        tmp.unlink(missing_ok=True)
        raise
    finally:
        plt.close(fig)
    LOG.debug("animation %s: %d frames %dx%d at %g fps", target, len(times), w, h, fps)
    return AnimationInfo(target, len(times), w, h, float(fps), speed)


class _Writer:
    """Frames into an MP4 (imageio-ffmpeg's ffmpeg, H.264, yuv420p) or a GIF (Pillow,
    each frame quantised as it comes)."""

    def __init__(self, path: Path, kind: str, w: int, h: int, fps: float):
        self.path, self.kind, self.fps = path, kind, fps
        self.frames: list = []
        self.gen = None
        if kind == ".mp4":
            import imageio_ffmpeg

            self.gen = imageio_ffmpeg.write_frames(str(path), (w, h), fps=fps, codec="libx264", pix_fmt_out="yuv420p",
                                                   quality=7, macro_block_size=16, output_params=["-movflags", "+faststart"],
                                                   ffmpeg_log_level="error")
            self.gen.send(None)

    def add(self, rgb: np.ndarray) -> None:
        if self.gen is not None:
            self.gen.send(np.ascontiguousarray(rgb))
        else:
            from PIL import Image

            self.frames.append(Image.fromarray(rgb).quantize(colors=256, method=Image.Quantize.MEDIANCUT))

    def close(self) -> None:
        if self.gen is not None:
            self.gen.close()
            self.gen = None
        elif self.frames:
            self.frames[0].save(self.path, format="GIF", save_all=True, append_images=self.frames[1:],
                                duration=int(round(1000 / self.fps)), loop=0, disposal=1)

    def abort(self) -> None:
        if self.gen is not None:
            try:
                self.gen.close()
            except Exception:  # noqa: BLE001 - already failing: keep the first error
                pass
            self.gen = None
