"""The thesis' TDA study (3.4): tensions and normalised ZMP along three test trajectories,
with the classical CDPR distribution (cable limits only) and the MCDPR distribution
(cable limits, base tipping and sliding).

Each case is a :class:`TrajectoryCase`: a robot, fixed base poses, the platform pose as a
function of time and the carried payload as a function of time. Statics only: the required
wrench is the weight of platform plus payload (as in the thesis' study).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from planner.atomic import write_text_atomic
from planner.formats import TDA_STUDY
from planner.model.config import Configuration
from planner.model.loader import load_robot
from planner.model.variants import robot_variant
from planner.model.robot import Robot
from planner.statics.snapshot import statics_at
from planner.tensions import tension_distribution
from planner.viz.tda_study import plot_case


@dataclass(frozen=True)
class TrajectoryCase:
    """A test trajectory: ``pose(t)`` (n_pose,) and ``payload(t)`` [kg] over ``duration`` s."""

    key: str
    title: str
    robot: Robot
    bases: np.ndarray
    pose: Callable[[float], np.ndarray]
    duration: float
    payload: Callable[[float], float] = lambda t: 0.0
    events: tuple[float, ...] = ()


@dataclass
class CaseResult:
    """Samples of one case: time (K,), tensions (K, m) and normalised ZMP (K, p, 2) for the
    CDPR and MCDPR distributions (NaN where a distribution is infeasible)."""

    case: TrajectoryCase
    time: np.ndarray
    tensions: dict[str, np.ndarray] = field(default_factory=dict)
    zmp: dict[str, np.ndarray] = field(default_factory=dict)
    feasible: dict[str, np.ndarray] = field(default_factory=dict)

    def summary(self) -> dict:
        r = self.case.robot
        out: dict = {"robot": r.name, "samples": int(len(self.time)), "duration_s": self.case.duration}
        events = np.array(self.case.events)
        for kind in ("cdpr", "mcdpr"):
            T, Z, F = self.tensions[kind], self.zmp[kind], self.feasible[kind]
            inside = np.all((Z >= 0) & (Z <= 1), axis=2)  # (K, p)
            jumps = np.abs(np.diff(T, axis=0))
            # a payload change at an event is a step in the required wrench, not a discontinuity of the TDA
            mid = 0.5 * (self.time[1:] + self.time[:-1])
            dt = self.time[1] - self.time[0]
            smooth = np.ones(len(mid), dtype=bool)
            for e in events:
                smooth &= np.abs(mid - e) > dt
            out[kind] = {
                "feasible_fraction": float(F.mean()),
                "tipped_bases": [b.name for j, b in enumerate(r.bases) if np.any(F & ~inside[:, j])],
                "tipping_time_s": float(dt * np.sum(F & ~np.all(inside, axis=1))),
                "zmp_normalized_min": float(np.nanmin(Z[F])) if F.any() else None,
                "zmp_normalized_max": float(np.nanmax(Z[F])) if F.any() else None,
                "max_tension_jump_N": {c.name: float(np.nanmax(jumps[smooth, i], initial=0.0))
                                       for i, c in enumerate(r.cables)},
                "max_tension_jump_at_events_N": {c.name: float(np.nanmax(jumps[~smooth, i], initial=0.0))
                                                 for i, c in enumerate(r.cables)},
            }
        return out


def run_case(case: TrajectoryCase, samples: int = 1001) -> CaseResult:
    """Evaluate both distributions at ``samples`` instants over the case's duration."""
    robot = case.robot
    time = np.linspace(0.0, case.duration, samples)
    res = CaseResult(case, time)
    for kind, with_bases in (("cdpr", False), ("mcdpr", True)):
        T = np.full((samples, robot.m), np.nan)
        Z = np.full((samples, robot.p, 2), np.nan)
        F = np.zeros(samples, dtype=bool)
        for k, t in enumerate(time):
            cfg = Configuration.of(robot, case.pose(t), case.bases)
            s = statics_at(robot, cfg)
            d = tension_distribution(robot, cfg, case.payload(t), base_conditions=with_bases, statics=s)
            if d.feasible:
                F[k] = True
                T[k] = d.tensions
                Z[k] = s.zmp_normalized(d.tensions)
        res.tensions[kind], res.zmp[kind], res.feasible[kind] = T, Z, F
    return res


def _smoothstep(u: float) -> float:
    """Cubic time scaling with zero end velocities, u in [0, 1]."""
    u = min(max(u, 0.0), 1.0)
    return u * u * (3.0 - 2.0 * u)


