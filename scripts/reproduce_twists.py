"""Reproduce the twist results of thesis chapter 5 (and the wrench bars of Fig. 4.8).

* FASTKIT (5.3.2, Figs. 4.8 and 5.3b): the largest wrench and twist components along each
  world axis, fixed against moving bases. Wrenches: classical CDPR (bases bolted down,
  cable limits only) against MCDPR (tipping and sliding of the bases), for the hardware
  limits (0-45 N, 5 kg) and the TDA study's (0-200 N, 10 kg). Twists: locked bases against
  the active base moving along x only (the robot file, thesis 6.2) and with all three RPP
  joints at 0.2 m/s, 0.2 rad/s (thesis Eq. 5.29-5.31).
* Planar 2 bases, 4 cables (5.3.1, Fig. 5.2): the ATS for fixed and moving bases with the
  required twist [1.15, 1.675] m/s, with the thesis' joint limits (|rho_dot| <= 0.8 m/s,
  |l_dot| <= 2 m/s; the robot file has 0.5 and 1 m/s), and a map over the workspace of
  where the required twist is outside the fixed-base ATS and inside the moving-base ATS.

Usage: python scripts/reproduce_twists.py [--out results/twists] [--step 0.05]
Writes PNG figures, summary.json and summary.md into the output directory.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from pathlib import Path

import numpy as np

import planner
from planner.atomic import save_figure_atomic, write_text_atomic
from planner.kinematics import (available_twist_set, first_order_model, margin_of,
                                subsystem_twist_sets, twist_capability, wrench_capability)
from planner.model.robot import Robot, frozen_array
from planner.statics.snapshot import statics_at

RTS_PLANAR = np.array([1.15, 1.675])  # m/s, thesis 5.3.1
PLANAR_BASES = [[0.0, 0.0, 0.0], [6.0, 0.0, np.pi]]
FASTKIT_BASES = [[0.0, 0.0, 0.0], [3.4, 0.0, np.pi]]


# --------------------------------------------------------------------------------------
# robot variants


def variant(robot: Robot, label: str, bases: dict[int, dict] | None = None, **cable) -> Robot:
    """``robot`` with fields of some bases (index -> changes) and of every cable replaced."""
    bs = list(robot.bases)
    for j, ch in (bases or {}).items():
        bs[j] = dataclasses.replace(bs[j], **ch)
    cable = {k: frozen_array(v) if isinstance(v, (list, tuple)) else v for k, v in cable.items()}
    cs = tuple(dataclasses.replace(c, **cable) for c in robot.cables)
    return dataclasses.replace(robot, bases=tuple(bs), cables=cs, source=f"{robot.source} ({label})")


# --------------------------------------------------------------------------------------
# output helpers


def save_figure(fig, path):
    return save_figure_atomic(fig, path, format="png", dpi=130, bbox_inches="tight")


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


# --------------------------------------------------------------------------------------
# FASTKIT capability bars


def fastkit_capabilities(pose) -> dict:
    """Wrench and twist capability of FASTKIT at ``pose`` for every variant."""
    fk = planner.load_robot("fastkit")
    fk200 = variant(planner.load_robot("fastkit"), "0-200 N, 10 kg", tension=[0.0, 200.0])
    fk200 = dataclasses.replace(fk200, platform=dataclasses.replace(fk200.platform, mass=10.0))
    holo = variant(fk, "active base RPP: yaw, x, y", bases={1: {"mobility": "holonomic", "speed": 0.2, "yaw_rate": 0.2}})
    out: dict = {"pose": list(map(float, pose)), "bases": FASTKIT_BASES, "wrench": {}, "twist": {}}
    for key, robot in (("45N", fk), ("200N", fk200)):
        cfg = planner.Configuration.of(robot, pose, FASTKIT_BASES)
        s = statics_at(robot, cfg)
        for kind, wb in (("fixed", False), ("moving", True)):
            c = wrench_capability(robot, cfg, with_bases=wb, statics=s)
            out["wrench"][f"{key}_{kind}"] = {"names": list(c.names), "positive": c.positive.tolist(),
                                               "negative": c.negative.tolist(), "w0": c.origin.tolist(),
                                               "positive_binding": [list(b) for b in c.positive_binding],
                                               "negative_binding": [list(b) for b in c.negative_binding]}
    cfg = planner.Configuration.of(fk, pose, FASTKIT_BASES)
    for key, robot, mv in (("fixed", fk, False), ("moving_x_only", fk, True), ("moving_rpp", holo, True)):
        c = twist_capability(robot, cfg, moving_bases=mv)
        joints = first_order_model(robot, cfg, moving_bases=mv).base_joints
        out["twist"][key] = {"names": list(c.names), "value": c.positive.tolist(), "joints": list(joints),
                             "binding": [list(b) for b in c.positive_binding]}
    return out


def plot_fastkit(cap: dict, path: Path, title: str) -> None:
    plt = _plt()
    fig, axes = plt.subplots(2, 2, figsize=(12, 8))
    series_w = [("45N_fixed", "CDPR (fixed bases), 0-45 N", "#4c72b0"),
                ("45N_moving", "MCDPR (tipping, sliding), 0-45 N", "#55a868"),
                ("200N_fixed", "CDPR, 0-200 N, 10 kg", "#8172b2"),
                ("200N_moving", "MCDPR, 0-200 N, 10 kg", "#c44e52")]
    series_t = [("fixed", "fixed bases", "#4c72b0"),
                ("moving_x_only", "active base x-only, 0.2 m/s (robot file)", "#55a868"),
                ("moving_rpp", "active base yaw+x+y, 0.2 (thesis 5.29-5.31)", "#dd8452")]
    panels = [(axes[0, 0], "wrench", slice(0, 3), "force [N]", "largest force along the axis"),
              (axes[0, 1], "wrench", slice(3, 6), "moment [N m]", "largest moment about the axis"),
              (axes[1, 0], "twist", slice(0, 3), "linear velocity [m/s]", "largest linear velocity along the axis"),
              (axes[1, 1], "twist", slice(3, 6), "angular velocity [rad/s]", "largest angular velocity about the axis")]
    for ax, kind, sl, ylabel, ttl in panels:
        series = series_w if kind == "wrench" else series_t
        width = 0.8 / len(series)
        for i, (key, label, color) in enumerate(series):
            d = cap[kind][key]
            names = d["names"][sl]
            if kind == "wrench":
                pos, neg = np.array(d["positive"][sl]), np.array(d["negative"][sl])
                val, low = np.fmax(pos, neg), np.fmin(pos, neg)
            else:
                val = low = np.array(d["value"][sl])
            x = np.arange(len(names)) + (i - (len(series) - 1) / 2) * width
            ax.bar(x, val, width, label=label, color=color)
            if kind == "wrench":
                ax.plot(np.repeat(x, 2).reshape(-1, 2).T + np.array([[-width / 2.5], [width / 2.5]]),
                        np.vstack([low, low]), color="k", lw=1.2)
        ax.set_xticks(np.arange(len(names)))
        ax.set_xticklabels(names)
        ax.set_ylabel(ylabel)
        ax.set_title(ttl, fontsize=10)
        ax.legend(fontsize=7)
        ax.grid(axis="y", alpha=0.3)
    fig.suptitle(title + "\nwrench bars: the larger of the + and - directions; black tick: the smaller one",
                 fontsize=10)
    save_figure(fig, path)
    plt.close(fig)


# --------------------------------------------------------------------------------------
# planar 2-base twist sets


def planar_robots() -> dict[str, Robot]:
    r = planner.load_robot("planar_2base_4cable")
    thesis = variant(r, "thesis 5.3.1 limits: bases 0.8 m/s, cables 2 m/s",
                     bases={0: {"speed": 0.8}, 1: {"speed": 0.8}}, speed=2.0)
    return {"thesis_limits": thesis, "robot_file": r}


def planar_margins(robot: Robot, pose) -> dict:
    from planner.wrench.capacity_margin import capacity_margin

    cfg = planner.Configuration.of(robot, pose, PLANAR_BASES)
    out = {"capacity_margin_N": capacity_margin(robot, cfg).margin}
    for kind, mv in (("fixed", False), ("moving", True)):
        fm = first_order_model(robot, cfg, moving_bases=mv)
        ats = available_twist_set(fm)
        nu = margin_of(ats, RTS_PLANAR[None, :])
        th = subsystem_twist_sets(fm)
        out[kind] = {"nu": nu.margin, "binding": list(nu.binding), "inside": bool(nu.margin > 0),
                     "in_thesis_union": bool(th.union_contains(RTS_PLANAR[None, :])[0]),
                     "in_thesis_intersection": bool(th.intersection_contains(RTS_PLANAR[None, :])[0]),
                     "capability_vx": float(_extent(ats, 0)), "capability_vz": float(_extent(ats, 1))}
        out[kind]["_ats"], out[kind]["_thesis"] = ats, th
    return out


def _extent(ats, k: int) -> float:
    e = np.zeros(ats.normals.shape[1])
    e[k] = 1.0
    rate = ats.normals @ e
    return float(np.min(ats.offsets[rate > 1e-12] / rate[rate > 1e-12]))


def _polygon(V: np.ndarray) -> np.ndarray:
    c = V.mean(axis=0)
    order = np.argsort(np.arctan2(V[:, 1] - c[1], V[:, 0] - c[0]))
    return V[order]


def planar_map(robot: Robot, step: float, with_union: bool = True):
    """nu (2, Z, X) of the required twist for fixed [0] and moving [1] bases over a grid of
    platform positions, and whether the thesis' union of subsystem polytopes holds it."""
    xs = np.round(np.arange(0.6, 5.4 + 1e-9, step), 6)
    zs = np.round(np.arange(0.3, 2.9 + 1e-9, step), 6)
    nu = np.empty((2, len(zs), len(xs)))
    union = np.zeros((2, len(zs), len(xs)), dtype=bool)
    for a, z in enumerate(zs):
        for b, x in enumerate(xs):
            cfg = planner.Configuration.of(robot, [x, z], PLANAR_BASES)
            s = statics_at(robot, cfg, with_bases=False)
            for k, mv in enumerate((False, True)):
                fm = first_order_model(robot, cfg, statics=s, moving_bases=mv)
                nu[k, a, b] = margin_of(available_twist_set(fm), RTS_PLANAR[None, :]).margin
                if with_union:
                    union[k, a, b] = subsystem_twist_sets(fm).union_contains(RTS_PLANAR[None, :])[0]
    return xs, zs, nu, union


