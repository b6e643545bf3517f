"""The OMPL state space of an MCDPR and the conversion state <-> Configuration.

Layout (one block per moving part, in this order):

* the platform: every pose coordinate of the platform model (``point3`` x, y, z;
  ``point2`` x, z; ``planar3`` x, z, theta_y; ``spatial6`` x, y, z, roll, pitch, yaw).
  x and y are bounded by the floor, z by [0, highest cable exit], angles by [-pi, pi]
  (plain coordinates, no wrap: a platform does not turn full circles).
* per base, by ``Base.mobility``:

  - ``holonomic`` / ``diff-drive``: x, y, yaw (an SE2 subspace), or x, y only with the yaw
    held at its start value (see below);
  - ``x-only``: one coordinate s along the base's own x axis from its start pose
    (position = start xy + s (cos yaw0, sin yaw0), yaw stays yaw0), bounded where that
    rail leaves the floor;
  - ``fixed``: nothing (the start pose is kept).

Held yaw (decision): the yaw of a holonomic or diff-drive base is held at its start value
when (a) every cable of the base exits on its yaw axis (exit x = y = 0 in the base frame)
and (b) its collision body is a circle (``radius``), so that turning the base moves neither
a cable nor the body. The capacity margin still depends on yaw (the contact polygon and the
friction pyramid turn with the base): a state is checked at its held yaw, and an edge as it
is driven, a diff-drive base turning to its heading, driving and turning back
(:mod:`planner.planning.drive`), so every accepted edge is valid as the robot moves. MoPICK
(circular Turtlebots, exits on the axis, octagonal contacts) satisfies both.
``hold_symmetric_yaw=False`` plans the yaw anyway.

Relative base coordinates (``relative=True``, the default, when the platform has x and y):
the x, y of a holonomic or diff-drive base are stored as its offset from the platform's
x, y, bounded by +-R with R = clamp(2 x the largest start offset, 1 m, horizontal cable
reach). Uniform samples then put the bases around the platform instead of anywhere on the
floor (nearly all of which fails the margin), and moving the whole robot is a straight line
with constant offsets. Straight lines are the same in both parametrizations (the map is
linear), so ``ValidityChecker.motion`` validates exactly the edge the planner means. The
floor bounds of the bases are checked in :meth:`StateSpaceMap.in_bounds`.

When no block needs SE2 (every yaw held, or no holonomic/diff-drive base) the whole space is
one ``RealVectorStateSpace`` ("flat"): faster conversions, a default projection (KPIECE)
and the informed samplers (InformedRRTstar, SORRTstar, AORRTC, BITstar) work. Otherwise it
is a ``CompoundStateSpace`` of a RealVector platform block, SE2 blocks and RealVector
blocks.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit
from ompl import base as ob

from planner.errors import InputError
from planner.model.config import Configuration
from planner.planning.drive import yaw_is_symmetric
from planner.scenario.model import Scenario

#: base block kinds
SE2, XY, RAIL, FIXED = "se2", "xy", "rail", "fixed"


@dataclass(frozen=True)
class BaseBlock:
    """How base ``index`` maps to state coordinates: ``kind`` in se2 | xy | rail | fixed;
    ``offset`` is the first coordinate in the flat vector; ``origin`` (2,), ``direction``
    (2,) and ``yaw`` describe a rail or a held yaw."""

    index: int
    kind: str
    offset: int
    yaw: float
    origin: np.ndarray
    direction: np.ndarray
    low: np.ndarray
    high: np.ndarray

    @property
    def size(self) -> int:
        return {SE2: 3, XY: 2, RAIL: 1, FIXED: 0}[self.kind]


def _rail_bounds(origin, direction, floor) -> tuple[float, float]:
    lo, hi = -np.inf, np.inf
    for k in range(2):
        d = direction[k]
        if abs(d) < 1e-12:
            continue
        a = (floor[0, k] - origin[k]) / d
        b = (floor[1, k] - origin[k]) / d
        lo, hi = max(lo, min(a, b)), min(hi, max(a, b))
    return float(lo), float(hi)


#: block kind codes of the compiled helpers
KIND_CODE = {SE2: 0, XY: 1, RAIL: 2, FIXED: 3}


@njit(cache=True)
def in_bounds_kernel(v, low, high, bases, floor) -> bool:
    """Whether ``v`` lies within [low, high] and every base of ``bases`` (k, 3) on the floor."""
    for k in range(v.shape[0]):
        if v[k] < low[k] - 1e-9 or v[k] > high[k] + 1e-9:
            return False
    for j in range(bases.shape[0]):
        for a in range(2):
            if bases[j, a] < floor[0, a] - 1e-9 or bases[j, a] > floor[1, a] + 1e-9:
                return False
    return True


@njit(cache=True)
def bases_of_vector(v, relative, ix, iy, kinds, offs, yaws, origins, dirs, fixed_bases, out) -> None:
    """Write the base layout (p, 3) of the flat vector ``v`` into ``out`` (see
    :meth:`StateSpaceMap.kernel_args` for the block arrays)."""
    dx = v[ix] if relative else 0.0
    dy = v[iy] if relative else 0.0
    for j in range(out.shape[0]):
        o = offs[j]
        kind = kinds[j]
        if kind == 0:
            out[j, 0] = v[o] + dx
            out[j, 1] = v[o + 1] + dy
            out[j, 2] = v[o + 2]
        elif kind == 1:
            out[j, 0] = v[o] + dx
            out[j, 1] = v[o + 1] + dy
            out[j, 2] = yaws[j]
        elif kind == 2:
            out[j, 0] = origins[j, 0] + v[o] * dirs[j, 0]
            out[j, 1] = origins[j, 1] + v[o] * dirs[j, 1]
            out[j, 2] = yaws[j]
        else:
            out[j, 0] = fixed_bases[j, 0]
            out[j, 1] = fixed_bases[j, 1]
            out[j, 2] = fixed_bases[j, 2]


def platform_bounds(scenario: Scenario) -> tuple[np.ndarray, np.ndarray]:
    """Planning bounds (low, high) (n_pose,) of the platform pose: x and y on the floor, z
    between the floor and the highest cable exit, angles in [-pi, pi]."""
    floor = np.asarray(scenario.floor, dtype=float)
    zmax = max(float(c.exit[2]) for c in scenario.robot.cables)
    lo = {"x": floor[0, 0], "y": floor[0, 1], "z": 0.0}
    hi = {"x": floor[1, 0], "y": floor[1, 1], "z": zmax}
    coords = scenario.robot.platform.model.pose_coords
    return (np.array([lo.get(c, -np.pi) for c in coords], dtype=float),
            np.array([hi.get(c, np.pi) for c in coords], dtype=float))


class StateSpaceMap:
    """The OMPL space for ``scenario.robot`` and fast conversions.

    ``start`` gives the held yaws, rail origins and fixed poses (default the scenario's
    start). ``vector(state)`` / ``set_vector(state, v)`` read and write the flat coordinate
    vector; ``to_config`` / ``from_config`` go through it.
    """

    def __init__(self, scenario: Scenario, start: Configuration | None = None, hold_symmetric_yaw: bool = True,
                 flat: bool = True, relative: bool = True):
        self.scenario = scenario
        self.robot = robot = scenario.robot
        start = scenario.start if start is None else start
        self.start = start
        floor = np.asarray(scenario.floor, dtype=float)
        coords = robot.platform.model.pose_coords
        self.n_pose = len(coords)
        self.platform_low, self.platform_high = platform_bounds(scenario)
        self.relative = relative and "x" in coords and "y" in coords
        self._ix = coords.index("x") if "x" in coords else None
        self._iy = coords.index("y") if "y" in coords else None
        self.floor = floor
        start_pl = np.asarray(start.platform, dtype=float)
        if self.relative:
            offs = [np.hypot(start.bases[j][0] - start_pl[self._ix], start.bases[j][1] - start_pl[self._iy])
                    for j, b in enumerate(robot.bases) if b.mobility in ("holonomic", "diff-drive")]
            reach = max([float(c.length[1]) for c in robot.cables], default=3.0)
            self.offset_range = float(np.clip(2.0 * max(offs, default=0.5), 1.0, reach))
        blocks, off = [], self.n_pose
        for j, b in enumerate(robot.bases):
            x0, y0, yaw0 = (float(v) for v in start.bases[j])
            origin, direction = np.array([x0, y0]), np.array([np.cos(yaw0), np.sin(yaw0)])
            if b.mobility in ("holonomic", "diff-drive"):
                kind = XY if (hold_symmetric_yaw and yaw_is_symmetric(robot, j)) else SE2
                if self.relative:
                    R = self.offset_range
                    low = np.array([-R, -R] + ([-np.pi] if kind == SE2 else []))
                    high = np.array([R, R] + ([np.pi] if kind == SE2 else []))
                else:
                    low = np.array([floor[0, 0], floor[0, 1]] + ([-np.pi] if kind == SE2 else []))
                    high = np.array([floor[1, 0], floor[1, 1]] + ([np.pi] if kind == SE2 else []))
            elif b.mobility == "x-only":
                kind = RAIL
                lo, hi = _rail_bounds(origin, direction, floor)
                if not lo <= 0.0 <= hi:
                    raise InputError(scenario.source, f"start.bases[{j}]", f"x-only base {b.name} starts off the floor")
                low, high = np.array([lo]), np.array([hi])
            else:
                kind = FIXED
                low = high = np.zeros(0)
            blk = BaseBlock(j, kind, off, yaw0, origin, direction, low, high)
            blocks.append(blk)
            off += blk.size
        self.blocks = tuple(blocks)
        self.dim = off
        self.low = np.concatenate([self.platform_low] + [b.low for b in blocks])
        self.high = np.concatenate([self.platform_high] + [b.high for b in blocks])
        self.flat = flat and all(b.kind != SE2 for b in blocks)
        self._fixed_bases = np.array(start.bases, dtype=float)
        p = robot.p
        kinds = np.full(p, KIND_CODE[FIXED], dtype=np.int64)
        offs = np.zeros(p, dtype=np.int64)
        yaws = self._fixed_bases[:, 2].copy()
        origins = self._fixed_bases[:, :2].copy()
        dirs = np.zeros((p, 2))
        for blk in blocks:
            kinds[blk.index], offs[blk.index], yaws[blk.index] = KIND_CODE[blk.kind], blk.offset, blk.yaw
            origins[blk.index], dirs[blk.index] = blk.origin, blk.direction
        self._block_args = (bool(self.relative), int(self._ix or 0), int(self._iy or 0), kinds, offs, yaws,
                            origins, dirs, self._fixed_bases)
        self.space = self._build()

    # -- construction -------------------------------------------------------------------
    @staticmethod
    def _rv(low, high) -> ob.RealVectorStateSpace:
        sp = ob.RealVectorStateSpace(len(low))
        bd = ob.RealVectorBounds(len(low))
        for k, (a, b) in enumerate(zip(low, high)):
            if not b > a:  # a degenerate coordinate still needs a non-empty interval
                b = a + 1e-9
            bd.setLow(k, float(a)); bd.setHigh(k, float(b))
        sp.setBounds(bd)
        return sp

    def _build(self):
        if self.flat:
            return self._rv(self.low, self.high)
        sp = ob.CompoundStateSpace()
        sp.addSubspace(self._rv(self.platform_low, self.platform_high), 1.0)
        self._sub = []  # (subspace index, block)
        for blk in self.blocks:
            if blk.kind == FIXED:
                continue
            if blk.kind == SE2:
                se = ob.SE2StateSpace()
                bd = ob.RealVectorBounds(2)
                for k in range(2):
                    bd.setLow(k, float(blk.low[k])); bd.setHigh(k, float(blk.high[k]))
                se.setBounds(bd)
                sp.addSubspace(se, 1.0)
            else:
                sp.addSubspace(self._rv(blk.low, blk.high), 1.0)
            self._sub.append((len(self._sub) + 1, blk))
        return sp

    @property
    def is_compound(self) -> bool:
        return not self.flat

    # -- state <-> vector ---------------------------------------------------------------
    def vector(self, s) -> np.ndarray:
        v = np.empty(self.dim)
        if self.flat:
            for k in range(self.dim):
                v[k] = s[k]
            return v
        p = s[0]
        for k in range(self.n_pose):
            v[k] = p[k]
        for i, blk in self._sub:
            sub = s[i]
            o = blk.offset
            if blk.kind == SE2:
                v[o], v[o + 1], v[o + 2] = sub.getX(), sub.getY(), sub.getYaw()
            else:
                for k in range(blk.size):
                    v[o + k] = sub[k]
        return v

    def set_vector(self, s, v) -> None:
        if self.flat:
            for k in range(self.dim):
                s[k] = float(v[k])
            return
        p = s[0]
        for k in range(self.n_pose):
            p[k] = float(v[k])
        for i, blk in self._sub:
            sub = s[i]
            o = blk.offset
            if blk.kind == SE2:
                sub.setXY(float(v[o]), float(v[o + 1]))
                sub.setYaw(float(v[o + 2]))
            else:
                for k in range(blk.size):
                    sub[k] = float(v[o + k])

    # -- vector <-> configuration -------------------------------------------------------
    def vector_to_config(self, v) -> Configuration:
        return Configuration(v[: self.n_pose].copy(), self.vector_to_bases(v))

    def vector_to_bases(self, v) -> np.ndarray:
        out = np.empty((self.robot.p, 3))
        bases_of_vector(np.asarray(v, dtype=float), *self._block_args, out)
        return out

    def kernel_args(self) -> tuple:
        """Arrays of the compiled checks, in the order of
        :func:`planner.planning.compiled_check.classify`: low, high (dim,), floor (2, 2),
        then the :func:`bases_of_vector` arguments, then n_pose."""
        return (self.low, self.high, self.floor, *self._block_args, self.n_pose)

    def config_to_vector(self, config: Configuration, check: bool = True) -> np.ndarray:
        """The vector of ``config``; with ``check`` it must be representable (held yaws,
        rails and fixed bases respected, within 1e-6)."""
        v = np.empty(self.dim)
        v[: self.n_pose] = config.platform
        d = np.array([v[self._ix], v[self._iy]]) if self.relative else np.zeros(2)
        for blk in self.blocks:
            o, j = blk.offset, blk.index
            b = np.asarray(config.bases[j], dtype=float)
            if blk.kind == SE2:
                v[o:o + 2] = b[:2] - d
                v[o + 2] = b[2]
            elif blk.kind == XY:
                v[o:o + 2] = b[:2] - d
            elif blk.kind == RAIL:
                v[o] = float(np.dot(b[:2] - blk.origin, blk.direction))
            if check:
                back = self.vector_to_bases(v)[j]
                err = b - back
                err[2] = (err[2] + np.pi) % (2 * np.pi) - np.pi
                if np.max(np.abs(err)) > 1e-6:
                    name = self.robot.bases[j].name
                    raise InputError("configuration", f"bases[{j}]", f"base {name} ({blk.kind}) cannot take pose "
                                     f"{b.tolist()} (held yaw / rail / fixed pose {back.tolist()})")
        return v

    def to_config(self, s) -> Configuration:
        return self.vector_to_config(self.vector(s))

    def from_config(self, config: Configuration, s) -> None:
        self.set_vector(s, self.config_to_vector(config))

    def alloc(self, config: Configuration | None = None):
        s = self.space.allocState()
        if config is not None:
            self.from_config(config, s)
        return s

    def in_bounds(self, v, bases: np.ndarray | None = None) -> bool:
        """Within the coordinate bounds and, for relative coordinates, every base on the
        floor; ``bases`` (p, 3) may pass the layout of ``v`` when it is already known."""
        if self.relative and bases is None:
            bases = self.vector_to_bases(v)
        return in_bounds_kernel(np.asarray(v, dtype=float), self.low, self.high,
                          bases if self.relative else np.zeros((0, 3)), np.asarray(self.floor, dtype=float))

    def platform_in_bounds(self, platform) -> bool:
        p = np.asarray(platform, dtype=float)
        return bool(np.all(p >= self.platform_low - 1e-9) and np.all(p <= self.platform_high + 1e-9))

    def describe(self) -> str:
        kinds = ", ".join(f"{self.robot.bases[b.index].name}:{b.kind}" for b in self.blocks)
        rel = f"; base x-y relative to the platform, +-{self.offset_range:.2f} m" if self.relative else ""
        return f"{'RealVector' if self.flat else 'compound'} space, {self.dim} coordinates (platform {self.n_pose}; {kinds}{rel})"
