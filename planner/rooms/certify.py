"""Certificates that a generated room can be served: a valid start layout, and for every
way-point a base layout valid for the payload carried into it and the one carried out of
it (the planners' own goal search, :func:`planner.planning.goals.goal_vectors`, with the
planners' own :class:`~planner.planning.validity.ValidityChecker`), whose bases can drive
there from the start layout without crossing an obstacle (each base's start and end lie in
one connected piece of the floor left free by the obstacles grown by the base's body and
the clearance; for x-only bases, one piece of their rail).

That is necessary for a path, not sufficient: whether the room is solvable is shown by a
planner (``scripts/bench_robustness.py`` counts rooms no planner solves separately).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from shapely.geometry import LineString, Point, box
from shapely.ops import unary_union

from planner.model.config import Configuration
from planner.planning.goals import NoValidLayout, goal_vectors
from planner.planning.problem import PlanningProblem
from planner.planning.state_space import RAIL, StateSpaceMap
from planner.planning.validity import ValidityChecker
from planner.rooms.sampling import footprint
from planner.scenario.model import Scenario, Waypoint


class NotCertified(Exception):
    """A room with a way-point (or start) no reachable layout serves; the message says which."""


@dataclass(frozen=True)
class Certificate:
    """``start_bases`` (p, 3) the start layout chosen (the valid one with the largest
    margin); ``start_margin`` [N] its capacity margin; ``layouts`` one certified base layout
    (p, 3) per way-point; ``margins`` [N] per way-point, the least of its margins with the
    payloads carried in and out (the largest such value among the layouts found)."""

    start_bases: np.ndarray
    start_margin: float
    layouts: tuple[np.ndarray, ...]
    margins: tuple[float, ...]

    @property
    def least_margin(self) -> float:
        return float(min((self.start_margin, *self.margins)))


def _pieces(geom):
    return list(getattr(geom, "geoms", [geom])) if not geom.is_empty else []


class FloorConnectivity:
    """Which floor positions a base can drive between: the floor minus the obstacle
    footprints grown by the base's body radius and ``clearance`` (x-only bases: their rail's
    line through that region)."""

    def __init__(self, scenario: Scenario, smap: StateSpaceMap):
        floor = np.asarray(scenario.floor, dtype=float)
        region = box(floor[0, 0], floor[0, 1], floor[1, 0], floor[1, 1])
        shapes = [footprint(o) for o in scenario.obstacles]
        self._free = {}
        for blk in smap.blocks:
            b = scenario.robot.bases[blk.index]
            body = b.radius if b.radius is not None else float(np.max(np.linalg.norm(b.footprint, axis=1)))
            grown = unary_union([s.buffer(body + scenario.planning.clearance) for s in shapes]) if shapes else None
            free = region if grown is None else region.difference(grown)
            if blk.kind == RAIL:
                span = max(floor[1, 0] - floor[0, 0], floor[1, 1] - floor[0, 1]) * 2
                a, d = blk.origin, blk.direction
                free = free.intersection(LineString([a - span * d, a + span * d]))
            self._free[blk.index] = _pieces(free)

    def connected(self, start_bases: np.ndarray, bases: np.ndarray) -> bool:
        """Whether every moving base can drive from its start position to its position in
        ``bases`` (p, 3) within one free piece."""
        for j, pieces in self._free.items():
            a, b = Point(*start_bases[j, :2]), Point(*bases[j, :2])
            if not any(p.distance(a) < 1e-6 and p.distance(b) < 1e-6 for p in pieces):
                return False
        return True


def _best(pool: list[np.ndarray], smap: StateSpaceMap, checkers: list[ValidityChecker],
          keep=lambda bases: True) -> tuple[np.ndarray, float] | None:
    """The layout of ``pool`` with the largest least margin over ``checkers`` among those
    ``keep`` accepts, as (bases (p, 3), margin), or None."""
    best = None
    for v in pool:
        cfg = smap.vector_to_config(v)
        if not keep(np.asarray(cfg.bases)):
            continue
        mu = min(c.margin(cfg) for c in checkers)
        if best is None or mu > best[1]:
            best = (np.array(cfg.bases, dtype=float), float(mu))
    return best


def certify(scenario: Scenario, seed: int = 0) -> tuple[Scenario, Certificate]:
    """Certify ``scenario`` (see the module docstring): the scenario with its start layout
    replaced by the certified one, and the certificate. Raises :class:`NotCertified`."""
    rng = np.random.default_rng(seed)
    payloads = scenario.payloads()
    mm = scenario.planning.margin_min
    free_start = ValidityChecker(scenario, scenario.initial_payload, mm)
    world = free_start.world
    smap = StateSpaceMap(scenario)
    here = PlanningProblem(scenario, 0, scenario.start, Waypoint(np.asarray(scenario.start.platform)),
                           scenario.initial_payload, mm)
    try:
        pool = goal_vectors(here, smap, free_start, rng)
    except NoValidLayout as exc:
        raise NotCertified(f"start: {str(exc).replace('way-point 1', 'the start')}") from None
    start_bases, start_mu = _best(pool, smap, [free_start])
    sc = replace(scenario, start=Configuration(scenario.start.platform, start_bases))
    smap = StateSpaceMap(sc)
    floor = FloorConnectivity(sc, smap)
    layouts, margins = [], []
    for k in range(len(sc.waypoints)):
        problem = PlanningProblem.of(sc, k)
        before = ValidityChecker(sc, payloads[k], mm, world=world)
        carried = problem.goal_payloads
        after = before.with_payload(carried[1]) if len(carried) == 2 else None
        try:
            pool = goal_vectors(problem, smap, before, rng, after=after)
        except NoValidLayout as exc:
            raise NotCertified(str(exc)) from None
        got = _best(pool, smap, [before] if after is None else [before, after],
                    keep=lambda b: floor.connected(start_bases, b))
        if got is None:
            raise NotCertified(f"way-point {k + 1}: every valid base layout found lies beyond an obstacle the "
                               f"bases cannot drive round ({len(pool)} layouts)")
        layouts.append(got[0])
        margins.append(got[1])
    return sc, Certificate(start_bases, start_mu, tuple(layouts), tuple(margins))
