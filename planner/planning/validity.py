"""State and motion validity for planning: collision-free (FCL), cable lengths within
limits, and capacity margin >= ``margin_min`` for the segment's required wrench set.

Motion validation: an edge between two configurations is checked at interpolated
configurations spaced so that no point of the robot (base bodies, platform, any point of any
cable: all are convex combinations of exit and anchor points) moves more than
``2 * clearance`` between consecutive samples. The obstacles are inflated by the clearance
in every check, so the robot at any intermediate configuration lies within the inflated
obstacles' complement whenever both neighbouring samples pass: a cable cannot jump over an
obstacle corner between samples. With zero clearance the spacing falls back to
``MIN_STEP``. The margin and cable lengths are checked at the same samples.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from planner.collision.world import CollisionWorld
from planner.model.config import Configuration
from planner.scenario.model import Scenario
from planner.statics.geometry import cable_geometry
from planner.wrench.capacity_margin import required_wrench_set
from planner.wrench.fast_margin import evaluator

#: largest point displacement between samples along an edge when the clearance is zero [m]
MIN_STEP = 0.01


@dataclass(frozen=True)
class Verdict:
    """Why a configuration is valid or not: ``reason`` is ``ok``, ``collision``,
    ``cable_length`` or ``margin``; ``detail`` names the pair, cable or binding constraint."""

    valid: bool
    reason: str
    detail: str
    margin: float


class ValidityChecker:
    """Validity of configurations of ``scenario.robot`` carrying ``payload`` [kg].

    ``checker(config)`` answers fast; ``checker.explain(config)`` says why;
    ``checker.motion(c0, c1)`` validates the straight edge between two configurations.
    Counts every full check in ``self.checks``.
    """

    def __init__(self, scenario: Scenario, payload: float = 0.0, margin_min: float | None = None,
                 world: CollisionWorld | None = None):
        self.scenario = scenario
        self.robot = robot = scenario.robot
        self.payload = float(payload)
        self.margin_min = scenario.planning.margin_min if margin_min is None else float(margin_min)
        self.world = world or CollisionWorld(robot, scenario.obstacles, scenario.planning.clearance,
                                             scenario.planning.d_min)
        self.margin_eval = evaluator(robot)
        self.rws_box = np.asarray(scenario.planning.rws_box, dtype=float)
        self._constant_rws = not np.any(robot.platform.com)
        self._rws = required_wrench_set(robot, scenario.start, self.payload, self.rws_box)
        self._lmin = np.array([c.length[0] for c in robot.cables])
        self._lmax = np.array([c.length[1] for c in robot.cables])
        step = 2.0 * scenario.planning.clearance
        self.step = step if step > 0 else MIN_STEP
        ra = robot.arrays
        self._exit_reach = np.array([np.linalg.norm(ra.exit_local[i, :2]) for i in range(robot.m)])
        self._anchor_reach = float(np.max(np.linalg.norm(ra.anchor_local, axis=1), initial=0.0))
        self.checks = 0

    def rws(self, config: Configuration) -> np.ndarray:
        """Required wrench set vertices (q, n) at ``config``."""
        if self._constant_rws:
            return self._rws
        return required_wrench_set(self.robot, config, self.payload, self.rws_box)

    def margin(self, config: Configuration) -> float:
        return float(self.margin_eval(config.platform, config.bases, self.rws(config)))

    def __call__(self, config: Configuration) -> bool:
        self.checks += 1
        if not lengths_within(self.robot.arrays, np.ascontiguousarray(config.platform),
                              np.ascontiguousarray(config.bases), self._lmin, self._lmax):
            return False
        if self.margin(config) < self.margin_min:
            return False
        return self.world.check(config) is None

    def explain(self, config: Configuration) -> Verdict:
        _, _, L, _ = cable_geometry(self.robot.arrays, np.ascontiguousarray(config.platform),
                                    np.ascontiguousarray(config.bases))
        mu = self.margin(config)
        for i, c in enumerate(self.robot.cables):
            if not (c.length[0] <= L[i] <= c.length[1]):
                return Verdict(False, "cable_length", f"cable {c.name} length {L[i]:.3f} m outside "
                               f"[{c.length[0]:g}, {c.length[1]:g}]", mu)
        if mu < self.margin_min:
            from planner.wrench.capacity_margin import capacity_margin

            binding = ", ".join(capacity_margin(self.robot, config, self.rws(config)).binding)
            return Verdict(False, "margin", f"capacity margin {mu:.4g} < {self.margin_min:g} (binding {binding})", mu)
        contact = self.world.check(config)
        if contact is not None:
            return Verdict(False, "collision", str(contact), mu)
        return Verdict(True, "ok", "", mu)

    def samples(self, c0: Configuration, c1: Configuration) -> int:
        """Number of intervals for the edge c0 -> c1 (see the module docstring)."""
        d_base = np.linalg.norm(c1.bases[:, :2] - c0.bases[:, :2], axis=1)
        d_yaw = np.abs(_wrap(c1.bases[:, 2] - c0.bases[:, 2]))
        reach = np.zeros(self.robot.p)
        for i, j in enumerate(self.robot.arrays.cable_base):
            reach[j] = max(reach[j], self._exit_reach[i])
        for j, b in enumerate(self.robot.bases):
            body = b.radius if b.radius is not None else float(np.max(np.linalg.norm(b.footprint, axis=1)))
            reach[j] = max(reach[j], body)
        base_move = float(np.max(d_base + d_yaw * reach, initial=0.0))
        dp = np.asarray(c1.platform) - np.asarray(c0.platform)
        coords = self.robot.platform.model.pose_coords
        lin = [k for k, n in enumerate(coords) if n in ("x", "y", "z")]
        ang = [k for k, n in enumerate(coords) if n not in ("x", "y", "z")]
        reach_p = max(self._anchor_reach, self.robot.platform.radius or 0.0,
                      0.5 * float(np.linalg.norm(self.robot.platform.size)) if self.robot.platform.size is not None else 0.0)
        plat_move = float(np.linalg.norm(dp[lin]) + (np.sum(np.abs(dp[ang])) * reach_p if ang else 0.0))
        return max(1, int(np.ceil(max(base_move, plat_move) / self.step)))

    def motion(self, c0: Configuration, c1: Configuration) -> bool:
        """Whether the straight edge c0 -> c1 (yaw interpolated the short way) is valid."""
        k = self.samples(c0, c1)
        s = np.linspace(0.0, 1.0, k + 1)[1:]
        poses, bases = interpolate(c0, c1, s)
        margins = self.margin_eval.batch(poses, bases, self._rws) if self._constant_rws else None
        for q in range(len(s)):
            cfg = Configuration(poses[q], bases[q])
            self.checks += 1
            if not lengths_within(self.robot.arrays, poses[q], bases[q], self._lmin, self._lmax):
                return False
            mu = margins[q] if margins is not None else self.margin(cfg)
            if mu < self.margin_min:
                return False
            if self.world.check(cfg) is not None:
                return False
        return True


@njit(cache=True)
def lengths_within(ra, pose: np.ndarray, bases: np.ndarray, lmin: np.ndarray, lmax: np.ndarray) -> bool:
    """Whether every cable length at the configuration lies in [lmin, lmax]."""
    _, _, L, _ = cable_geometry(ra, pose, bases)
    for i in range(L.shape[0]):
        if L[i] < lmin[i] or L[i] > lmax[i]:
            return False
    return True


def _wrap(a):
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


def interpolate(c0: Configuration, c1: Configuration, s: np.ndarray):
    """Poses (k, n_pose) and bases (k, p, 3) at fractions ``s`` (k,) of the edge c0 -> c1;
    angles go the short way."""
    s = np.asarray(s, dtype=float)[:, None]
    dp = np.asarray(c1.platform) - np.asarray(c0.platform)
    poses = np.ascontiguousarray(c0.platform + s * dp)
    db = np.asarray(c1.bases) - np.asarray(c0.bases)
    db[:, 2] = _wrap(db[:, 2])
    bases = np.ascontiguousarray(c0.bases[None] + s[:, :, None] * db[None])
    return poses, bases
