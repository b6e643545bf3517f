"""Constant tables of the transcription, computed once per robot and base yaws.

* Tension rows. With each base's yaw held, every base row of the tension system
  ``G t <= h`` (tipping, sliding, lift-off; :mod:`planner.statics.base_stability`) is
  linear in the unit vector u_i of the base's single cable: ``G_r = c_r . u_i`` with a
  constant ``c_r`` (3,) (the tipping row ``u_C . ((c_k - a_i) x u_i)`` has ``c_k - a_i``
  fixed by the yaw; the friction faces and the lift-off row are constant directions) and a
  constant ``h_r``. So ``T_i(x) = {t : t_min <= t <= t_max, (c_r . u_i(x)) t <= h_r}``,
  an interval. The tables are read off the project's own row code by evaluating it at
  u = e_x, e_y, e_z.
* Facet pairs. For a point3 zonotope every AWS facet is parallel to two cable columns:
  one normal pair ``+-(u_i x u_k) / |u_i x u_k|`` per cable pair (thesis 4.1.2).
* Required wrench sets per step (the segment's payload; a way-point step also holds the
  payload carried out of it when the way-point changes it, the last way-point included).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from planner.model.config import Configuration
from planner.model.robot import Robot
from planner.scenario.model import Scenario
from planner.statics.base_stability import tension_constraints
from planner.statics.geometry import cable_geometry
from planner.wrench.capacity_margin import required_wrench_set


@dataclass(frozen=True)
class TensionRows:
    """Per cable i: ``C[i]`` (R_i, 3) and ``h[i]`` (R_i,) of the base rows
    ``(C[i] @ u_i) t_i <= h[i]``, their names, and whether the interval's lower end is the
    constant ``t_min`` (every h >= 0 and t_min = 0: zero tension always satisfies the
    rows, and rows with ``c . u < 0`` only bound t from below by a non-positive number)."""

    C: tuple[np.ndarray, ...]
    h: tuple[np.ndarray, ...]
    labels: tuple[tuple[str, ...], ...]
    lo_fixed: tuple[bool, ...]
    t_min: np.ndarray
    t_max: np.ndarray


def tension_rows(robot: Robot, bases: np.ndarray) -> TensionRows:
    """The tables for base poses ``bases`` (p, 3) (only the yaws matter)."""
    ra = robot.arrays
    bases = np.ascontiguousarray(bases, dtype=float)
    pose = np.zeros(len(robot.platform.model.pose_coords))
    a, _, _, _ = cable_geometry(ra, pose, bases)
    G = []
    h = None
    for axis in range(3):
        U = np.zeros((robot.m, 3))
        U[:, axis] = 1.0
        g, h = tension_constraints(ra, bases, a, U, True)
        G.append(g)
    G = np.stack(G, axis=-1)  # (R, m, 3)
    labels = robot.constraint_labels
    rbase = robot.constraint_base
    Cs, hs, names, fixed = [], [], [], []
    for i in range(robot.m):
        j = int(ra.cable_base[i])
        rows = np.where(rbase == j)[0]
        Cs.append(np.ascontiguousarray(G[rows, i, :]))
        hs.append(np.asarray(h[rows], dtype=float))
        names.append(tuple(labels[r] for r in rows))
        fixed.append(bool(ra.t_min[i] == 0.0 and np.all(h[rows] >= 0.0)))
    return TensionRows(tuple(Cs), tuple(hs), tuple(names), tuple(fixed), ra.t_min.copy(), ra.t_max.copy())


def tension_intervals(rows: TensionRows, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi) (m,) of the tension intervals for unit cable vectors ``u`` (m, 3); lo > hi
    where an interval is empty."""
    m = len(rows.C)
    lo = rows.t_min.astype(float).copy()
    hi = rows.t_max.astype(float).copy()
    for i in range(m):
        g = rows.C[i] @ u[i]
        pos, neg = g > 0, g < 0
        if pos.any():
            hi[i] = min(hi[i], float(np.min(rows.h[i][pos] / g[pos])))
        if neg.any():
            lo[i] = max(lo[i], float(np.max(rows.h[i][neg] / g[neg])))
        zero = ~(pos | neg)
        if np.any(rows.h[i][zero] < 0):
            lo[i], hi[i] = 1.0, 0.0
    return lo, hi


def facet_pairs(m: int) -> tuple[tuple[int, int], ...]:
    """Cable pairs (i, k), i < k, each giving the facet normals +-(u_i x u_k)/|u_i x u_k|."""
    return tuple(itertools.combinations(range(m), 2))


def step_payloads(scenario: Scenario, segment_of_step: np.ndarray, waypoint_steps: tuple[int, ...]) -> list[tuple[float, ...]]:
    """Per step (N,), the payloads [kg] its state must hold: its segment's, and both of
    :meth:`Scenario.waypoint_payloads` at a way-point step."""
    carried = scenario.payloads()
    at_wp = scenario.waypoint_payloads()
    out = []
    for e, seg in enumerate(segment_of_step):
        if e + 1 in waypoint_steps:
            out.append(at_wp[waypoint_steps.index(e + 1)])
        else:
            out.append((carried[seg],))
    return out


def step_rws(scenario: Scenario, segment_of_step: np.ndarray, waypoint_steps: tuple[int, ...]) -> np.ndarray:
    """Required wrench set vertices (N, q, 3) of every step (vertex lists padded by
    repetition to a common q): the union of the vertices of every payload the step must
    hold (:func:`step_payloads`), so the margin of the union is the least of theirs."""
    robot = scenario.robot
    box = np.asarray(scenario.planning.rws_box, dtype=float)
    cfg = Configuration(np.asarray(scenario.start.platform), np.asarray(scenario.start.bases))
    sets_by_payload = {}

    def rws(payload: float) -> np.ndarray:
        if payload not in sets_by_payload:
            sets_by_payload[payload] = required_wrench_set(robot, cfg, payload, box)
        return sets_by_payload[payload]

    per_step = [np.vstack([rws(pay) for pay in loads])
                for loads in step_payloads(scenario, segment_of_step, waypoint_steps)]
    q = max(len(V) for V in per_step)
    out = np.empty((len(per_step), q, robot.n))
    for e, V in enumerate(per_step):
        out[e] = V[np.arange(q) % len(V)]
    return out