def plot_planar_sets(robot: Robot, poses: dict[str, list[float]], margins: dict, path: Path) -> None:
    plt = _plt()
    from matplotlib.patches import Polygon

    fig, axes = plt.subplots(len(poses), 2, figsize=(11, 5.6 * len(poses)), squeeze=False)
    for row, (label, pose) in enumerate(poses.items()):
        lim = 2.2 * max(np.abs(margins[label][k]["_ats"].vertices).max() for k in ("fixed", "moving"))
        for col, kind in enumerate(("fixed", "moving")):
            ax = axes[row, col]
            d = margins[label][kind]
            for sub in d["_thesis"].sets:
                P = _polygon(sub.polytope.vertices)
                ax.add_patch(Polygon(P, closed=True, fc="0.5", alpha=0.08, ec="none"))
                ax.add_patch(Polygon(P, closed=True, fill=False, ls="--", lw=0.8, ec="0.4"))
            V = _polygon(d["_ats"].vertices)
            ax.add_patch(Polygon(V, closed=True, fc="#55a868", alpha=0.6, ec="#2d6a3e", lw=1.5))
            ax.plot(*RTS_PLANAR, "o", color="red", ms=6, zorder=5)
            ax.set_xlim(-lim, lim)
            ax.set_ylim(-lim, lim)
            ax.set_aspect("equal")
            ax.axhline(0, color="0.8", lw=0.5)
            ax.axvline(0, color="0.8", lw=0.5)
            ax.set_xlabel("vx [m/s]")
            ax.set_ylabel("vz [m/s]")
            where = "inside" if d["inside"] else "outside"
            ax.set_title(f"{label} pose [x, z] = {pose} m, {kind} bases\n"
                         f"required twist (red) {where} the ATS (green): nu = {d['nu']:+.3f} m/s", fontsize=9)
    fig.suptitle("Planar MCDPR, 2 bases, 4 cables (thesis Fig. 5.2b, c); limits |rho_dot| <= 0.8 m/s, "
                 "|l_dot| <= 2 m/s\ndashed, grey: the thesis' 6 subsystem polytopes P_s (clipped); "
                 "their intersection is the ATS", fontsize=10)
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)


