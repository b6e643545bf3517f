"""Figures of a planned path: the floor plan with the platform and base paths, the cables at
the start and at each way-point (``plot_plan``), and the capacity margin along the path's
states (``plot_margin``)."""

from __future__ import annotations

from pathlib import Path as FsPath

import numpy as np

from planner.atomic import save_figure_atomic
from planner.viz import pyplot
from planner.viz.floor import draw_floor_plan


def _save(fig, path):
    return save_figure_atomic(fig, path, dpi=110, bbox_inches="tight")


def plot_plan(sc, path, target) -> None:
    plt = pyplot()
    from matplotlib.patches import Circle

    robot = sc.robot
    coords = robot.platform.model.pose_coords
    ix = coords.index("x")
    iy = coords.index("y") if "y" in coords else None
    fig, ax = plt.subplots(figsize=(8, 6))
    radii = [b.radius if b.radius is not None else float(np.max(np.linalg.norm(b.footprint, axis=1)))
             for b in robot.bases]
    draw_floor_plan(ax, sc, base_radius=max(radii))  # light grey: obstacles inflated by the base radius
    P = np.array([s.platform for s in path.states])
    B = np.array([s.bases for s in path.states])
    colors = plt.cm.tab10(np.arange(robot.p) % 10)
    for j in range(robot.p):
        ax.plot(B[:, j, 0], B[:, j, 1], "-o", ms=2, color=colors[j], lw=1, label=robot.bases[j].name)
    py = P[:, iy] if iy is not None else np.zeros(len(P))
    ax.plot(P[:, ix], py, "k-", lw=2, label="platform")
    # cables at the start and at each segment's last state (the way-points)
    ends = [0] + [i for i in range(len(path.states)) if i == len(path.states) - 1
                  or path.states[i + 1].segment != path.states[i].segment]
    for i in ends:
        s = path.states[i]
        for c in robot.cables:
            b = s.bases[c.base]
            ax.plot([b[0], s.platform[ix]], [b[1], s.platform[iy] if iy is not None else 0.0], color="tab:red", lw=0.6, alpha=0.6)
        for j, b in enumerate(s.bases):
            r = robot.bases[j].radius or 0.1
            ax.add_patch(Circle(b[:2], r, fill=False, color=colors[j], lw=0.8))
    for k, wp in enumerate(sc.waypoints):
        ax.plot(wp.platform[ix], wp.platform[iy] if iy is not None else 0.0, "k*", ms=10)
        ax.annotate(f"wp{k + 1}", (wp.platform[ix], wp.platform[iy] if iy is not None else 0.0), fontsize=8,
                    xytext=(4, 4), textcoords="offset points")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"{sc.name}: {path.planner} seed {path.seed} ({path.status})")
    ax.legend(fontsize=7, loc="best")
    _save(fig, FsPath(target))
    plt.close(fig)


def plot_margin(sc, path, target) -> None:
    plt = pyplot()

    fig, ax = plt.subplots(figsize=(8, 3))
    mu = path.margins
    ax.plot(np.arange(len(mu)), mu, "-o", ms=3)
    ax.axhline(sc.planning.margin_min, color="tab:red", ls="--", label="margin_min")
    for i in range(1, len(path.states)):
        if path.states[i].segment != path.states[i - 1].segment:
            ax.axvline(i - 0.5, color="0.7", lw=0.8)
    ax.set_xlabel("path state")
    ax.set_ylabel("capacity margin mu")
    ax.legend(fontsize=8)
    _save(fig, FsPath(target))
    plt.close(fig)
