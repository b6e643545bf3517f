"""Reproduce the wrench analyses of thesis chapter 4 under results/wrench/.

* ``planar_aws.png``: the AWS of the planar point-mass robot (1.5 kg platform, thesis 4.2.1)
  with cable limits only (zonotope) and with base tipping and sliding (Fig. 4.3e), and the
  facets of the latter by the hyperplane shifting method, named by their constraints
  (Fig. 4.3f);
* ``planar_wfw.png``: its static workspace, the region lost to tipping or sliding in grey
  (Fig. 4.3b);
* ``fastkit_wfw_<spacing>.png``: FASTKIT's wrench-feasible workspace in the x-z plane for two
  base spacings (Fig. 4.7), with the TDA-study limits (0-200 N) and a 10 kg platform
  carrying 5 kg, where base stability matters;
* ``summary.md``: the numbers.

Usage: python scripts/reproduce_wrench.py [--out results/wrench] [--grid N]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from planner.model.config import Configuration
from planner.model.variants import robot_variant
from planner.statics.snapshot import statics_at
from planner.wrench.aws_hrep import aws_facets
from planner.wrench.aws_vrep import aws_hull
from planner.wrench.capacity_margin import capacity_margin, required_wrench_set
from planner.wrench.tension_space import tension_spaces
from planner.viz.workspace import plot_workspace
from planner.wrench.workspace import workspace_map

def _save(fig, path: Path) -> None:
    tmp = path.with_name(path.stem + ".tmp" + path.suffix)
    fig.savefig(tmp, dpi=110)
    tmp.replace(path)


def planar_aws(out: Path) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    robot = robot_variant("planar_2base_4cable", platform_mass=1.5)
    bases = np.array([[0.0, 0.0, 0.0], [6.0, 0.0, np.pi]])
    cfg = Configuration.of(robot, [1.2, 1.0], bases)
    s = statics_at(robot, cfg)
    fig, axes = plt.subplots(1, 2, figsize=(13, 5.8))
    lines = []
    for with_bases, colour, label in ((False, "k", "cable limits only (CDPR)"), (True, "tab:green", "MCDPR")):
        hull = aws_hull(s.W, tension_spaces(robot, s, with_bases))
        P = hull.points
        from scipy.spatial import ConvexHull

        h = ConvexHull(P)
        ring = np.append(h.vertices, h.vertices[0])
        ax = axes[0]
        if with_bases:
            ax.fill(P[ring, 0], P[ring, 1], color=colour, alpha=0.35, label=label)
        else:
            ax.plot(P[ring, 0], P[ring, 1], color=colour, lw=1.5, label=label)
        lines.append(f"- {label}: AWS area {hull.volume:.0f} N^2, {len(h.vertices)} vertices")
    rws = required_wrench_set(robot, cfg)
    res = capacity_margin(robot, cfg, rws)
    for ax in axes:
        ax.plot(rws[:, 0], rws[:, 1], "r*", ms=12, label="required wrench (weight)")
        ax.set_xlabel("f_x [N]")
        ax.set_ylabel("f_z [N]")
        ax.set_aspect("equal", adjustable="datalim")
    axes[0].set_title("V-representation of the AWS (Qhull)", fontsize=10)
    axes[0].legend(fontsize=8)
    facets = aws_facets(s.W, tension_spaces(robot, s, True), robot.m)
    ax = axes[1]
    P = aws_hull(s.W, tension_spaces(robot, s, True)).points
    ext = np.abs(P).max() * 1.3
    tt = np.linspace(-ext, ext, 2)
    for e, d, names in zip(facets.normals, facets.offsets, facets.binding):
        base_rows = [x for x in names if not x.startswith("tension")]
        style = dict(color="tab:red", lw=1.4) if base_rows else dict(color="0.5", lw=0.8)
        p0 = e * d
        tang = np.array([-e[1], e[0]])
        seg = p0[None, :] + tt[:, None] * tang[None, :]
        ax.plot(seg[:, 0], seg[:, 1], **style)
        if base_rows:
            ax.annotate(", ".join(base_rows), p0, fontsize=7, color="tab:red")
    ring = np.append(ConvexHull(P).vertices, ConvexHull(P).vertices[0])
    ax.fill(P[ring, 0], P[ring, 1], color="tab:green", alpha=0.35)
    ax.set_xlim(P[:, 0].min() - 0.3 * ext, P[:, 0].max() + 0.3 * ext)
    ax.set_ylim(P[:, 1].min() - 0.3 * ext, P[:, 1].max() + 0.3 * ext)
    ax.set_title("H-representation by hyperplane shifting (red: tipping/sliding facets)", fontsize=10)
    fig.suptitle(f"{robot.name}, 1.5 kg platform at x = 1.2 m, z = 1.0 m: mu = {res.margin:.1f} N "
                 f"(cable limits only {res.margin_cdpr:.1f} N; binding {', '.join(res.binding)})", fontsize=10)
    fig.tight_layout()
    _save(fig, out / "planar_aws.png")
    plt.close(fig)
    n_base = sum(1 for names in facets.binding if any(not x.startswith("tension") for x in names))
    lines.append(f"- HSM: {len(facets.offsets)} facets, {n_base} of them from tipping or sliding; "
                 f"margin {res.margin:.3f} N (CDPR {res.margin_cdpr:.3f} N), binding {', '.join(res.binding)}")
    return lines


def planar_wfw(out: Path, n: int) -> list[str]:
    robot = robot_variant("planar_2base_4cable", platform_mass=1.5)
    bases = np.array([[0.0, 0.0, 0.0], [6.0, 0.0, np.pi]])
    t0 = time.perf_counter()
    ws = workspace_map(robot, bases, [3.0, 1.0], [("x", np.linspace(0.2, 5.8, n)), ("z", np.linspace(0.05, 2.95, n))])
    dt = time.perf_counter() - t0
    plot_workspace(ws, out / "planar_wfw.png", title=f"{robot.name} (1.5 kg): static workspace; "
                   "grey: lost to tipping/sliding")
    return [f"- planar static workspace {n} x {n}: MCDPR feasible {int(ws.feasible.sum())}, lost to tipping/sliding "
            f"{int(ws.lost_to_bases.sum())}, CDPR feasible {int((ws.margin_cdpr >= 0).sum())} ({dt:.1f} s)"]


def fastkit_wfw(out: Path, n: int) -> list[str]:
    robot = robot_variant("fastkit", platform_mass=10.0, tension=[0.0, 200.0])
    lines = []
    for rho in (2.5, 4.0):
        bases = np.array([[0.0, 0.0, 0.0], [rho, 0.0, np.pi]])
        t0 = time.perf_counter()
        ws = workspace_map(robot, bases, [rho / 2, 0, 1.0, 0, 0, 0],
                           [("x", np.linspace(0.5, rho - 0.5, n)), ("z", np.linspace(0.1, 2.3, n))],
                           payload=5.0)
        dt = time.perf_counter() - t0
        plot_workspace(ws, out / f"fastkit_wfw_{rho:.1f}m.png",
                       title=f"FASTKIT, bases {rho} m apart, 10 kg + 5 kg, 0-200 N: WFW (y = 0, level)\n"
                             "coloured: MCDPR feasible; grey: lost to tipping/sliding")
        lines.append(f"- FASTKIT WFW, bases {rho} m apart, {n} x {n}: MCDPR feasible {int(ws.feasible.sum())}, "
                     f"lost to tipping/sliding {int(ws.lost_to_bases.sum())}, CDPR feasible "
                     f"{int((ws.margin_cdpr >= 0).sum())}, max mu {np.nanmax(ws.margin):.1f} ({dt:.1f} s)")
    return lines


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/wrench")
    ap.add_argument("--grid", type=int, default=60, help="grid points per axis (default 60)")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    lines = ["# Wrench analysis (thesis chapter 4)", "", "`python scripts/reproduce_wrench.py`", ""]
    for step in (planar_aws, lambda o: planar_wfw(o, args.grid), lambda o: fastkit_wfw(o, args.grid)):
        new = step(out)
        print("\n".join(new), flush=True)
        lines += new
    tmp = out / "summary.md.tmp"
    tmp.write_text("\n".join(lines) + "\n")
    tmp.replace(out / "summary.md")


if __name__ == "__main__":
    main()
