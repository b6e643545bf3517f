"""How a planned edge is driven: the motion every check of an edge validates and the
motion the timing falls back to, written once.

A differential-drive base cannot move sideways. Where its yaw is mechanically free (a
round body and every cable exit on its yaw axis: :func:`yaw_is_symmetric`), the planners
hold its yaw fixed (the *rest yaw*, the yaw its path states record) and the robot drives
it with its heading along its travel. Its wheel contacts and friction pyramid still turn
with it, so tipping and sliding (the capacity margin) depend on that heading. The edge
between two states is therefore driven in three phases (*turn, drive, turn*):

1. every such base that moves on the edge turns on the spot from its rest yaw to its
   heading ``atan2(dy, dx)`` (modulo pi, the representative nearest the rest yaw: it may
   drive backwards); nothing else moves;
2. everything moves along the straight edge, those bases at their heading;
3. they turn back to the rest yaw of the edge's end.

:func:`edge_phases` gives those phases; :meth:`planner.planning.validity.ValidityChecker.motion`
checks each (a turn sampled as any motion: no point of the base, wheel contacts included,
moves more than the sample spacing between samples), and the timing's straight-edge
fallback (:mod:`planner.timing.geometric`) follows them, so a path the planners accept is
one the timing can drive.
"""

from __future__ import annotations

import numpy as np

from planner.model.config import Configuration
from planner.model.robot import Robot

#: a base moves on an edge when its x-y displacement exceeds this [m]
MOVES = 1e-9


def yaw_is_symmetric(robot: Robot, j: int) -> bool:
    """Whether turning base ``j`` moves neither a cable exit nor its collision body (its
    contacts and friction pyramid still turn: see the module docstring)."""
    b = robot.bases[j]
    if b.radius is None or b.footprint is not None:
        return False
    for c in robot.cables:
        if c.base == j and np.hypot(c.exit[0], c.exit[1]) > 1e-12:
            return False
    return True


def aligned_bases(robot: Robot) -> tuple[int, ...]:
    """Diff-drive bases whose yaw is mechanically free: they drive with their heading along
    their travel (the planners hold their yaw at rest)."""
    return tuple(j for j, b in enumerate(robot.bases) if b.mobility == "diff-drive" and yaw_is_symmetric(robot, j))


def heading_near(dx: float, dy: float, yaw: float) -> float:
    """The heading of travel (dx, dy) modulo pi nearest to ``yaw`` [rad]."""
    th = float(np.arctan2(dy, dx))
    return th + np.pi * float(np.round((yaw - th) / np.pi))


def edge_headings(aligned: tuple[int, ...], b0: np.ndarray, b1: np.ndarray) -> dict[int, float]:
    """Heading [rad] of each aligned base that moves between layouts ``b0`` and ``b1``
    (p, 3), nearest its yaw in ``b0``."""
    out = {}
    for j in aligned:
        dx, dy = b1[j, 0] - b0[j, 0], b1[j, 1] - b0[j, 1]
        if np.hypot(dx, dy) > MOVES:
            out[j] = heading_near(dx, dy, float(b0[j, 2]))
    return out


def edge_phases(aligned: tuple[int, ...], c0: Configuration, c1: Configuration
                ) -> list[tuple[str, Configuration, Configuration]]:
    """The phases ``(kind, from, to)`` of the edge c0 -> c1, kind ``turn`` or ``drive``
    (see the module docstring); one ``drive`` phase when no aligned base moves, or none
    turns by more than 1e-9 rad."""
    b0 = np.asarray(c0.bases, dtype=float)
    b1 = np.asarray(c1.bases, dtype=float)
    heads = edge_headings(aligned, b0, b1)
    if not heads or all(abs(h - b0[j, 2]) <= 1e-9 and abs(h - b1[j, 2]) <= 1e-9 for j, h in heads.items()):
        return [("drive", c0, c1)]
    t0, t1 = b0.copy(), b1.copy()
    for j, h in heads.items():
        t0[j, 2] = h
        t1[j, 2] = h
    a = Configuration(c0.platform, t0)
    b = Configuration(c1.platform, t1)
    phases = []
    if np.any(np.abs(t0[:, 2] - b0[:, 2]) > 1e-9):
        phases.append(("turn", c0, a))
    phases.append(("drive", a, b))
    if np.any(np.abs(t1[:, 2] - b1[:, 2]) > 1e-9):
        phases.append(("turn", b, c1))
    return phases