def plot_planar_map(robot: Robot, xs, zs, nu, poses: dict, path: Path) -> None:
    plt = _plt()
    from matplotlib.colors import ListedColormap

    cls = np.where(nu[0] > 0, 2, np.where(nu[1] > 0, 1, 0))  # 0 outside both, 1 thesis case, 2 inside both
    fig, ax = plt.subplots(figsize=(10, 5.5))
    cmap = ListedColormap(["#c44e52", "#55a868", "#a6bddb"])
    dx, dz = xs[1] - xs[0], zs[1] - zs[0]
    ax.imshow(cls, origin="lower", cmap=cmap, vmin=-0.5, vmax=2.5, aspect="equal",
              extent=[xs[0] - dx / 2, xs[-1] + dx / 2, zs[0] - dz / 2, zs[-1] + dz / 2])
    cfg = planner.Configuration.of(robot, [3.0, 1.5], PLANAR_BASES)
    ex = statics_at(robot, cfg, with_bases=False).exits
    ax.plot(ex[:, 0], ex[:, 2], "ks", ms=6, label="cable exit points")
    for label, p in poses.items():
        ax.plot(*p, "k*", ms=12)
        ax.annotate(label, p, xytext=(5, 5), textcoords="offset points")
    import matplotlib.patches as mpatches
    handles = [mpatches.Patch(color="#55a868", label="outside fixed-base ATS, inside moving-base ATS (thesis 5.3.1)"),
               mpatches.Patch(color="#a6bddb", label="inside both"),
               mpatches.Patch(color="#c44e52", label="outside both")]
    ax.legend(handles=handles + ax.get_legend_handles_labels()[0][:1], fontsize=8, loc="upper center",
              bbox_to_anchor=(0.5, -0.12), ncol=2)
    ax.set_xlabel("platform x [m]")
    ax.set_ylabel("platform z [m]")
    ax.set_title("Required twist [1.15, 1.675] m/s over the workspace (thesis limits)", fontsize=10)
    save_figure(fig, path)
    plt.close(fig)


