"""Goal region of a segment: the platform at the way-point, the bases anywhere valid.

Base layouts are searched before planning (deterministically, from a numpy generator
seeded by the planning seed), in this order: the way-point's pinned layout if it has one
(and then only that); the start layout translated with the platform; Gaussian perturbations
of it with growing spread; layouts sampled around the platform within cable reach (each
base at its start bearing from the platform plus noise, at a radius in the reachable
annulus). A sampled base position off the floor is put back on it (clipped to the floor
bounds less the base's body radius), so that way-points near a wall keep their candidates.
Up to ``pool_size`` valid layouts are kept, and ``sampleGoal`` cycles through
them. When none is found within ``attempts`` the way-point is reported as having no valid
base layout, with the most common reason the samples failed.

A way-point where the payload changes (a pick or a place) needs a layout that holds both
the payload carried into it and the one carried out of it, at the same pose: every layout
is checked with each (``after``, a second checker); when only the heavier load fails, the
report says so, with the largest margin any tried layout reached with it.
"""

from __future__ import annotations

import time
from collections import Counter

import numpy as np
from ompl import base as ob

from planner.model.config import Configuration
from planner.planning.problem import PlanningProblem
from planner.planning.state_space import FIXED, RAIL, SE2, XY, StateSpaceMap
from planner.planning.validity import ValidityChecker


class NoValidLayout(Exception):
    """A way-point with no valid base layout (or a platform pose outside the planning
    bounds); the message says which and why."""


def _wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


def goal_vectors(problem: PlanningProblem, smap: StateSpaceMap, checker: ValidityChecker, rng: np.random.Generator,
                 pool_size: int = 12, attempts: int = 3000, max_time: float = 5.0,
                 after: ValidityChecker | None = None) -> list[np.ndarray]:
    """Valid state vectors with the platform at the way-point (see the module docstring);
    ``after`` checks the payload carried out of the way-point where it differs."""
    robot = problem.scenario.robot
    wp = problem.goal
    label = problem.waypoint_label
    target = np.asarray(wp.platform, dtype=float)
    if target.shape != (smap.n_pose,):
        raise NoValidLayout(f"{label}: platform pose has {target.size} numbers, the robot's model needs {smap.n_pose}")
    if not smap.platform_in_bounds(target):
        raise NoValidLayout(f"{label} is unreachable: platform {target.tolist()} lies outside the planning bounds "
                            f"(floor x-y, z in [0, highest cable exit]) {smap.platform_low.tolist()} .. {smap.platform_high.tolist()}")
    if wp.bases is not None:
        try:
            cfg = Configuration.of(robot, target, wp.bases, source=label)
            v = smap.config_to_vector(cfg)
        except Exception as exc:  # noqa: BLE001 - reported as the reason
            raise NoValidLayout(f"{label}: pinned base layout cannot be used: {exc}") from None
        for chk in (checker,) if after is None else (checker, after):
            verdict = chk.explain(smap.vector_to_config(v))
            if not verdict.valid:
                raise NoValidLayout(f"{label} has no valid base layout: the pinned layout is invalid "
                                    f"{_with_load(chk, checker, after)}({verdict.reason}: {verdict.detail}); "
                                    "try another pinned layout or none (the planner then searches one)")
        return [v]

    coords = robot.platform.model.pose_coords
    start_plat = np.asarray(problem.start.platform, dtype=float)
    start_b = np.array(problem.start.bases, dtype=float)
    ix = coords.index("x") if "x" in coords else None
    iy = coords.index("y") if "y" in coords else None
    shift = np.zeros(2)
    if ix is not None:
        shift[0] = target[ix] - start_plat[ix]
    if iy is not None:
        shift[1] = target[iy] - start_plat[iy]
    tx = target[ix] if ix is not None else 0.0
    ty = target[iy] if iy is not None else 0.0
    tz = target[coords.index("z")] if "z" in coords else 0.0
    translated = start_b.copy()
    for blk in smap.blocks:
        j = blk.index
        if blk.kind in (SE2, XY):
            translated[j, :2] += shift
        elif blk.kind == RAIL:
            s = float(np.dot(start_b[j, :2] - blk.origin, blk.direction) + np.dot(shift, blk.direction))
            translated[j, :2] = blk.origin + s * blk.direction
    reach = {}
    for blk in smap.blocks:
        r = np.inf
        for c in robot.cables:
            if c.base == blk.index:
                dz = abs(float(c.exit[2]) - tz)
                r = min(r, np.sqrt(max(float(c.length[1]) ** 2 - dz ** 2, 0.0)))
        reach[blk.index] = min(r if np.isfinite(r) else 3.0, 3.0)
    px = start_plat[ix] if ix is not None else 0.0
    py = start_plat[iy] if iy is not None else 0.0
    bearings = {blk.index: np.arctan2(start_b[blk.index, 1] - py, start_b[blk.index, 0] - px) for blk in smap.blocks}

    floor_lo, floor_hi = np.asarray(smap.floor[0], dtype=float), np.asarray(smap.floor[1], dtype=float)
    body = [min(b.radius if b.radius is not None else float(np.max(np.linalg.norm(b.footprint, axis=1))),
                0.5 * float(np.min(floor_hi - floor_lo))) for b in robot.bases]

    def candidate(k: int) -> np.ndarray:
        b = translated.copy()
        if k > 0:
            phase = k / attempts
            for blk in smap.blocks:
                j = blk.index
                if phase < 0.5:  # Gaussian around the translated start layout, spread 0.05 .. 1 m
                    sigma = 0.05 + 1.9 * phase
                    if blk.kind in (SE2, XY):
                        b[j, :2] += rng.normal(0.0, sigma, 2)
                        if blk.kind == SE2:
                            b[j, 2] = _wrap(b[j, 2] + rng.normal(0.0, 2 * sigma))
                    elif blk.kind == RAIL:
                        b[j, :2] += rng.normal(0.0, sigma) * blk.direction
                else:  # around the platform within reach
                    if blk.kind in (SE2, XY):
                        th = bearings[j] + rng.normal(0.0, 0.6)
                        r = rng.uniform(0.3, max(reach[j], 0.31))
                        b[j, 0], b[j, 1] = tx + r * np.cos(th), ty + r * np.sin(th)
                        if blk.kind == SE2:
                            b[j, 2] = rng.uniform(-np.pi, np.pi)
                    elif blk.kind == RAIL:
                        b[j, :2] = blk.origin + rng.uniform(blk.low[0], blk.high[0]) * blk.direction
            for blk in smap.blocks:  # a base pushed off the floor is put back on its edge
                if blk.kind in (SE2, XY):
                    b[blk.index, :2] = np.clip(b[blk.index, :2], floor_lo + body[blk.index], floor_hi - body[blk.index])
        return smap.config_to_vector(Configuration(target, b), check=False)

    pool: list[np.ndarray] = []
    reasons: Counter = Counter()
    examples: dict[str, str] = {}
    t0 = time.perf_counter()
    tried = 0
    held_before = 0  # layouts valid with the load carried in, but not with the one carried out
    best_after = -np.inf  # the largest margin such a layout reached with the load carried out
    has_moving = any(blk.kind != FIXED for blk in smap.blocks)
    n_attempts = attempts if has_moving else 1
    for k in range(n_attempts):
        v = candidate(k)
        tried += 1
        if not smap.in_bounds(v):
            reasons["outside the floor"] += 1
            continue
        cfg = smap.vector_to_config(v)
        failing = None
        if not checker(cfg):
            failing = checker
        elif after is not None and not after(cfg):
            failing = after
            held_before += 1
            best_after = max(best_after, after.margin(cfg))
        if failing is None:
            if all(np.max(np.abs(v - w)) > 0.02 for w in pool):
                pool.append(v)
            if len(pool) >= pool_size:
                break
        elif sum(reasons.values()) < 300:
            verdict = failing.explain(cfg)
            key = f"{verdict.reason}{_with_load(failing, checker, after, short=True)}"
            reasons[key] += 1
            examples.setdefault(key, verdict.detail)
        if time.perf_counter() - t0 > max_time and k > 100:
            break
    if not pool:
        if after is not None and held_before and best_after < after.margin_min:
            raise NoValidLayout(
                f"no base layout holds {after.payload:g} kg at {label} (platform {target.tolist()}, after its "
                f"{problem.goal.action or 'payload change'}): {held_before} of {tried} layouts tried hold the "
                f"{checker.payload:g} kg carried in, but with {after.payload:g} kg their largest margin is "
                f"{best_after:.3g} N (margin_min {after.margin_min:g} N); try a lighter payload, a lower "
                "margin_min or another way-point")
        common = ", ".join(f"{r} ({n})" for r, n in reasons.most_common(3))
        ex = "; ".join(f"{r}: {d}" for r, d in examples.items() if d)[:300]
        raise NoValidLayout(f"{label} has no valid base layout (platform {target.tolist()}): {tried} layouts tried; "
                            f"failures among the first checked: {common}" + (f" (e.g. {ex})" if ex else "")
                            + f"; try a lower margin_min, moving the way-point, or pinning a layout ({label}: bases)")
    return pool


