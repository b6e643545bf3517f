"""Independent check of a transcription's states (no CasADi, none of the NLP's rows).

From the states alone (platform positions, base poses, the step time dt) it recomputes
with numpy and shapely: the start and the way-point equalities, the floor and height
bounds, cable lengths and length rates, platform and base speeds, base-base distances,
and the clearance of every robot part (base bodies, the platform sphere, every cable)
from every obstacle inflated as by the collision checker, and of the platform and cables
from the other bases' bodies - exact distances of the real 3-D shapes, not the NLP's
separating planes or pruning. The capacity margin comes from the project's fast
evaluator (:mod:`planner.wrench.fast_margin`), and every state also goes through the
project's :class:`~planner.planning.validity.ValidityChecker` (FCL collision, cable
lengths, margin) with its segment's payload(s), and every edge between consecutive
states (the straight motion the NLP's swept rows cover) through
:meth:`~planner.planning.validity.ValidityChecker.motion` with the payload of the
segment the edge belongs to. So a path that passes holds at its steps and between them.

A violation is reported when a limit is exceeded by more than ``tol`` (metres, m/s,
newtons).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from shapely.geometry import Point, Polygon

from planner.collision.segment_shapes import (box_frame, clip_below, point_box_distance, point_cylinder_distance,
                                              segment_box_distance, segment_point_distance_2d)
from planner.model.config import Configuration
from planner.planning.path_check import PathChecker
from planner.planning.transcription.settings import Settings
from planner.planning.transcription.tables import step_payloads
from planner.planning.validity import ValidityChecker
from planner.scenario.model import Box, Scenario
from planner.wrench.fast_margin import evaluator


@dataclass
class CheckReport:
    """``violations``: (step (1-based), what, by how much) for every limit exceeded by
    more than ``tol`` (NaN: a verdict of the validity checker; an edge's is reported at
    its end step); ``margins`` (N,) exact capacity margins; ``worst`` the largest excess
    per kind of check (negative: every value inside with that slack); ``edges_checked``
    and ``edges_invalid`` count the edges passed to ``ValidityChecker.motion``;
    ``edge_reasons`` maps each invalid edge (0-based: from state e to e + 1) to the
    checker's reason at its first invalid sample (``margin``, ``collision``, ...) and
    ``edge_margins`` each edge whose reason is ``margin`` to the least capacity margin [N]
    over the checker's samples of it."""

    violations: list[tuple[int, str, float]] = field(default_factory=list)
    margins: np.ndarray | None = None
    worst: dict[str, float] = field(default_factory=dict)
    tol: float = 0.0
    edges_checked: int = 0
    edges_invalid: int = 0
    edge_reasons: dict[int, str] = field(default_factory=dict)
    edge_margins: dict[int, float] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return not self.violations

    @property
    def only_edge_margins(self) -> bool:
        """Whether the states hold and every violation is an edge whose margin dips below
        margin_min between its steps (what raising the steps' margin floors can repair)."""
        return (bool(self.violations) and len(self.violations) == len(self.edge_reasons)
                and all(r == "margin" for r in self.edge_reasons.values())
                and all(np.isfinite(m) for m in self.edge_margins.values()))

    def summary(self, limit: int = 5) -> str:
        if self.ok:
            return "all constraints hold"
        head = "; ".join(f"step {e}: {what}" + (f" (by {by:.3g})" if by == by else "") for e, what, by in self.violations[:limit])
        more = len(self.violations) - limit
        return head + (f"; ... and {more} more" if more > 0 else "")


def _geometry(robot, P: np.ndarray, B: np.ndarray):
    """Exits a (N, m, 3), anchors b (N, m, 3), lengths (N, m) from positions P (N, 3) and
    base poses B (N, p, 3), computed here from the robot's exit and anchor points."""
    N = len(P)
    a = np.empty((N, robot.m, 3))
    b = np.empty((N, robot.m, 3))
    for i, c in enumerate(robot.cables):
        pose = B[:, c.base]
        cy, sy = np.cos(pose[:, 2]), np.sin(pose[:, 2])
        ex = np.asarray(c.exit, dtype=float)
        a[:, i, 0] = pose[:, 0] + cy * ex[0] - sy * ex[1]
        a[:, i, 1] = pose[:, 1] + sy * ex[0] + cy * ex[1]
        a[:, i, 2] = ex[2]
        b[:, i] = P + np.asarray(c.anchor, dtype=float)
    return a, b, np.linalg.norm(a - b, axis=2)


