"""Wrench-feasible workspace maps (thesis 4.2): a grid of platform poses for a fixed base
layout, each coloured by the capacity margin, with the region lost to base tipping or
sliding shown apart from the classical CDPR's wrench-feasible region."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from planner.errors import InputError
from planner.model.config import Configuration
from planner.model.robot import Robot
from planner.wrench.capacity_margin import capacity_margin, required_wrench_set


@dataclass(frozen=True)
class WorkspaceMap:
    """Margins on a grid. ``axes`` the names of the two varied pose coordinates,
    ``values`` their grid values ((n0,), (n1,)); ``margin`` and ``margin_cdpr`` (n1, n0)."""

    robot: Robot
    bases: np.ndarray
    template: np.ndarray
    axes: tuple[str, str]
    values: tuple[np.ndarray, np.ndarray]
    margin: np.ndarray
    margin_cdpr: np.ndarray

    @property
    def feasible(self) -> np.ndarray:
        return self.margin >= 0

    @property
    def lost_to_bases(self) -> np.ndarray:
        """Wrench-feasible for the classical CDPR but not for the MCDPR."""
        return (self.margin_cdpr >= 0) & (self.margin < 0)


#: most grid points one workspace map evaluates (4,000 x 4,000)
MAX_GRID_POINTS = 16_000_000


def parse_grid(robot: Robot, text: str) -> list[tuple[str, np.ndarray]]:
    """``"x=-1.5:1.5:100,z=0.2:1.2:50"`` -> [(name, values), (name, values)]."""
    coords = robot.platform.model.pose_coords
    axes = []
    for part in [p for p in text.split(",") if p.strip()]:
        if "=" not in part:
            raise InputError("grid", "", f"expected NAME=START:STOP:COUNT, got {part!r}")
        name, rng = (s.strip() for s in part.split("=", 1))
        if name not in coords:
            raise InputError("grid", name, f"not a coordinate of a {robot.platform.model.name} platform ({', '.join(coords)})")
        bits = rng.split(":")
        try:
            if len(bits) != 3:
                raise ValueError
            start, stop, count = float(bits[0]), float(bits[1]), int(bits[2])
        except ValueError:
            raise InputError("grid", name, f"expected START:STOP:COUNT, got {rng!r}") from None
        if not (np.isfinite(start) and np.isfinite(stop)):
            raise InputError("grid", name, f"START and STOP must be finite, got {rng!r}")
        if count < 2 or not stop > start:
            raise InputError("grid", name, f"need STOP > START and COUNT >= 2, got {rng!r}")
        axes.append((name, np.linspace(start, stop, count)))
    if len(axes) != 2 or axes[0][0] == axes[1][0]:
        raise InputError("grid", "", "give exactly two different coordinates, e.g. x=-1:1:100,y=-1:1:100")
    n = len(axes[0][1]) * len(axes[1][1])
    if n > MAX_GRID_POINTS:
        raise InputError("grid", "", f"{len(axes[0][1])} x {len(axes[1][1])} = {n:,} points, more than "
                         f"{MAX_GRID_POINTS:,}: use fewer")
    return axes


def fast_margins(robot: Robot, poses: np.ndarray, bases: np.ndarray, payload: float,
                 half_widths: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """Margins (K,) with and without base conditions by the compiled batch evaluator."""
    from planner.wrench.fast_margin import capacity_margins

    bases = np.asarray(bases, dtype=float)
    if not np.any(robot.platform.com):  # the RWS does not depend on the pose
        rws = required_wrench_set(robot, Configuration.of(robot, poses[0], bases), payload, half_widths)
    else:
        rws = np.stack([required_wrench_set(robot, Configuration.of(robot, p, bases), payload, half_widths)
                        for p in poses])
    poses = np.ascontiguousarray(poses, dtype=float)
    return (capacity_margins(robot, poses, bases, rws, with_bases=True),
            capacity_margins(robot, poses, bases, rws, with_bases=False))


def reference_margins(robot: Robot, poses: np.ndarray, bases: np.ndarray, payload: float,
                      half_widths: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """Margins (K,) with and without base conditions, one reference HSM call per pose."""
    mu = np.empty(len(poses))
    mu_c = np.empty(len(poses))
    for k, pose in enumerate(poses):
        cfg = Configuration.of(robot, pose, bases)
        res = capacity_margin(robot, cfg, required_wrench_set(robot, cfg, payload, half_widths))
        mu[k], mu_c[k] = res.margin, res.margin_cdpr
    return mu, mu_c


MarginFn = Callable[[Robot, np.ndarray, np.ndarray, float, "np.ndarray | None"], tuple[np.ndarray, np.ndarray]]


def workspace_map(robot: Robot, bases, template, grid: list[tuple[str, np.ndarray]],
                  payload: float = 0.0, half_widths: np.ndarray | None = None,
                  margins: MarginFn = fast_margins) -> WorkspaceMap:
    """Evaluate the margins on the grid. ``template`` is a full platform pose whose grid
    coordinates are replaced; ``margins`` evaluates a batch of poses (default: the compiled
    evaluator; :func:`reference_margins` is the slow reference)."""
    coords = robot.platform.model.pose_coords
    cfg = Configuration.of(robot, template, bases)
    (n0, v0), (n1, v1) = grid
    i0, i1 = coords.index(n0), coords.index(n1)
    G0, G1 = np.meshgrid(v0, v1)
    poses = np.repeat(cfg.platform[None, :], G0.size, axis=0)
    poses[:, i0] = G0.ravel()
    poses[:, i1] = G1.ravel()
    mu, mu_c = margins(robot, poses, cfg.bases, payload, half_widths)
    return WorkspaceMap(robot, cfg.bases, cfg.platform, (n0, n1), (v0, v1),
                        mu.reshape(G0.shape), mu_c.reshape(G0.shape))