# --------------------------------------------------------------------------------------


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default="results/twists")
    ap.add_argument("--step", type=float, default=0.05, help="grid step of the planar workspace map [m]")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    summary: dict = {}

    # FASTKIT
    fk_poses = {"nominal": [1.7, 0.0, 1.2, 0.0, 0.0, 0.0], "offset": [1.2, 0.0, 1.2, 0.0, 0.0, 0.0]}
    summary["fastkit"] = {}
    for label, pose in fk_poses.items():
        cap = fastkit_capabilities(pose)
        summary["fastkit"][label] = cap
        plot_fastkit(cap, out / f"fastkit_capability_{label}.png",
                     f"FASTKIT wrench and twist capability (thesis Figs. 4.8, 5.3b), platform {pose}, "
                     f"bases {FASTKIT_BASES[0]}, [3.4, 0, pi]")

    # planar
    robots = planar_robots()
    thesis = robots["thesis_limits"]
    xs, zs, nu, union = planar_map(thesis, args.step)
    holds = (nu[0] <= 0) & (nu[1] > 0)
    # the pose nearest the workspace centre among those where a cable runs within a few
    # degrees of the required velocity (nu_fixed at 90% of its most negative value)
    X, Z = np.meshgrid(xs, zs)
    strong = holds & (nu[0] <= 0.9 * nu[0].min())
    dist = np.where(strong, np.hypot(X - 3.0, Z - 1.5), np.inf)
    a, b = np.unravel_index(np.argmin(dist), dist.shape)
    poses = {"centre": [3.0, 1.5], "chosen": [float(xs[b]), float(zs[a])]}
    margins = {label: planar_margins(thesis, p) for label, p in poses.items()}
    file_margins = {label: planar_margins(robots["robot_file"], p) for label, p in poses.items()}
    _, _, nu_file, _ = planar_map(robots["robot_file"], max(args.step, 0.1), with_union=False)
    plot_planar_sets(thesis, poses, margins, out / "planar_twist_sets.png")
    plot_planar_map(thesis, xs, zs, nu, poses, out / "planar_rts_map.png")

    def clean(d):
        return {k: ({kk: vv for kk, vv in v.items() if not kk.startswith("_")} if isinstance(v, dict) else v)
                for k, v in d.items()}

    summary["planar"] = {
        "rts": RTS_PLANAR.tolist(), "bases": PLANAR_BASES, "poses": poses,
        "thesis_limits": {label: clean(m) for label, m in margins.items()},
        "robot_file_limits": {label: clean(m) for label, m in file_margins.items()},
        "map": {"step": args.step, "points": int(nu[0].size),
                "outside_fixed_inside_moving": float(holds.mean()),
                "inside_both": float(((nu[0] > 0) & (nu[1] > 0)).mean()),
                "outside_both": float(((nu[0] <= 0) & (nu[1] <= 0)).mean()),
                "inside_fixed_outside_moving": float(((nu[0] > 0) & (nu[1] <= 0)).mean()),
                "min_nu_fixed": float(nu[0].min()),
                "thesis_union_holds_rts_fixed": float(union[0].mean()),
                "thesis_union_holds_rts_moving": float(union[1].mean()),
                "robot_file_limits_outside_both": float(((nu_file[0] <= 0) & (nu_file[1] <= 0)).mean())},
    }
    write_text_atomic(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    write_text_atomic(out / "summary.md", markdown(summary))
    print((out / "summary.md").read_text())
    return 0


def twist_gain(s: dict, label: str, key: str) -> str:
    cap = s["fastkit"][label]["twist"]
    ratio = np.array(cap[key]["value"]) / np.array(cap["fixed"]["value"])
    k = int(np.argmax(ratio))
    return f"{100 * (ratio[k] - 1):.1f}% ({cap[key]['names'][k]})"


def fz_drop(s: dict, label: str) -> str:
    cap = s["fastkit"][label]["wrench"]
    k = cap["200N_fixed"]["names"].index("fz")
    a, b = cap["200N_fixed"]["positive"][k], cap["200N_moving"]["positive"][k]
    names = ", ".join(cap["200N_moving"]["positive_binding"][k])
    return f"{a:.0f} N -> {b:.0f} N, binding facet: {names}"


def markdown(s: dict) -> str:
    L = ["# Twist feasibility and capability (thesis chapter 5)", "",
         "Generated by `scripts/reproduce_twists.py`. Twists in the world frame, "
         "[vx, vy, vz, wx, wy, wz] (m/s, rad/s); wrenches [fx, fy, fz, mx, my, mz] (N, N m), moments about the "
         "platform origin.", ""]
    p = s["planar"]
    m = p["map"]
    L += ["## Planar MCDPR, 2 bases, 4 cables (thesis 5.3.1, Fig. 5.2)", "",
          f"Required twist t = {p['rts']} m/s. Bases at x = 0 and 6 m (x-only). The thesis' joint limits "
          "(|rho_dot| <= 0.8 m/s, |l_dot| <= 2 m/s) differ from the robot file's (0.5 m/s, 1 m/s): the figures "
          "use a variant with the thesis' limits. The thesis does not give the platform pose of Fig. 5.2a.", ""]
    L += ["| pose [x, z] m | limits | nu fixed [m/s] | nu moving [m/s] | outside for fixed, inside for moving? | "
          "in thesis union (fixed / moving) | binding joints (fixed; moving) |", "|---|---|---|---|---|---|---|"]
    for key, name in (("thesis_limits", "thesis"), ("robot_file_limits", "robot file")):
        for label, d in p[key].items():
            ok = (not d["fixed"]["inside"]) and d["moving"]["inside"]
            L.append(f"| {label} {p['poses'][label]} | {name} | {d['fixed']['nu']:+.3f} | {d['moving']['nu']:+.3f} | "
                     f"{'yes' if ok else 'no'} | {d['fixed']['in_thesis_union']} / {d['moving']['in_thesis_union']} | "
                     f"{', '.join(d['fixed']['binding'])}; {', '.join(d['moving']['binding'])} |")
    cm = {label: d["capacity_margin_N"] for label, d in p["thesis_limits"].items()}
    held = "Both poses hold" if all(v > 0 for v in cm.values()) else "Not every pose holds"
    L += ["", f"{held} the 8 kg platform statically (capacity margin with base tipping and sliding, 0-280 N: "
          + ", ".join(f"{label} {v:.1f} N" for label, v in cm.items()) + ")."]
    L += ["", f"Over the workspace (x in [0.6, 5.4] m, z in [0.3, 2.9] m, step {m['step']} m, {m['points']} poses) "
          "with the thesis' limits, the required twist is:", "",
          f"- outside the fixed-base ATS and inside the moving-base ATS (the thesis' observation): "
          f"{100 * m['outside_fixed_inside_moving']:.1f}% of the poses,",
          f"- inside both: {100 * m['inside_both']:.1f}%,",
          f"- outside both: {100 * m['outside_both']:.1f}%,",
          f"- inside fixed but outside moving: {100 * m['inside_fixed_outside_moving']:.1f}% (never expected: "
          "moving bases only add joint velocities).", "",
          f"With the robot file's limits the required twist (|t| = 2.03 m/s) is outside both sets at "
          f"{100 * m['robot_file_limits_outside_both']:.0f}% of the poses.", "",
          "So with our geometry the thesis' statement holds, but only in two bands of the workspace where a cable "
          "runs within about 10 degrees of the required velocity (55 degrees above the horizontal): |t| = 2.032 m/s "
          "exceeds the 2 m/s cable limit by 1.6%, so a fixed-base ATS excludes it only there, and never by more "
          f"than {-m['min_nu_fixed']:.3f} m/s. At the centre pose the required twist is inside both sets. The "
          "'chosen' pose is the one nearest the workspace centre among the poses where a cable is within a few "
          "degrees of parallel to the required twist (nu_fixed within 90% of its most negative value); it was "
          "picked by that rule, the thesis does not give its pose.", "",
          "The thesis' C(4, 2) = 6 subsystem polytopes P_s (dashed in `planar_twist_sets.png`): their "
          "intersection equals the exact ATS (Helly's theorem: each base's joints span fewer than n twist "
          "directions; tested), their union is much larger and contains twists that need a cable faster than "
          "2 m/s. Read as the union, the thesis' statement would fail: the union of the fixed-base P_s holds the "
          f"required twist at {100 * m['thesis_union_holds_rts_fixed']:.0f}% of the poses (moving: "
          f"{100 * m['thesis_union_holds_rts_moving']:.0f}%).", "",
          "Figures: `planar_twist_sets.png` (Fig. 5.2b, c style), `planar_rts_map.png`.", ""]
    L += ["## FASTKIT (thesis 4.2.3, 5.3.2, Figs. 4.8 and 5.3b)", ""]
    for label, cap in s["fastkit"].items():
        L += [f"### Platform {cap['pose']}, bases [0, 0, 0] and [3.4, 0, pi] ({label})", "",
              "| quantity | " + " | ".join(cap["wrench"]["45N_fixed"]["names"]) + " |",
              "|---|" + "---|" * 6]
        for key, name in (("45N_fixed", "wrench, CDPR, 0-45 N"), ("45N_moving", "wrench, MCDPR, 0-45 N"),
                          ("200N_fixed", "wrench, CDPR, 0-200 N, 10 kg"), ("200N_moving", "wrench, MCDPR, 0-200 N, 10 kg")):
            d = cap["wrench"][key]
            L.append(f"| {name} (+ / -) | " + " | ".join(f"{a:.1f} / {b:.1f}" for a, b in zip(d["positive"], d["negative"])) + " |")
        L += ["", "| twist capability | " + " | ".join(cap["twist"]["fixed"]["names"]) + " |", "|---|" + "---|" * 6]
        for key, name in (("fixed", "fixed bases"), ("moving_x_only", "active base x-only (robot file)"),
                          ("moving_rpp", "active base yaw + x + y (thesis 5.29-5.31)")):
            d = cap["twist"][key]
            L.append(f"| {name} | " + " | ".join(f"{v:.3f}" for v in d["value"]) + " |")
        for key in ("fixed", "moving_rpp"):
            d = cap["twist"][key]
            L.append(f"| joints at a limit ({key}) | " + " | ".join(", ".join(b) for b in d["binding"]) + " |")
        L.append("")
    L += ["Wrench capability: largest lam with w0 +- lam e_k in the AWS, w0 the platform's static wrench (other "
          "components held at w0's), '+ / -' for the two directions. Twist capability: largest lam with lam e_k in "
          "the ATS (symmetric).", "",
          "- Wrenches, hardware limits (0-45 N): the fixed- and moving-base bars are equal: no tension within 0-45 N "
          "brings a base near tipping or sliding (as the robot file's header notes), so the base rows do not cut "
          "the AWS. With the TDA study's 0-200 N limits the bases' tipping rows cut the AWS along +fz "
          f"(nominal pose: {fz_drop(s, 'nominal')}), the thesis' observation that the wrench capability is lower "
          "when the bases are mobile; the other axes are limited by cable bounds alone.",
          "- Twists: moving bases never lower the capability. At the nominal, symmetric pose the bars are equal: by "
          "the pi-rotation symmetry of the layout a passive-base cable limits every axis as much as its "
          "active-base mirror, and the passive base cannot move. At the offset pose the active base raises the "
          f"capability by up to {twist_gain(s, 'offset', 'moving_x_only')} (x-only) and "
          f"{twist_gain(s, 'offset', 'moving_rpp')} (yaw + x + y), on the axes whose limiting facet involves "
          "its cables: its 0.2 m/s is small against the 2 m/s cables. The thesis' Fig. 5.3a pose is not given, "
          "so the size of its gain cannot be checked.", "",
          "Figures: `fastkit_capability_nominal.png`, `fastkit_capability_offset.png`.", ""]
    return "\n".join(L)


if __name__ == "__main__":
    raise SystemExit(main())