def check_states(scenario: Scenario, settings: Settings, platform: np.ndarray, bases: np.ndarray,
                 rws: np.ndarray, tol: float, epigraph_mu: np.ndarray | None = None) -> CheckReport:
    """Check the states ``platform`` (N, 3), ``bases`` (N, p, 3) against every constraint
    of the transcription. ``rws`` (N, q, 3) required wrench vertices per step;
    ``epigraph_mu`` (N - 1,) the NLP's mu of steps 2..N (checked to be at most the exact
    margin and, with k3 > 0, equal to it)."""
    robot = scenario.robot
    P = np.asarray(platform, dtype=float)
    B = np.asarray(bases, dtype=float)
    N = len(P)
    rep = CheckReport(tol=tol)
    worst: dict[str, float] = {}

    def limit(e: int, what: str, kind: str, excess: float) -> None:
        worst[kind] = max(worst.get(kind, -np.inf), excess)
        if excess > tol:
            rep.violations.append((e + 1, what, float(excess)))

    if N != settings.steps:
        rep.violations.append((0, f"{N} states, expected {settings.steps}", float(abs(N - settings.steps))))
        return rep
    dt = settings.dt
    # start and way-points
    limit(0, "start platform", "waypoint", float(np.abs(P[0] - scenario.start.platform).max()))
    limit(0, "start bases", "waypoint", float(np.abs(B[0] - scenario.start.bases).max()))
    for k, wp in enumerate(scenario.waypoints):
        e = settings.waypoint_steps[k] - 1
        limit(e, f"way-point {k + 1} platform", "waypoint", float(np.abs(P[e] - wp.platform).max()))
        if wp.bases is not None:
            limit(e, f"way-point {k + 1} bases", "waypoint", float(np.abs(B[e, :, :2] - wp.bases[:, :2]).max()))
    limit(0, "base yaw held", "waypoint", float(np.abs(B[:, :, 2] - scenario.start.bases[:, 2]).max()))
    # bounds
    (x0, y0), (x1, y1) = scenario.floor
    for e in range(N):
        for j, bs in enumerate(robot.bases):
            ex = max(x0 - B[e, j, 0], B[e, j, 0] - x1, y0 - B[e, j, 1], B[e, j, 1] - y1)
            limit(e, f"base {bs.name} off the floor", "floor", ex)
        ex = max(x0 - P[e, 0], P[e, 0] - x1, y0 - P[e, 1], P[e, 1] - y1)
        limit(e, "platform off the floor bounds", "floor", ex)
        zl, zh = settings.platform_z
        limit(e, "platform height", "height", max(zl - P[e, 2], P[e, 2] - zh))
    # cables
    a, b, L = _geometry(robot, P, B)
    for i, c in enumerate(robot.cables):
        for e in range(N):
            limit(e, f"cable {c.name} length {L[e, i]:.4f}", "cable_length", max(c.length[0] - L[e, i], L[e, i] - c.length[1]))
        rate = np.abs(np.diff(L[:, i])) / dt
        for e in range(1, N):
            limit(e, f"cable {c.name} speed {rate[e - 1]:.4f}", "cable_speed", rate[e - 1] - settings.cable_speed[i])
    # speeds
    vp = np.linalg.norm(np.diff(P, axis=0), axis=1) / dt
    for e in range(1, N):
        limit(e, f"platform speed {vp[e - 1]:.4f}", "speed", vp[e - 1] - settings.platform_speed)
    for j, bs in enumerate(robot.bases):
        vb = np.linalg.norm(np.diff(B[:, j, :2], axis=0), axis=1) / dt
        for e in range(1, N):
            limit(e, f"base {bs.name} speed {vb[e - 1]:.4f}", "speed", vb[e - 1] - settings.base_speed[j])
    # base-base distances
    d_min = scenario.planning.d_min
    for j in range(robot.p):
        for h in range(j + 1, robot.p):
            need = max(d_min, robot.bases[j].radius + robot.bases[h].radius)
            dist = np.linalg.norm(B[:, j, :2] - B[:, h, :2], axis=1)
            for e in range(N):
                limit(e, f"bases {robot.bases[j].name}-{robot.bases[h].name} {dist[e]:.4f} m apart", "base_distance",
                      need - dist[e])
    # clearances
    c = scenario.planning.clearance
    pl = robot.platform
    rp = float(pl.radius) if pl.size is None else 0.5 * float(np.linalg.norm(pl.size))
    for o in scenario.obstacles:
        if isinstance(o, Box):
            ctr, R, half = box_frame(o.center, o.size, o.yaw, c)
            corners = ctr + (np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]]) * half) @ R.T
            foot = Polygon(corners[:, :2])
            zb = ctr[2] - half[2]
        else:
            ctr = np.asarray(o.center, dtype=float)
            rad, top = float(o.radius) + c, float(o.height) + c
        if isinstance(o, Box):
            seg_d = segment_box_distance(b.reshape(-1, 3), a.reshape(-1, 3), o.center, o.size, o.yaw, c).reshape(N, robot.m)
        for e in range(N):
            for j, bs in enumerate(robot.bases):
                if isinstance(o, Box):
                    if zb >= bs.height:
                        continue
                    dist = foot.distance(Point(B[e, j, :2]))
                    need = bs.radius
                else:
                    dist = float(np.linalg.norm(B[e, j, :2] - ctr))
                    need = rad + bs.radius
                limit(e, f"base {bs.name} / obstacle {o.name}", "clearance", need - dist)
            if isinstance(o, Box):
                dist = point_box_distance(P[e], o.center, o.size, o.yaw, c)
            else:
                dist = point_cylinder_distance(P[e], ctr, rad, top)
            limit(e, f"platform / obstacle {o.name}", "clearance", rp - dist)
            for i, cb in enumerate(robot.cables):
                rc = 0.5 * cb.diameter
                if isinstance(o, Box):
                    dist = seg_d[e, i]
                else:
                    part = clip_below(b[e, i], a[e, i], top + rc)
                    if part is None:
                        continue
                    dist = segment_point_distance_2d(part[0][:2], part[1][:2], ctr) - rad
                limit(e, f"cable {cb.name} / obstacle {o.name}", "clearance", rc - dist)
    for e in range(N):
        for j, bs in enumerate(robot.bases):
            dist = point_cylinder_distance(P[e], B[e, j, :2], bs.radius, bs.height)
            limit(e, f"platform / base {bs.name}", "clearance", rp - dist)
            for i, cb in enumerate(robot.cables):
                if cb.base == j:
                    continue
                rc = 0.5 * cb.diameter
                part = clip_below(b[e, i], a[e, i], bs.height + rc)
                if part is None:
                    continue
                dist = segment_point_distance_2d(part[0][:2], part[1][:2], B[e, j, :2]) - bs.radius
                limit(e, f"cable {cb.name} / base {bs.name}", "clearance", rc - dist)
    # capacity margin: the project's fast evaluator
    mu = evaluator(robot).batch(P, B, rws)
    rep.margins = mu
    for e in range(N):
        limit(e, f"capacity margin {mu[e]:.5f} < {settings.margin_min:g}", "margin", settings.margin_min - mu[e])
    if epigraph_mu is not None:
        epi = np.asarray(epigraph_mu, dtype=float)
        for e in range(1, N):
            scale = max(1.0, abs(mu[e]))
            limit(e, f"epigraph mu {epi[e - 1]:.6f} above the exact {mu[e]:.6f}", "epigraph",
                  (epi[e - 1] - mu[e]) / scale)
            if settings.k3 > 0:
                limit(e, f"epigraph mu {epi[e - 1]:.6f} below the exact {mu[e]:.6f}", "epigraph",
                      (mu[e] - epi[e - 1]) / scale)
    # the project's validity checker (FCL collision, lengths, margin), per payload
    seg = settings.segment_of_step()
    payloads = scenario.payloads()
    needed = step_payloads(scenario, seg, settings.waypoint_steps)
    checkers = PathChecker(scenario, settings.margin_min)
    for e in range(N):
        for pay in needed[e]:
            v = checkers.checker(pay).explain(Configuration(P[e], B[e]))
            if not v.valid:
                rep.violations.append((e + 1, f"validity checker: {v.reason} {v.detail}", float("nan")))
    # ... and every edge: the straight motion from step e to e + 1 (1-based) carries the
    # payload of the segment it belongs to (that of its end state)
    bad = 0
    for e in range(N - 1):
        ch = checkers.checker(payloads[seg[e + 1]])
        c0, c1 = Configuration(P[e], B[e]), Configuration(P[e + 1], B[e + 1])
        if not ch.motion(c0, c1):
            bad += 1
            reason, text = edge_failure(ch, c0, c1)
            rep.edge_reasons[e] = reason
            if reason == "margin":
                rep.edge_margins[e] = edge_least_margin(ch, c0, c1)
            rep.violations.append((e + 2, f"edge from step {e + 1}: validity checker motion: {text}", float("nan")))
    rep.edges_checked = N - 1
    rep.edges_invalid = bad
    rep.worst = worst
    return rep


def edge_failure(checker: ValidityChecker, c0: Configuration, c1: Configuration) -> tuple[str, str]:
    """Why ``checker.motion(c0, c1)`` fails, as (reason, text): see
    :meth:`ValidityChecker.explain_motion`."""
    return checker.explain_motion(c0, c1)


def edge_least_margin(checker: ValidityChecker, c0: Configuration, c1: Configuration) -> float:
    """The least capacity margin [N] (the checker's payload) over the configurations
    ``checker.motion`` may check on the edge c0 -> c1 (its fine samples)."""
    return float(min(checker.margin(cfg) for _, _, cfg in checker.motion_samples(c0, c1)))