def _with_load(chk: ValidityChecker, before: ValidityChecker, after: ValidityChecker | None, short=False) -> str:
    """'' for the load carried in; a note naming the load carried out for ``after``."""
    if after is None or chk is before:
        return ""
    return f" with {after.payload:g} kg" if short else f"with the {after.payload:g} kg carried out "


class WaypointGoal(ob.GoalSampleableRegion):
    """Goal region: platform at the way-point; ``sampleGoal`` cycles through a pool of
    valid layouts; ``distanceGoal`` is the platform's distance to the way-point."""

    def __init__(self, si, smap: StateSpaceMap, target, pool: list[np.ndarray], threshold: float = 1e-6,
                 after: ValidityChecker | None = None):
        super().__init__(si)
        self.smap = smap
        self.target = np.asarray(target, dtype=float)
        self.pool = pool
        self.after = after  # a state at the target must also hold the load carried out
        self._next = 0
        self.setThreshold(threshold)

    def sampleGoal(self, state) -> None:
        self.smap.set_vector(state, self.pool[self._next % len(self.pool)])
        self._next += 1

    def maxSampleCount(self) -> int:
        return len(self.pool)

    def couldSample(self) -> bool:
        return True

    def distanceGoal(self, state) -> float:
        v = self.smap.vector(state)
        d = float(np.linalg.norm(v[: self.smap.n_pose] - self.target))
        if d <= self.getThreshold() and self.after is not None \
                and not self.after(self.smap.vector_to_config(v)):
            return 1.0  # at the pose, but its layout cannot hold the load carried out: not a goal
        return d
