"""Checks of many configurations at once, with the project's own kernels: cable lengths
(:func:`planner.statics.geometry.cable_geometry`), capacity margin (the fast evaluator,
:mod:`planner.wrench.fast_margin`) and collisions (:class:`planner.collision.world.CollisionWorld`).

Collisions are checked against the *real* obstacles (no clearance inflation) and the base
distance ``d_min``: the planner inflates obstacles by ``clearance`` so that checks at samples
``2 clearance`` apart guarantee a collision-free continuous motion; a trajectory sampled
finely is checked against the geometry itself.
"""

from __future__ import annotations

import numpy as np

from planner.collision.world import CollisionWorld
from planner.model.config import Configuration
from planner.scenario.model import Scenario
from planner.statics.geometry import cable_geometry
from planner.wrench.capacity_margin import required_wrench_sets
from planner.wrench.fast_margin import evaluator


class ConfigChecks:
    """Batched checks of configurations of ``scenario.robot``: poses P (K, n_pose), bases
    B (K, p, 3)."""

    def __init__(self, scenario: Scenario):
        self.scenario = scenario
        self.robot = robot = scenario.robot
        self.world = CollisionWorld(robot, scenario.obstacles, 0.0, scenario.planning.d_min)
        self.ev = evaluator(robot)
        self.margin_min = float(scenario.planning.margin_min)
        self.rws_box = np.asarray(scenario.planning.rws_box, dtype=float)
        self.lmin = np.array([c.length[0] for c in robot.cables])
        self.lmax = np.array([c.length[1] for c in robot.cables])

    def lengths(self, P: np.ndarray, B: np.ndarray) -> np.ndarray:
        """Cable lengths (K, m) [m] from the project's geometry kernel."""
        ra = self.robot.arrays
        out = np.empty((len(P), self.robot.m))
        P = np.ascontiguousarray(P, dtype=float)
        B = np.ascontiguousarray(B, dtype=float)
        for k in range(len(P)):
            out[k] = cable_geometry(ra, P[k], B[k])[2]
        return out

    def rws(self, P: np.ndarray, B: np.ndarray, payload: np.ndarray) -> np.ndarray:
        """Required wrench set vertices (K, q, n): the static weight of platform and payload
        with the scenario's ``rws_box``."""
        return required_wrench_sets(self.robot, P, B, payload, self.rws_box)

    def margins(self, P: np.ndarray, B: np.ndarray, payload) -> np.ndarray:
        """Capacity margins (K,) of the scenario's required wrench set."""
        if len(P) == 0:
            return np.zeros(0)
        return self.ev.batch(np.ascontiguousarray(P, dtype=float), np.ascontiguousarray(B, dtype=float),
                             self.rws(P, B, payload))

    def collisions(self, P: np.ndarray, B: np.ndarray, first_only: bool = False) -> list[tuple[int, str]]:
        """(index, contact description) of every configuration in contact."""
        out = []
        for k in range(len(P)):
            c = self.world.check(Configuration(np.asarray(P[k], dtype=float), np.asarray(B[k], dtype=float)))
            if c is not None:
                out.append((k, str(c)))
                if first_only:
                    break
        return out

    def first_failure(self, P: np.ndarray, B: np.ndarray, payload) -> tuple[int, str] | None:
        """(index, reason) of the first configuration failing lengths, margin or collision."""
        L = self.lengths(P, B)
        bad = np.where(np.any((L < self.lmin - 1e-9) | (L > self.lmax + 1e-9), axis=1))[0]
        first = (int(bad[0]), "cable_length") if len(bad) else None
        mu = self.margins(P, B, payload)
        bad = np.where(mu < self.margin_min)[0]
        if len(bad) and (first is None or bad[0] < first[0]):
            first = (int(bad[0]), f"margin {mu[bad[0]]:.4g} < {self.margin_min:g}")
        stop = len(P) if first is None else first[0]
        col = self.collisions(P[:stop], B[:stop], first_only=True)
        if col:
            first = (col[0][0], f"collision {col[0][1]}")
        return first
