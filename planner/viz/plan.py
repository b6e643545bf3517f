"""Figures of a planned path: the floor plan with the platform and base paths, the cables
and base bodies at the start and at each way-point (``plot_plan``), and the capacity margin
along the path (``plot_margin``: over time [s] when an exported trajectory of the path is
given, else over the path's states, which have no time). x, y in metres (world frame),
margins in N (wrench units)."""

from __future__ import annotations

from pathlib import Path as FsPath

import numpy as np

from planner.atomic import save_figure_atomic
from planner.viz import pyplot
from planner.viz.floor import draw_floor_plan


def _save(fig, path):
    return save_figure_atomic(fig, path, dpi=110)


def _waypoint_states(path) -> list[int]:
    """Indices of the start state and of each segment's last state (its way-point)."""
    n = len(path.states)
    return [0] + [i for i in range(n) if i == n - 1 or path.states[i + 1].segment != path.states[i].segment]


def plot_plan(sc, path, target) -> None:
    """The floor plan (x, y [m]) with each base's path, the platform's path, the base
    bodies and cables at the start and at each way-point, and the way-points."""
    plt = pyplot()
    from matplotlib.patches import Circle

    robot = sc.robot
    coords = robot.platform.model.pose_coords
    ix = coords.index("x")
    iy = coords.index("y") if "y" in coords else None
    fig, ax = plt.subplots(figsize=(8, 7.5), layout="constrained")
    radii = [b.radius if b.radius is not None else float(np.max(np.linalg.norm(b.footprint, axis=1)))
             for b in robot.bases]
    draw_floor_plan(ax, sc, base_radius=max(radii))
    P = np.array([s.platform for s in path.states])
    B = np.array([s.bases for s in path.states])
    colors = plt.cm.tab10(np.arange(robot.p) % 10)
    for j in range(robot.p):
        ax.plot(B[:, j, 0], B[:, j, 1], "-o", ms=2.5, color=colors[j], lw=1, zorder=4,
                label=f"base {robot.bases[j].name}: path (dots: states)")
    py = P[:, iy] if iy is not None else np.zeros(len(P))
    ax.plot(P[:, ix], py, "k-", lw=2, zorder=5, label="platform path")
    for n, i in enumerate(_waypoint_states(path)):
        s = path.states[i]
        for c in robot.cables:
            b = s.bases[c.base]
            ax.plot([b[0], s.platform[ix]], [b[1], s.platform[iy] if iy is not None else 0.0], color="0.25", ls=":",
                    lw=0.8, zorder=3, label="cables at the start and at each way-point" if n == 0 and c is robot.cables[0]
                    else None)
        for j, b in enumerate(s.bases):
            ax.add_patch(Circle(b[:2], radii[j], fill=False, color=colors[j], lw=0.9, zorder=4,
                                label="base body at the start and at each way-point" if n == 0 and j == 0 else None))
    for k, wp in enumerate(sc.waypoints):
        x, y = wp.platform[ix], wp.platform[iy] if iy is not None else 0.0
        ax.plot(x, y, "*", color="gold", mec="k", ms=12, zorder=7, label="way-point (action, payload)" if k == 0 else None)
        text = f"wp{k + 1}" + (f" {wp.action}" if wp.action else "") + (f" {wp.payload:g} kg" if wp.payload is not None else "")
        ax.annotate(text, (x, y), fontsize=8, xytext=(0, 9), textcoords="offset points", ha="center", va="bottom", zorder=8,
                    bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "0.6", "alpha": 0.85})
    (x0, y0), (x1, y1) = sc.floor
    pad = 0.03 * max(x1 - x0, y1 - y0)
    ax.set_xlim(x0 - pad, x1 + pad)
    ax.set_ylim(y0 - pad, y1 + pad)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"{sc.name}: {path.planner} path, seed {path.seed} ({path.status}), {len(path.states)} states")
    fig.legend(fontsize=7, loc="outside lower center", ncol=2, frameon=False)
    _save(fig, FsPath(target))
    plt.close(fig)


def _binding_at(sc, trajectory, k: int) -> str:
    """The constraints binding the capacity margin at sample ``k`` of a trajectory."""
    from planner.viz.scene import binding_along

    payloads = sc.payloads()
    seg = int(min(max(trajectory.segment[k], 0), len(payloads) - 1)) if payloads else 0
    load = np.array([payloads[seg] if payloads else 0.0])
    return binding_along(sc, trajectory.platform[k:k + 1], trajectory.bases[k:k + 1], load)[0]


def plot_margin(sc, path, target, trajectory=None) -> None:
    """Capacity margin mu [N] along the path against margin_min: over time [s] from an
    exported trajectory of the path (:class:`planner.exporters.reader.ExportedTrajectory`)
    when given, else at the path's states; the least margin marked with its binding
    constraint (named by the path's states)."""
    plt = pyplot()

    fig, ax = plt.subplots(figsize=(9, 3.6), layout="constrained")
    mu_states = path.margins
    i_min = int(np.argmin(mu_states))
    binding = path.states[i_min].binding or "-"
    if trajectory is not None:
        t, mu = np.asarray(trajectory.t), np.asarray(trajectory.margin, dtype=float)
        ax.plot(t, mu, "-", lw=1.4, color="tab:blue", label="capacity margin mu (trajectory samples)")
        k = int(np.nanargmin(mu))
        ax.plot(t[k], mu[k], "v", color="tab:purple", ms=8,
                label=f"least margin {mu[k]:.3f} N at {t[k]:.2f} s\n(binding: {_binding_at(sc, trajectory, k)})")
        seg = np.asarray(trajectory.segment)
        arrivals = [t[i] for i in range(1, len(seg)) if seg[i] != seg[i - 1]] + [t[-1]]
        for n, ta in enumerate(arrivals):
            ax.axvline(ta, color="0.6", lw=0.8, ls="-.", label="arrival at a way-point" if n == 0 else None)
        ax.set_xlabel("time [s]")
        ax.set_xlim(t[0], t[-1])
        what = f"over time ({trajectory.metadata.get('parametrization', {}).get('method', 'timed')} trajectory)" \
            if isinstance(trajectory.metadata, dict) else "over time"
    else:
        x = np.arange(len(mu_states))
        ax.plot(x, mu_states, "-o", ms=3, color="tab:blue", label="capacity margin mu at a path state")
        ax.plot(i_min, mu_states[i_min], "v", color="tab:purple", ms=8,
                label=f"least margin {mu_states[i_min]:.3f} N (binding: {binding})")
        ends = _waypoint_states(path)[1:]
        for n, i in enumerate(ends):
            ax.axvline(i, color="0.6", lw=0.8, ls="-.", label="way-point state" if n == 0 else None)
        ax.set_xlabel("path state (index; a path has no time: see mcdpr time)")
        what = "at the path's states"
    ax.axhline(sc.planning.margin_min, color="tab:red", ls="--", label=f"margin_min {sc.planning.margin_min:g} N")
    ax.set_ylabel("capacity margin mu [N]")
    ax.set_title(f"{sc.name}: capacity margin {what}, {path.planner} seed {path.seed}", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    _save(fig, FsPath(target))
    plt.close(fig)