def piecewise_path(points: np.ndarray, durations: list[float]) -> Callable[[float], np.ndarray]:
    """Straight segments between ``points`` (k+1, d) with zero velocity at each corner."""
    pts = np.asarray(points, dtype=float)
    ends = np.cumsum(durations)

    def pose(t: float) -> np.ndarray:
        i = int(np.searchsorted(ends, t, side="right"))
        if i >= len(durations):
            return pts[-1].copy()
        t0 = ends[i] - durations[i]
        s = _smoothstep((t - t0) / durations[i])
        return pts[i] + s * (pts[i + 1] - pts[i])

    return pose


def thesis_cases() -> list[TrajectoryCase]:
    """The three test trajectories of thesis 3.4 on the shipped robots.

    Geometry chosen here (the thesis gives the durations, masses and limits, not the exact
    coordinates); chosen, as in the thesis, so that the classical distribution tips a base.
    """
    planar = load_robot("planar_2base_4cable")  # 8 kg platform, 0-280 N
    rect = np.array([[1.2, 0.9], [4.8, 0.9], [4.8, 2.4], [1.2, 2.4], [1.2, 0.9]])
    cases = [TrajectoryCase(
        "planar_rectangle", "Planar point mass, 2 bases, 4 cables: 10 s rectangle", planar,
        np.array([[0.0, 0.0, 0.0], [6.0, 0.0, np.pi]]), piecewise_path(rect, [3.0, 2.0, 3.0, 2.0]), 10.0)]

    fastkit = robot_variant("fastkit", platform_mass=10.0, tension=[0.0, 200.0])
    # bases deployed 4 m apart; the box is picked from a shelf at 1.95 m and carried along it
    fk_bases = np.array([[0.0, 0.0, 0.0], [4.0, 0.0, np.pi]])
    fk_pts = np.array([[1.0, 0.0, 1.0, 0, 0, 0], [1.2, 0.0, 1.95, 0, 0, 0], [2.8, 0.0, 1.95, 0, 0, 0]])
    cases.append(TrajectoryCase(
        "fastkit_pick_place", "FASTKIT: 10 s pick-and-place, 5 kg picked at 5 s", fastkit, fk_bases,
        piecewise_path(fk_pts, [5.0, 5.0]), 10.0, payload=lambda t: 5.0 if t >= 5.0 else 0.0, events=(5.0,)))

    mopick = load_robot("mopick")  # 1 kg platform, 5 kg bases, 0-15 N
    L = 1.5
    mp_bases = np.array([[L, L, 0.0], [-L, L, 0.0], [-L, -L, 0.0], [L, -L, 0.0]])
    centre, radius, z = np.array([0.4, 0.4]), 0.8, 0.4

    def circle(t: float) -> np.ndarray:
        a = 2 * np.pi * t / 10.0
        return np.array([centre[0] + radius * np.cos(a), centre[1] + radius * np.sin(a), z])

    cases.append(TrajectoryCase("mopick_circle", "MoPICK: 10 s circle", mopick, mp_bases, circle, 10.0))
    return cases


def run_study(out_dir: str | Path = "results/tda_study", samples: int = 1001,
              progress: Callable[[str], None] | None = print) -> dict:
    """Run the three cases, write one figure per case and ``summary.json`` / ``summary.md``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    cases = {}
    for case in thesis_cases():
        if progress:
            progress(f"[tda study] {case.title} ({samples} samples x 2 distributions)")
        res = run_case(case, samples)
        plot_case(res, out / f"{case.key}.png")
        cases[case.key] = res.summary()
    summary = {**TDA_STUDY.stamp(), "samples": int(samples), "cases": cases}
    write_text_atomic(out / "summary.json", json.dumps(summary, indent=2))
    write_text_atomic(out / "summary.md", _markdown(summary))
    return summary


def _markdown(summary: dict) -> str:
    lines = ["# TDA study (thesis 3.4)", "",
             "| case | distribution | feasible | bases that tip | time tipped [s] | ZMP range | largest tension jump [N] |",
             "|---|---|---|---|---|---|---|"]
    for key, s in summary["cases"].items():
        for kind in ("cdpr", "mcdpr"):
            k = s[kind]
            jump = max(k["max_tension_jump_N"].values())
            lines.append(f"| {key} | {kind} | {100 * k['feasible_fraction']:.0f}% | {', '.join(k['tipped_bases']) or '-'} | "
                         f"{k['tipping_time_s']:.2f} | [{k['zmp_normalized_min']:.3f}, {k['zmp_normalized_max']:.3f}] | {jump:.3f} |")
    lines += ["", "Largest jump between consecutive samples of any tension, away from payload changes; "
              "jumps at a payload change are listed per cable in summary.json.", ""]
    return "\n".join(lines)


