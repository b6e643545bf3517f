"""The iterative planner of thesis 6.3 (Algorithms 1 and 2): greedy base steps, B-spline
smoothing, then the platform's path over the smoothed base paths.

``plan_iterative(scenario, seed=None, time_limit=None, **options) -> Path`` plans the whole
scenario way-point by way-point, like :func:`planner.planning.multi_segment.plan_scenario`:
segment k leads from where segment k-1 ended to way-point k and carries
``scenario.payloads()[k]``; the returned :class:`~planner.planning.path.Path` has the OMPL
planner's format (``planner="iterative"``, states tagged with their segment, ``margin`` the
exact capacity margin from the fast evaluator, ``binding`` the binding constraints named by
:func:`~planner.wrench.capacity_margin.capacity_margin`), so both plot and compare alike.

Per segment (platform from p_i to p_{i+1}):

1. **Bases (Algorithm 1).** The platform is put at p_{i+1} while the bases stay where the
   last segment left them (mu drops). At each iteration every base may stay or step by d_j
   in the directions of its grid, in the base's frame: ``diff-drive`` forward, backward
   and the four diagonals (7 options with staying); ``holonomic`` also left and right (9);
   ``x-only`` forward and backward (3); ``fixed`` stays. A base's step is collision-free
   when the straight step lies in its free floor (:func:`planner.collision.floor_plan.free_space`: obstacles inflated by
   clearance and base radius as the collision checker inflates them, floor bounds shrunk by
   the radius). All combinations of the bases' collision-free options (7^4 = 2401 for
   MoPICK) in which no two bases come closer than max(d_min, r_j + r_k) during their
   simultaneous straight steps are scored in one ``ev.batch`` call of the fast margin
   evaluator with the platform at p_{i+1}; the combination that raises mu most is taken.
   Stop when no combination raises mu by more than ``improve_tol``, or after
   ``max_iterations``.
2. **Smoothing** (:mod:`planner.planning.smoothing`): one B-spline through all bases'
   greedy layouts, sampled ``oversample`` (10, as the thesis) times as densely.
3. **Platform (Algorithm 2).** From p_i, at each sample r of the smoothed base paths the
   platform stays or steps by d_MP in one of eight floor directions (forward, back, left,
   right, diagonals); the valid candidate with the largest mu is taken (all candidates in
   one ``ev.batch`` call, then checked best first); the last sample puts it on p_{i+1}.
   Valid means: the validity checker accepts the state (collision, cable lengths,
   mu >= margin_min) and the straight edge from the previous state
   (:meth:`ValidityChecker.motion`, fine resolution).

Choices where the thesis is silent or ambiguous (most are options of
:class:`IterativeOptions`):

* **Step-size reduction.** "If there are no feasible steps for M_j ... the step size is
  reduced and the search repeated": when every moving option of base j is blocked, d_j is
  halved (down to ``min_step``) for that iteration's search only; the next iteration starts
  again from ``step``. With ``refine`` > 0, when mu stops rising all step sizes are halved
  and the search goes on, at most ``refine`` times (default 0: the thesis' stopping rule).
* **What phase 1 scores.** Bases are points among inflated obstacles, as in the thesis.
  Added here (``cable_clearance``): a layout whose cables, with the platform at p_{i+1},
  may touch an obstacle or another base (the conservative test of :class:`_HitFilter`), or
  whose cables are out of their length range, scores ``LENGTH_PENALTY - (length violation
  [m] + possible contacts)``; so the search first clears and brings every cable into
  range, and never trades that for mu. Without it, MoPICK's rear bases were led behind
  the pillars of mopick_test and no platform path existed over their paths. The final
  layout is checked with the full checker at p_{i+1}.
* **Yaw.** Base yaws are held at their start values (the grid keeps its orientation); a
  diff-drive base follows a diagonal step by turning on the spot, as with the OMPL
  planner's held yaw. Way-points with pinned base layouts replace phase 1 by the straight
  line from the start layout to the pinned one (steps of at most ``step``).
* **One spline for all bases**, parametrised by the iteration index (the bases stay in
  step). The smoothing levels are tried from ``smoothing[0]`` (RMS deviation 0.05 m) down
  to the raw polyline until a valid platform path over the result exists; the level used
  and the rejected ones (with reasons) are recorded in ``extra``.
* **Reaching p_{i+1}.** Algorithm 2 maximises mu only, which does not by itself arrive at
  the way-point. Here a candidate must keep p_{i+1} reachable (floor distance to p_{i+1}
  <= d_MP x samples left), and the grid also holds the step of length min(d_MP,
  distance) straight towards p_{i+1}, which always does. The platform's other coordinates
  (z, angles) follow the straight line from p_i to p_{i+1}. Default d_MP =
  ``platform_slack`` (1.5) x floor distance / samples; the segment is oversampled more
  when needed so that the platform moves at most ``max_platform_step`` between samples.
* **Lattice fallback** (``lattice``): the greedy platform is myopic. On MoPICK's
  scenarios its best step sometimes leads where, a few samples on, no valid step exists
  (the mu landscape over the platform position has several peaks, and the greedy follows
  the nearest). When the greedy is blocked, :func:`platform_path_dp` maximises the same
  objective (mu summed over the samples) exactly, by dynamic programming on a square
  lattice (king's moves of ``lattice_step``); it checks its path with the validity checker
  and excludes failing nodes until the path passes. ``extra`` records which search gave
  each segment's path (``platform_search``: greedy or lattice).

* **Sampled layouts** (``sampled_layouts``, default 6; 0 keeps the thesis' algorithm): the
  greedy base search (Algorithm 1) is local. On rooms where the way-point lies far from the
  start layout's reach it stops at once ("mu stopped rising, 0 iterations": every step of
  every base lowers a deeply negative mu). When it ends at a layout that cannot serve the
  way-point, or when no platform path exists over its base paths, the planner takes valid
  layouts for the way-point (both payloads) from the OMPL planners' goal search
  (:func:`planner.planning.goals.goal_vectors`), nearest the start layout first, routes each
  base there round the obstacles (:func:`routed_layouts`), and runs smoothing and phase 2
  over those base paths, until one succeeds.
  ``extra`` records which gave each segment (``layout_source``: greedy, pinned, sampled
  layout k or via points). When via points follow, the sampled layouts stop trying new
  layouts once they have used ``SAMPLED_SHARE`` (a quarter) of the time left.

* **Via points** (``via_spacing``, default 0.5 m; 0 keeps the thesis' algorithm): when the
  greedy layouts and the sampled layouts fail (the greedy search stalls because the
  way-point lies beyond the reach of the start layout: every grid step of every base
  lowers a deeply negative mu), the segment is planned as a chain of thesis segments
  (Algorithm 1, smoothing and Algorithm 2 each) to platform poses at most ``via_spacing``
  apart (:func:`via_poses`), spread along the platform's floor route round the obstacles
  that rise above its height (:func:`platform_route`, :func:`planner.collision.floor_plan.
  floor_route`; the straight line where there is none), then to the way-point, which alone
  must hold the load carried out of it. Each short piece starts where the last ended, so
  the greedy search follows the moving optimum instead of jumping to a far one. A piece
  whose greedy search fails is split at its midpoint (``VIA_HALVINGS`` = 2 times,
  recursively) and only then tried with sampled layouts. ``extra`` records every piece's
  statistics (``via_points``).

With ``sampled_layouts=0`` and ``via_spacing=0`` the planner is the thesis' Algorithms 1
and 2 with the choices above (a failure then names the departures to try).

A segment fails (a Path with status ``failed``, the states planned so far, and a reason
naming the way-point) when its start is invalid; when the greedy search ends at a layout
that is invalid with the platform at the way-point ("no valid layout", with the stopping
cause: mu stopped rising, iteration cap reached, blocked base steps); when no platform path
exists over any smoothing level ("blocked", with each level's reason); or at the time
limit. The planner is deterministic: ``seed`` is recorded only.
"""

from __future__ import annotations

import itertools
import math
import time as _time
from dataclasses import dataclass, field, fields, replace

import numpy as np
from numba import njit
import shapely
import shapely.ops

from planner.collision.floor_plan import free_space
from planner.errors import InputError
from planner.model.config import Configuration
from planner.collision.segment_shapes import segment_hits_cylinder, segment_may_hit_box
from planner.planning.failure import Failure
from planner.planning.path import Path, PathState
from planner.planning.problem import PlanningProblem
from planner.planning.smoothing import DEFAULT_LEVELS, sample_count, smooth_until_valid
from planner.planning.validity import ValidityChecker
from planner.scenario.model import Scenario
from planner.statics.frames import platform_frame
from planner.wrench.fast_margin import evaluator

PLANNER_NAME = "iterative"

#: grid directions [rad, base frame] by mobility (staying is always an option)
GRID = {
    "diff-drive": (0.0, math.pi, math.pi / 4, -math.pi / 4, 3 * math.pi / 4, -3 * math.pi / 4),
    "holonomic": (0.0, math.pi, math.pi / 4, -math.pi / 4, 3 * math.pi / 4, -3 * math.pi / 4,
                  math.pi / 2, -math.pi / 2),
    "x-only": (0.0, math.pi),
    "fixed": (),
}
#: score of a layout with a cable out of range or possibly touching something:
#: LENGTH_PENALTY - (length violation [m] + number of possible contacts)
LENGTH_PENALTY = -1e6
#: lattice search (platform fallback): cost per metre of platform travel [N / m]
DP_MOVE_COST = 0.5


@dataclass(frozen=True)
class IterativeOptions:
    """Tuning parameters (thesis: d_j, k_max, d_MP; the rest are choices, see the module
    docstring). Lengths in m, mu in N."""

    step: float = 0.1  # d_j, base grid step [m] (thesis: below the smallest obstacle diameter)
    min_step: float = 0.0125  # smallest d_j after reductions [m]
    max_iterations: int = 200  # k_max per segment
    improve_tol: float = 1e-4  # mu must rise by more than this to continue [N]
    refine: int = 0  # halvings of all steps when mu stops rising
    oversample: int = 10  # smoothed samples per greedy step (thesis: ten times)
    platform_step: float | None = None  # d_MP [m]; None: platform_slack x distance / samples
    platform_slack: float = 1.5
    max_platform_step: float = 0.1  # largest platform move between samples [m]
    smoothing: tuple = DEFAULT_LEVELS  # RMS deviations tried [m], None = raw polyline
    cable_clearance: bool = True  # phase 1 also keeps cables (to the way-point) off obstacles and bases
    lattice: bool = True  # fall back to the lattice search when the greedy platform is blocked
    lattice_step: float = 0.04  # lattice spacing of the fallback [m]
    corridor: float = 1.0  # how far the lattice extends around start and goal [m]
    binding: bool = True  # name the binding constraints of every state (capacity_margin)
    sampled_layouts: int = 6  # departure: layouts from the goal search tried when the greedy fails (0: thesis)
    via_spacing: float = 0.5  # departure: via points this far apart [m] when the greedy fails (0: thesis)
    max_combinations: int = 2_000_000  # largest grid product evaluated in one step

    @staticmethod
    def of(options: dict) -> "IterativeOptions":
        known = {f.name for f in fields(IterativeOptions)}
        bad = sorted(set(options) - known)
        if bad:
            raise InputError("plan_iterative", bad[0], f"unknown option; choose from {', '.join(sorted(known))}")
        o = replace(IterativeOptions(), **options)
        for name in ("step", "min_step", "platform_slack", "max_platform_step", "lattice_step", "corridor"):
            v = getattr(o, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise InputError("plan_iterative", name, f"must be a number > 0, got {v!r}")
        if o.min_step > o.step:
            raise InputError("plan_iterative", "min_step", f"must be <= step ({o.step:g}), got {o.min_step:g}")
        if o.platform_step is not None and not (math.isfinite(o.platform_step) and o.platform_step > 0):
            raise InputError("plan_iterative", "platform_step", f"must be > 0 (or None), got {o.platform_step!r}")
        for name in ("max_iterations", "oversample", "max_combinations"):
            if int(getattr(o, name)) < 1:
                raise InputError("plan_iterative", name, f"must be >= 1, got {getattr(o, name)!r}")
        if not (isinstance(o.via_spacing, (int, float)) and math.isfinite(o.via_spacing) and o.via_spacing >= 0):
            raise InputError("plan_iterative", "via_spacing", f"must be a number >= 0 (0: off), got {o.via_spacing!r}")
        if int(o.refine) < 0:
            raise InputError("plan_iterative", "refine", f"must be >= 0, got {o.refine!r}")
        if not (math.isfinite(o.improve_tol) and o.improve_tol >= 0):
            raise InputError("plan_iterative", "improve_tol", f"must be >= 0, got {o.improve_tol!r}")
        levels = tuple(o.smoothing)
        if any(lv is not None and not (math.isfinite(lv) and lv >= 0) for lv in levels):
            raise InputError("plan_iterative", "smoothing", f"levels must be >= 0 or None, got {levels!r}")
        return replace(o, smoothing=levels)


# =======================================================================================
# geometry helpers (vectorised)


def _exits(ra, bases: np.ndarray) -> np.ndarray:
    """Cable exit points (N, m, 3) of base layouts ``bases`` (N, p, 3)."""
    b = bases[:, ra.cable_base, :]  # (N, m, 3)
    c, s = np.cos(b[..., 2]), np.sin(b[..., 2])
    ex, ey, ez = ra.exit_local[:, 0], ra.exit_local[:, 1], ra.exit_local[:, 2]
    out = np.empty(b.shape[:2] + (3,))
    out[..., 0] = b[..., 0] + c * ex - s * ey
    out[..., 1] = b[..., 1] + s * ex + c * ey
    out[..., 2] = ez
    return out


def _anchors(ra, poses: np.ndarray) -> np.ndarray:
    """Cable anchor points (N, m, 3) of platform poses ``poses`` (N, n_pose)."""
    if ra.model_code in (0, 2):  # point models: no rotation
        pos = np.zeros((len(poses), 3))
        if ra.model_code == 0:
            pos[:, 0], pos[:, 2] = poses[:, 0], poses[:, 1]
        else:
            pos[:] = poses[:, :3]
        return pos[:, None, :] + ra.anchor_local[None]
    out = np.empty((len(poses), len(ra.cable_base), 3))
    for q, pose in enumerate(poses):
        pos, R = platform_frame(ra.model_code, np.ascontiguousarray(pose, dtype=float))
        out[q] = pos[None] + ra.anchor_local @ R.T
    return out


def _length_violation(ra, lmin, lmax, poses, bases) -> np.ndarray:
    """Total cable-length violation [m] (N,) (0 where every cable is within its range)."""
    L = np.linalg.norm(_exits(ra, bases) - _anchors(ra, poses), axis=2)
    return np.sum(np.maximum(lmin - L, 0.0) + np.maximum(L - lmax, 0.0), axis=1)


def _min_distance_moving(a0, a1, b0, b1) -> np.ndarray:
    """Least distance between two points moving straight and simultaneously from a0 to a1
    and from b0 to b1 (arrays (..., 2), broadcast)."""
    d0 = a0 - b0
    v = (a1 - b1) - d0
    vv = np.sum(v * v, axis=-1)
    s = np.where(vv > 1e-18, np.clip(-np.sum(d0 * v, axis=-1) / np.where(vv > 1e-18, vv, 1.0), 0.0, 1.0), 0.0)
    return np.linalg.norm(d0 + s[..., None] * v, axis=-1)


def _body_radius(base) -> float:
    return float(base.radius) if base.radius is not None else float(np.max(np.linalg.norm(base.footprint, axis=1)))


class _Margins:
    """Exact capacity margins of batches of configurations with the checker's RWS; with
    ``also`` (the checker of a second payload: the one carried out of a way-point where
    the load changes) the smaller of the two margins."""

    def __init__(self, checker: ValidityChecker, also: ValidityChecker | None = None):
        self.checkers = (checker,) if also is None else (checker, also)
        self.ev = checker.margin_eval
        self.constant = not np.any(checker.robot.platform.com)
        self.evaluations = 0

    def __call__(self, poses: np.ndarray, bases: np.ndarray) -> np.ndarray:
        poses = np.ascontiguousarray(poses, dtype=float)
        bases = np.ascontiguousarray(bases, dtype=float)
        self.evaluations += len(poses) * len(self.checkers)
        out = None
        for chk in self.checkers:
            if self.constant:
                rws = chk.rws(Configuration(poses[0], bases[0]))
                mu = np.asarray(self.ev.batch(poses, bases, rws), dtype=float)
            else:
                mu = np.array([chk.margin(Configuration(p, b)) for p, b in zip(poses, bases)])
            out = mu if out is None else np.minimum(out, mu)
        return out


#: extra inflation [m] of the free floor's obstacles (beyond the collision checker's):
#: FCL's tolerances, and room for the smoothed paths. The free floor is a prefilter: every
#: configuration is checked by the validity checker
FLOOR_EPS = 2e-3
#: how far [m] a base may stand outside its (conservative, polygonised) free floor at the
#: start of a segment: the collision checker accepted it there
START_SLACK = 5e-3


class _Floor:
    """Where each base's centre may be (shapely, prepared), and base-pair distances."""

    def __init__(self, scenario: Scenario):
        robot = scenario.robot
        self.radius = np.array([_body_radius(b) for b in robot.bases])
        cache: dict[float, object] = {}
        self.free = []
        for r in self.radius:
            key = round(float(r), 9)
            if key not in cache:
                g = free_space(scenario, float(r), margin=FLOOR_EPS)
                shapely.prepare(g)
                cache[key] = g
            self.free.append(cache[key])
        p = robot.p
        self.pairs = [(j, k) for j in range(p) for k in range(j + 1, p)]
        self.pair_min = np.array([max(scenario.planning.d_min, self.radius[j] + self.radius[k]) for j, k in self.pairs])

    def steps_free(self, j: int, x0: np.ndarray, x1: np.ndarray) -> np.ndarray:
        """Whether base j's straight steps x0 (2,) -> x1 (c, 2) stay in its free floor."""
        if len(x1) == 0:
            return np.zeros(0, dtype=bool)
        lines = shapely.linestrings(np.stack([np.broadcast_to(x0, x1.shape), x1], axis=1))
        return np.asarray(shapely.covers(self.free[j], lines), dtype=bool)

    def snap(self, j: int, xy: np.ndarray) -> np.ndarray:
        """``xy`` (2,), or the nearest point of base j's free floor when it lies outside it
        by at most START_SLACK (a start the collision checker accepted)."""
        pt = shapely.points(xy)
        if shapely.covers(self.free[j], pt):
            return xy
        if self.free[j].distance(pt) > START_SLACK:
            return xy
        near = shapely.ops.nearest_points(self.free[j], pt)[0]
        return np.array([near.x, near.y])

    def path_free(self, j: int, xy: np.ndarray) -> bool:
        """Whether base j's polyline xy (R, 2) stays in its free floor (its first point
        within START_SLACK of it)."""
        if len(xy) == 1 or np.allclose(xy, xy[0]):
            return bool(shapely.covers(self.free[j], shapely.points(self.snap(j, xy[0]))))
        xy = np.array(xy, dtype=float)
        xy[0] = self.snap(j, xy[0])
        return bool(shapely.covers(self.free[j], shapely.linestrings(xy)))

    def pairs_ok(self, b0: np.ndarray, b1: np.ndarray) -> np.ndarray:
        """Whether every pair of bases keeps its distance while all move straight from
        b0 (..., p, 2) to b1 (..., p, 2) at once: (...,) bool."""
        ok = np.ones(np.broadcast_shapes(b0.shape, b1.shape)[:-2], dtype=bool)
        for (j, k), dmin in zip(self.pairs, self.pair_min):
            ok &= _min_distance_moving(b0[..., j, :], b1[..., j, :], b0[..., k, :], b1[..., k, :]) >= dmin
        return ok


# =======================================================================================
# phase 1: the bases' greedy search (Algorithm 1)


@dataclass
class BaseSearch:
    """Layouts (k, p, 3) of the greedy iterations (the first is the segment's start
    layout), scores (k,) (mu at the way-point, or the length penalty), why it stopped,
    and statistics."""

    layouts: np.ndarray
    scores: np.ndarray
    stop: str
    stats: dict = field(default_factory=dict)


def base_search(checker: ValidityChecker, floor: _Floor, margins: _Margins, target: np.ndarray,
                start_bases: np.ndarray, opts: IterativeOptions, deadline: float = math.inf,
                hit_filter: "_HitFilter | None" = None) -> BaseSearch:
    """Algorithm 1: greedy grid steps of all bases with the platform held at ``target``."""
    robot = checker.robot
    ra = robot.arrays
    lmin, lmax = checker._lmin, checker._lmax
    p = robot.p
    dirs = []
    for b in robot.bases:
        if b.mobility not in GRID:
            raise InputError(robot.source, f"bases.{b.name}.mobility", f"unknown mobility {b.mobility!r}")
        dirs.append(np.array(GRID[b.mobility], dtype=float))
    anchors = _anchors(ra, target[None])  # (1, m, 3): the platform does not move in phase 1

    def hits(bases: np.ndarray) -> np.ndarray:
        # the platform is held at the way-point: its contacts with obstacles do not depend
        # on the bases and are left to the final check
        if hit_filter is None:
            return np.zeros(len(bases))
        return hit_filter.count(np.repeat(target[None], len(bases), axis=0), bases, platform_obstacles=False)

    def score(bases: np.ndarray) -> np.ndarray:
        """mu at the way-point; LENGTH_PENALTY - (length violation [m] + possible contacts)
        for a layout with a cable out of range or possibly touching something."""
        mu = margins(np.repeat(target[None], len(bases), axis=0), bases)
        L = np.linalg.norm(_exits(ra, bases) - anchors, axis=2)
        viol = np.sum(np.maximum(lmin - L, 0.0) + np.maximum(L - lmax, 0.0), axis=1) + hits(bases)
        return np.where(viol > 0, LENGTH_PENALTY - viol, mu)

    def best_clean(bases: np.ndarray) -> tuple[int, float]:
        """(index, mu) of the best layout without length violation or possible contact
        (-1, -inf when none): contacts are counted only down the list ordered by mu."""
        mu = margins(np.repeat(target[None], len(bases), axis=0), bases)
        L = np.linalg.norm(_exits(ra, bases) - anchors, axis=2)
        viol = np.sum(np.maximum(lmin - L, 0.0) + np.maximum(L - lmax, 0.0), axis=1)
        order = np.argsort(-mu, kind="stable")
        order = order[viol[order] == 0]
        for i in range(0, len(order), 64):
            q = order[i: i + 64]
            clean = q[hits(bases[q]) == 0]
            if len(clean):
                return int(clean[0]), float(mu[clean[0]])
        return -1, -math.inf

    cur = np.array(start_bases, dtype=float)
    layouts = [cur.copy()]
    scores = [float(score(cur[None])[0])]
    scale = 1.0
    refinements = 0
    stats = {"combinations": 0, "step_reductions": 0, "blocked_bases": 0, "refinements": 0}
    stop = "mu stopped rising"
    it = 0
    while True:
        if it >= opts.max_iterations:
            stop = f"iteration cap ({opts.max_iterations}) reached"
            break
        if _time.perf_counter() > deadline:
            stop = "time limit reached"
            break
        it += 1
        # per-base options: stay + collision-free grid steps (step reduced while blocked)
        options = []
        for j in range(p):
            opt = [cur[j, :2]]
            if len(dirs[j]):
                d = opts.step * scale
                while True:
                    ang = cur[j, 2] + dirs[j]
                    q = cur[j, :2][None] + d * np.c_[np.cos(ang), np.sin(ang)]
                    ok = floor.steps_free(j, cur[j, :2], q)
                    if ok.any() or d / 2 < opts.min_step * (1 - 1e-9):
                        break
                    d /= 2
                    stats["step_reductions"] += 1
                if not ok.any():
                    stats["blocked_bases"] += 1
                opt.extend(q[ok])
            options.append(np.array(opt))
        sizes = [len(o) for o in options]
        n_comb = int(np.prod(sizes))
        if n_comb > opts.max_combinations:
            raise InputError("plan_iterative", "max_combinations",
                             f"a grid step has {n_comb} combinations (> {opts.max_combinations}); raise the limit")
        idx = np.array(list(itertools.product(*[range(s) for s in sizes])), dtype=np.int64).reshape(n_comb, p)
        cand = np.repeat(cur[None], n_comb, axis=0)
        for j in range(p):
            cand[:, j, :2] = options[j][idx[:, j]]
        ok = floor.pairs_ok(cur[None, :, :2], cand[:, :, :2])
        cand = np.ascontiguousarray(cand[ok])
        stats["combinations"] += len(cand)
        if scores[-1] > 0.5 * LENGTH_PENALTY:  # the layout is clean: only clean ones can beat it
            best, s_best = best_clean(cand)
        else:
            s = score(cand)
            best = int(np.argmax(s))  # the all-stay combination (index 0) is always present
            s_best = float(s[best])
        if best >= 0 and s_best > scores[-1] + opts.improve_tol:
            cur = cand[best].copy()
            layouts.append(cur.copy())
            scores.append(s_best)
            continue
        if refinements < opts.refine:
            refinements += 1
            scale /= 2
            stats["refinements"] = refinements
            it -= 1  # a refinement is not an iteration of the path
            continue
        stop = "mu stopped rising"
        break
    stats["iterations"] = len(layouts) - 1
    return BaseSearch(np.array(layouts), np.array(scores), stop, stats)


def straight_layouts(start_bases: np.ndarray, goal_bases: np.ndarray, step: float) -> np.ndarray:
    """Layouts (k, p, 3) from ``start_bases`` to ``goal_bases`` in straight steps of at
    most ``step`` per base (yaw the short way)."""
    d = np.max(np.linalg.norm(goal_bases[:, :2] - start_bases[:, :2], axis=1), initial=0.0)
    k = max(1, int(math.ceil(d / step))) + 1
    s = np.linspace(0.0, 1.0, k)[:, None, None]
    delta = goal_bases - start_bases
    delta[:, 2] = (delta[:, 2] + np.pi) % (2 * np.pi) - np.pi
    return start_bases[None] + s * delta[None]


# =======================================================================================
# phase 2: the platform's greedy path (Algorithm 2)


def platform_path(checker: ValidityChecker, margins: _Margins, floor_bounds: np.ndarray,
                  start_pose: np.ndarray, target: np.ndarray, bases: np.ndarray, d_mp: float,
                  deadline: float = math.inf):
    """Algorithm 2 over the base samples ``bases`` (R, p, 3) (the first is the start layout).

    Returns ``(True, (poses (R, n), mu (R,)))`` or ``(False, reason)``."""
    robot = checker.robot
    coords = robot.platform.model.pose_coords
    grid = [coords.index(c) for c in ("x", "y") if c in coords]
    if len(grid) == 2:
        ang = np.arange(8) * (np.pi / 4)
        dirs = np.c_[np.cos(ang), np.sin(ang)]
    elif len(grid) == 1:
        dirs = np.array([[1.0], [-1.0]])
    else:
        dirs = np.zeros((0, 0))
    R = len(bases)
    goal_g = target[grid]
    poses = [np.array(start_pose, dtype=float)]
    mus = [checker.margin(Configuration(poses[0], bases[0]))]
    prev = Configuration(poses[0], bases[0])
    lo = floor_bounds[0][: len(grid)] if len(grid) == 2 else floor_bounds[0][:1]
    hi = floor_bounds[1][: len(grid)] if len(grid) == 2 else floor_bounds[1][:1]
    for r in range(1, R):
        if _time.perf_counter() > deadline:
            return False, f"time limit reached at sample {r} of {R - 1}"
        f = r / (R - 1)
        base_pose = start_pose + f * (target - start_pose)  # the non-grid coordinates
        left = R - 1 - r
        if left == 0:
            cands = target[None].copy()
        else:
            cur_g = poses[-1][grid]
            to_goal = goal_g - cur_g
            dist = float(np.linalg.norm(to_goal))
            toward = cur_g + (to_goal / dist * min(d_mp, dist) if dist > 0 else 0.0)
            g = np.vstack([toward[None], cur_g[None], cur_g[None] + d_mp * dirs]) if len(grid) else np.zeros((1, 0))
            reach = np.linalg.norm(g - goal_g[None], axis=1) <= left * d_mp * (1 + 1e-9) + 1e-12
            inside = np.all((g >= lo - 1e-12) & (g <= hi + 1e-12), axis=1)
            g = g[reach & inside]
            if len(g) == 0:
                return False, (f"platform step d_MP = {d_mp:.4g} m cannot reach the way-point in the {left + 1} "
                               f"samples left (sample {r} of {R - 1})")
            cands = np.repeat(base_pose[None], len(g), axis=0)
            cands[:, grid] = g
            # drop duplicates (the step towards the goal can coincide with a grid point)
            _, first = np.unique(np.round(cands, 12), axis=0, return_index=True)
            cands = cands[np.sort(first)]
        B = np.repeat(bases[r][None], len(cands), axis=0)
        mu = margins(cands, B)
        order = np.argsort(-mu, kind="stable")
        why = None
        chosen = None
        for q in order:
            if mu[q] < checker.margin_min:
                if why is None:
                    why = f"best mu {mu[q]:.4g} < margin_min {checker.margin_min:g}"
                break
            cfg = Configuration(cands[q], bases[r])
            if not checker(cfg):
                if why is None:
                    v = checker.explain(cfg)
                    why = f"{v.reason}: {v.detail}" if v.detail else v.reason
                continue
            if not checker.motion(prev, cfg):
                if why is None:
                    why = "the edge from the previous state is invalid at fine resolution"
                continue
            chosen = q
            break
        if chosen is None:
            return False, (f"blocked: no valid platform step at sample {r} of {R - 1} among {len(cands)} "
                           f"candidates ({why})")
        poses.append(cands[chosen].copy())
        mus.append(float(mu[chosen]))
        prev = Configuration(poses[-1], bases[r])
    return True, (np.array(poses), np.array(mus))


class _HitFilter:
    """A vectorised, conservative collision pre-filter for the lattice search: each cable as
    its full segment thickened by its radius, the platform as the sphere of its reach,
    against the obstacles inflated by the clearance exactly as in
    :class:`~planner.collision.world.CollisionWorld` and against the other bases' bodies
    (vertical cylinders of their reach). ``hits(poses, bases)`` is True where something may
    touch; FCL (the validity checker) stays the judge of the path that is kept."""

    def __init__(self, scenario: Scenario):
        from planner.scenario.model import Box

        robot = scenario.robot
        c = float(scenario.planning.clearance)
        self.ra = robot.arrays
        boxes, cyls = [], []
        for o in scenario.obstacles:
            if isinstance(o, Box):
                h = 0.5 * np.asarray(o.size, dtype=float) + c
                boxes.append((float(o.center[0]), float(o.center[1]), float(o.center[2]), *h,
                              math.cos(o.yaw), math.sin(o.yaw)))
            else:
                cyls.append((float(o.center[0]), float(o.center[1]), 0.0, float(o.height) + c, float(o.radius) + c))
        self.cable_r = np.array([0.5 * cb.diameter for cb in robot.cables]) + 1e-6
        pl = robot.platform
        self.platform_r = (float(pl.radius) if pl.size is None else 0.5 * float(np.linalg.norm(pl.size))) + 1e-6
        self.base_r = np.array([_body_radius(b) for b in robot.bases]) + 1e-6
        self.base_h = np.array([float(b.height) for b in robot.bases])
        #: (nb, 8) boxes: centre, half extents grown by the clearance, cos and sin of the yaw;
        #: (nc, 5) cylinders: cx, cy, zlo, zhi, radius grown by the clearance
        self.box_rows = np.array(boxes, dtype=float).reshape(-1, 8)
        self.cyl_rows = np.array(cyls, dtype=float).reshape(-1, 5)
        self.cable_base = np.ascontiguousarray(self.ra.cable_base, dtype=np.int64)

    def hits(self, poses: np.ndarray, bases: np.ndarray) -> np.ndarray:
        """(N,) bool for poses (N, n) and bases (N, p, 3): whether anything may touch."""
        return self.count(poses, bases) > 0

    def count(self, poses: np.ndarray, bases: np.ndarray, platform_obstacles: bool = True) -> np.ndarray:
        """(N,) number of (part, obstacle or base) pairs that may touch (without the
        platform-obstacle pairs when ``platform_obstacles`` is False)."""
        ra = self.ra
        a = np.ascontiguousarray(_exits(ra, bases))  # (N, m, 3)
        b = np.ascontiguousarray(_anchors(ra, poses))
        pos = np.ascontiguousarray(_anchors_origin(ra, poses))  # (N, 3)
        out = np.zeros(len(poses), dtype=np.int64)
        _part_hit_counts(a, b, pos, np.ascontiguousarray(bases, dtype=float), self.cable_r, self.cable_base,
                         self.box_rows, self.cyl_rows, self.base_r, self.base_h, self.platform_r,
                         bool(platform_obstacles), out)
        return out


@njit(cache=True, inline="always")
def _sphere_meets_column(px, py, pz, cx, cy, zlo, zhi, rad, r2) -> bool:
    """Whether the sphere about (px, py, pz) of squared radius r2 meets the vertical
    cylinder of radius ``rad`` about (cx, cy) over [zlo, zhi]."""
    ez = max(max(pz - zhi, zlo - pz), 0.0)
    er = max(math.hypot(px - cx, py - cy) - rad, 0.0)
    return er * er + ez * ez <= r2


@njit(cache=True)
def _part_hit_counts(a, b, pos, bases, cable_r, cable_base, boxes, cyls, base_r, base_h, platform_r,
                     platform_obstacles, out):
    """:meth:`_HitFilter.count` compiled: for each of the N configurations (exits ``a`` and
    anchors ``b`` (N, m, 3), platform origins ``pos`` (N, 3), ``bases`` (N, p, 3)), the
    number of cables (radius ``cable_r``) that may touch each box (``boxes`` (nb, 8): centre,
    half extents, cos and sin of the yaw) and cylinder (``cyls`` (nc, 5): cx, cy, zlo, zhi,
    radius) and the body of each base they do not belong to (vertical cylinders ``base_r``,
    ``base_h``), plus the platform's sphere (``platform_r``) against the obstacles (when
    ``platform_obstacles``) and the bases' bodies; into ``out`` (N,)."""
    N, m = a.shape[0], a.shape[1]
    p = bases.shape[1]
    r2 = platform_r * platform_r
    for q in range(N):
        n = 0
        px, py, pz = pos[q, 0], pos[q, 1], pos[q, 2]
        for o in range(boxes.shape[0]):
            cx, cy, cz, hx, hy, hz, co, si = (boxes[o, 0], boxes[o, 1], boxes[o, 2], boxes[o, 3], boxes[o, 4],
                                              boxes[o, 5], boxes[o, 6], boxes[o, 7])
            for i in range(m):
                if segment_may_hit_box(b[q, i, 0], b[q, i, 1], b[q, i, 2], a[q, i, 0], a[q, i, 1], a[q, i, 2],
                                       cable_r[i], cx, cy, cz, hx, hy, hz, co, si):
                    n += 1
            if platform_obstacles:
                dx, dy = px - cx, py - cy
                ex = max(abs(co * dx + si * dy) - hx, 0.0)
                ey = max(abs(-si * dx + co * dy) - hy, 0.0)
                ez = max(abs(pz - cz) - hz, 0.0)
                if ex * ex + ey * ey + ez * ez <= r2:
                    n += 1
        for o in range(cyls.shape[0]):
            cx, cy, zlo, zhi, rad = cyls[o, 0], cyls[o, 1], cyls[o, 2], cyls[o, 3], cyls[o, 4]
            for i in range(m):
                if segment_hits_cylinder(b[q, i, 0], b[q, i, 1], b[q, i, 2], a[q, i, 0], a[q, i, 1], a[q, i, 2],
                                         cable_r[i], cx, cy, zlo, zhi, rad):
                    n += 1
            if platform_obstacles and _sphere_meets_column(px, py, pz, cx, cy, zlo, zhi, rad, r2):
                n += 1
        for k in range(p):  # other bases' bodies
            cx, cy = bases[q, k, 0], bases[q, k, 1]
            for i in range(m):
                if cable_base[i] != k and segment_hits_cylinder(b[q, i, 0], b[q, i, 1], b[q, i, 2], a[q, i, 0],
                                                                a[q, i, 1], a[q, i, 2], cable_r[i], cx, cy, 0.0,
                                                                base_h[k], base_r[k]):
                    n += 1
            if _sphere_meets_column(px, py, pz, cx, cy, 0.0, base_h[k], base_r[k], r2):
                n += 1
        out[q] = n


def _anchors_origin(ra, poses: np.ndarray) -> np.ndarray:
    """Platform origins (N, 3) of poses (N, n_pose)."""
    if ra.model_code in (0, 1):
        out = np.zeros((len(poses), 3))
        out[:, 0], out[:, 2] = poses[:, 0], poses[:, 1]
        return out
    return np.array(poses[:, :3], dtype=float)


def platform_path_dp(checker: ValidityChecker, margins: _Margins, floor_bounds: np.ndarray,
                     start_pose: np.ndarray, target: np.ndarray, bases: np.ndarray, h: float,
                     corridor: float, hit_filter: _HitFilter | None = None, max_repairs: int = 200,
                     deadline: float = math.inf, info: dict | None = None):
    """Fallback for Algorithm 2 (the module docstring): the platform path over the base
    samples ``bases`` (R, p, 3) that maximises the sum of mu over the samples (minus
    ``DP_MOVE_COST`` per metre travelled) by dynamic programming on a square lattice of
    spacing ``h`` [m] anchored at the start, within ``corridor`` [m] of the start and goal's
    bounding box; the platform moves by at most one lattice cell (king's move) per sample
    and the last sample is the way-point. Admissible nodes have mu >= margin_min, every
    cable in range and pass the conservative collision pre-filter ``hit_filter``; they are
    evaluated lazily, only where the search can reach (one batch per sample). The best path
    is then checked state by state and edge by edge with the validity checker; a failing
    node is excluded and the search repeated from that sample (at most ``max_repairs``
    times).

    Returns ``(True, (poses (R, n), mu (R,)))`` or ``(False, reason)``."""
    robot = checker.robot
    ra = robot.arrays
    coords = robot.platform.model.pose_coords
    grid = [coords.index(c) for c in ("x", "y") if c in coords]
    R = len(bases)
    start_pose = np.asarray(start_pose, dtype=float)
    if not grid or R < 3:
        return False, "no lattice (the platform has no floor coordinates or the segment has fewer than 3 samples)"
    g = len(grid)
    s_g, goal_g = start_pose[grid], target[grid]
    fl_lo = np.asarray(floor_bounds[0], dtype=float)[:g]
    fl_hi = np.asarray(floor_bounds[1], dtype=float)[:g]
    lo = np.maximum(np.minimum(s_g, goal_g) - corridor, fl_lo)
    hi = np.minimum(np.maximum(s_g, goal_g) + corridor, fl_hi)
    imin = np.minimum(np.ceil((lo - s_g) / h - 1e-9).astype(int), 0)
    imax = np.maximum(np.floor((hi - s_g) / h + 1e-9).astype(int), 0)
    axes = [s_g[a] + h * np.arange(imin[a], imax[a] + 1) for a in range(g)]
    shape = tuple(len(ax) for ax in axes) + ((1,) if g == 1 else ())
    mesh = np.meshgrid(*axes, indexing="ij")
    cells = np.stack([m_.ravel() for m_ in mesh], axis=1)  # (C, g)
    C = len(cells)
    i0 = int(np.ravel_multi_index(tuple(-imin) + ((0,) if g == 1 else ()), shape))
    lmin, lmax = checker._lmin, checker._lmax
    # lattice moves (king's moves; staying first, so that ties stay put)
    moves = [(0, 0)] + [(dx, dy) for dx in (-1, 0, 1) for dy in ((-1, 0, 1) if g == 2 else (0,)) if (dx, dy) != (0, 0)]
    move_cost = np.array([DP_MOVE_COST * h * math.hypot(dx, dy) for dx, dy in moves])
    mu = np.full((R, C), np.nan)  # nan: not evaluated; -inf: not admissible
    V = np.full((R, C), -np.inf)
    ptr = np.zeros((R, C), dtype=np.int8)
    V[0, i0] = 0.0
    d_goal = np.linalg.norm(cells - goal_g[None], axis=1)
    last_ok = d_goal <= h * math.sqrt(g) * (1 + 1e-9)
    evaluated = [0]

    def pose_of(r: int, c: np.ndarray) -> np.ndarray:
        P = np.repeat((start_pose + (r / (R - 1)) * (target - start_pose))[None], len(c), axis=0)
        P[:, grid] = cells[c]
        return P

    def evaluate(r: int, need: np.ndarray) -> None:
        c = np.flatnonzero(need & np.isnan(mu[r]))
        if len(c) == 0:
            return
        P = pose_of(r, c)
        B = np.repeat(bases[r][None], len(c), axis=0)
        m_ = margins(P, B)
        ok = m_ >= checker.margin_min
        if ok.any():
            ok[ok] = _length_violation(ra, lmin, lmax, P[ok], B[ok]) == 0
        if hit_filter is not None and ok.any():
            ok[ok] = ~hit_filter.hits(P[ok], B[ok])
        mu[r, c] = np.where(ok, m_, -np.inf)
        evaluated[0] += len(c)

    # the previous sample's values framed by one cell of -inf, so that each king's move is
    # a view of it: out[x, y] = prev[x - dx, y - dy] = pad[x - dx + 1, y - dy + 1]
    pad = np.full((shape[0] + 2, shape[1] + 2), -np.inf)
    stack = np.empty((len(moves),) + shape)

    def forward(r0: int) -> bool:
        for r in range(r0, R - 1):
            if _time.perf_counter() > deadline:
                return False
            pad[1:-1, 1:-1] = V[r - 1].reshape(shape)
            for q, (dx, dy) in enumerate(moves):
                np.subtract(pad[1 - dx:1 - dx + shape[0], 1 - dy:1 - dy + shape[1]], move_cost[q], out=stack[q])
            arg = np.argmax(stack, axis=0).astype(np.int8)  # the first best move: staying wins ties
            best = np.take_along_axis(stack, arg[None].astype(np.intp), axis=0)[0].ravel()
            reach = np.isfinite(best)
            evaluate(r, reach)
            with np.errstate(invalid="ignore"):
                V[r] = np.where(reach & np.isfinite(mu[r]), best + np.nan_to_num(mu[r], nan=-np.inf), -np.inf)
            ptr[r] = arg.ravel()
        return True

    def backtrack():
        cand = np.where(last_ok, V[R - 2], -np.inf)
        c = int(np.argmax(cand))
        if not np.isfinite(cand[c]):
            return None
        path = [c]
        for r in range(R - 2, 1, -1):
            dx, dy = moves[ptr[r, path[-1]]]
            ix = np.unravel_index(path[-1], shape)
            path.append(int(np.ravel_multi_index((ix[0] - dx, ix[1] - dy), shape)))
        path.reverse()  # cells of samples 1 .. R-2
        return path

    if not forward(1):
        return False, "time limit reached in the lattice search"
    mu_goal = checker.margin(Configuration(target, bases[-1]))
    repairs = 0
    while True:
        path = backtrack()
        if path is None:
            return False, (f"blocked: no admissible platform path on the {h:g} m lattice "
                           f"({C} cells, {evaluated[0]} nodes evaluated, {repairs} repairs)")
        poses = [start_pose] + [pose_of(r, np.array([c]))[0] for r, c in zip(range(1, R - 1), path)] + [target]
        prev = Configuration(start_pose, bases[0])
        bad = None
        for r in range(1, R):
            if r % 16 == 0 and _time.perf_counter() > deadline:
                return False, "time limit reached while checking the lattice path"
            cfg = Configuration(poses[r], bases[r])
            if not (checker(cfg) and checker.motion(prev, cfg)):
                bad = r
                break
            prev = cfg
        if bad is None:
            if info is not None:
                info.update(lattice_cells=C, lattice_nodes_evaluated=evaluated[0], lattice_repairs=repairs)
            mus = np.r_[checker.margin(Configuration(start_pose, bases[0])),
                        [mu[r, c] for r, c in zip(range(1, R - 1), path)], mu_goal]
            return True, (np.array(poses), mus)
        repairs += 1
        if repairs > max_repairs:
            return False, f"blocked: lattice path still invalid after {max_repairs} repairs"
        if bad == R - 1:  # the edge into the goal: exclude the cell before it
            last_ok[path[-1]] = False
            continue
        mu[bad, path[bad - 1]] = -np.inf
        if not forward(bad):
            return False, "time limit reached in the lattice search"


# =======================================================================================
# one segment and the whole scenario


@dataclass
class SegmentResult:
    ok: bool
    reason: str
    poses: np.ndarray | None = None  # (R, n)
    bases: np.ndarray | None = None  # (R, p, 3)
    margins: np.ndarray | None = None  # (R,)
    stats: dict = field(default_factory=dict)
    #: the kind of failure (``None`` when ``ok``)
    failure: Failure | None = None


def plan_segment(scenario: Scenario, k: int, start: Configuration, checker: ValidityChecker,
                 opts: IterativeOptions, floor: _Floor | None = None, deadline: float = math.inf,
                 hit_filter: _HitFilter | None = None, after: ValidityChecker | None = None,
                 label: str | None = None) -> SegmentResult:
    """Plan segment ``k`` (to way-point k, 0-based) from ``start`` with Algorithms 1 and 2.
    ``after``: the checker of the payload carried out of the way-point where it changes
    (a pick or a place): the final layout must hold both. When the thesis' base search (one
    payload) ends at a layout that does not hold the load carried out, it is run again on
    the smaller of the two margins (a departure from the thesis, whose Algorithm 1 sees one
    payload; recorded as ``both_payloads_search`` in the segment's statistics). ``label``
    names the goal in reasons (default: way-point k + 1)."""
    t0 = _time.perf_counter()
    robot = scenario.robot
    wp = scenario.waypoints[k]
    label = label or f"way-point {k + 1}"
    floor = floor or _Floor(scenario)
    hit_filter = hit_filter or _HitFilter(scenario)
    margins = _Margins(checker)
    checks0 = checker.checks
    stats: dict = {"segment": k}

    def done(ok: bool, reason: str = "", failure: Failure | None = None, **kw) -> SegmentResult:
        stats["time"] = _time.perf_counter() - t0
        stats["validity_checks"] = checker.checks - checks0
        stats["margin_evaluations"] = margins.evaluations
        if not ok:
            # the time budget is what ended a search that was still going
            failure = Failure.TIME_LIMIT if _time.perf_counter() > deadline else (failure or Failure.OTHER)
        return SegmentResult(ok, reason, stats=stats, failure=failure, **kw)

    target = np.asarray(wp.platform, dtype=float)
    if target.shape != np.asarray(start.platform).shape:
        return done(False, f"{label}: platform pose has {target.size} numbers, the robot's model needs "
                           f"{np.asarray(start.platform).size}")
    v = checker.explain(start)
    if not v.valid:
        return done(False, f"{label}: the segment's start is invalid ({v.reason}: {v.detail}); try a lower margin_min",
                    Failure.INVALID_START)
    start_bases = np.array(start.bases, dtype=float)

    # ---- phase 1
    if wp.bases is not None:
        goal_b = np.array(Configuration.of(robot, target, wp.bases, source=label).bases, dtype=float)
        layouts = straight_layouts(start_bases, goal_b, opts.step)
        search = BaseSearch(layouts, np.full(len(layouts), np.nan), "pinned layout", {"iterations": len(layouts) - 1})
    else:
        hf = hit_filter if opts.cable_clearance else None
        search = base_search(checker, floor, margins, target, start_bases, opts, deadline, hf)
        if after is not None and not search.stop.startswith("time limit") \
                and not after(Configuration(target, search.layouts[-1])):
            # the thesis' search (one payload) ended at a layout that cannot hold the load
            # carried out: search again for the larger of the two payloads' smaller margin
            both = _Margins(checker, after)
            search = base_search(checker, floor, both, target, start_bases, opts, deadline, hf)
            margins.evaluations += both.evaluations
            stats["both_payloads_search"] = True
        layouts = search.layouts
    stats.update(search.stats)
    stats["stop"] = search.stop
    stats["mu_history"] = [float(x) if np.isfinite(x) else None for x in search.scores]
    stats["phase1_time"] = _time.perf_counter() - t0
    if search.stop.startswith("time limit"):
        return done(False, f"{label}: time limit reached in the base search ({len(layouts) - 1} iterations); "
                           "try more time (--time) or an OMPL planner (--planner RRTConnect)", Failure.TIME_LIMIT)
    fail1 = _final_layout_problem(checker, after, target, layouts, search, label)
    if _time.perf_counter() > deadline:
        return done(False, f"{label}: time limit reached after the base search; try more time (--time)",
                    Failure.TIME_LIMIT)
    candidates = [] if fail1 else [(layouts, "greedy" if wp.bases is None else "pinned")]
    if wp.bases is None and opts.sampled_layouts > 0:
        candidates.append((None, "sampled"))  # computed only when needed
    if wp.bases is None and opts.via_spacing > 0:
        candidates.append((None, "via"))
    tried = []  # why the greedy layouts' platform path and each sampled layout failed
    via_failed = ""
    for layouts_c, source in candidates:
        if source == "via":
            res = _via_segments(scenario, k, start, checker, opts, floor, deadline, hit_filter, after, label, stats)
            if res.ok:
                stats["layout_source"] = "via points"
                return done(True, "", poses=res.poses, bases=res.bases, margins=res.margins)
            if res.reason:
                via_failed = res.reason
            if _time.perf_counter() > deadline:
                break
            continue
        if layouts_c is None:
            now = _time.perf_counter()
            # with via points to come, the sampled layouts get a share of the time left
            share = now + SAMPLED_SHARE * (deadline - now) if opts.via_spacing > 0 else deadline
            for n_s, goal_b in enumerate(_sampled_layouts(scenario, k, start, checker, after, opts)):
                if n_s and _time.perf_counter() > share:
                    tried.append(f"sampled layouts stopped after {n_s}: their share of the time is used")
                    break
                routed = routed_layouts(floor, start_bases, goal_b, opts.step)
                if routed is None:
                    tried.append(f"sampled layout {n_s + 1}: a base cannot drive there round the obstacles")
                    continue
                res = _phase2(scenario, start, checker, margins, floor, hit_filter, opts, target, routed,
                              deadline, stats)
                if res.ok:
                    stats["layout_source"] = f"sampled layout {n_s + 1}"
                    return done(True, "", poses=res.poses, bases=res.bases, margins=res.margins)
                tried.append(f"sampled layout {n_s + 1}: {res.reason}")
                if _time.perf_counter() > deadline:
                    break
            continue
        res = _phase2(scenario, start, checker, margins, floor, hit_filter, opts, target, layouts_c, deadline, stats)
        if res.ok:
            stats["layout_source"] = source
            return done(True, "", poses=res.poses, bases=res.bases, margins=res.margins)
        tried.append(res.reason)
    hint = ("; try an OMPL planner (--planner RRTConnect), a lower margin_min, pinning the way-point's layout "
            "(bases) or more time")
    off = [f"--set {name}={value}" for name, value, on in (("via_spacing", 0.5, opts.via_spacing),
                                                           ("sampled_layouts", 6, opts.sampled_layouts)) if not on]
    if off:
        hint += f", or the departures from the thesis ({', '.join(off)})"
    first = fail1 or f"{label}: {tried.pop(0)}"
    more = f"; then {len(tried)} sampled layouts failed too (last: {tried[-1][:200]})" if tried else ""
    if via_failed:
        more += f"; then via points: {via_failed[:300]}"
    kind = Failure.NO_GOAL_LAYOUT if fail1 else Failure.OTHER
    if "time limit" in first + more:
        return done(False, first + more, kind)
    return done(False, first + more + hint, kind)


def via_poses(start_pose: np.ndarray, target: np.ndarray, spacing: float, grid: list[int],
              route: np.ndarray | None = None) -> np.ndarray:
    """Platform poses (n, n_pose) strictly between ``start_pose`` and ``target``, evenly
    spaced along ``route`` (k, 2), a floor polyline [m] from the start's floor coordinates
    ``grid`` to the target's (None: the straight line), at most ``spacing`` [m] apart; the
    other coordinates (z, angles) change linearly along it. Without floor coordinates the
    poses lie on the straight line, ``spacing`` apart in all coordinates. (0, n_pose) when
    the segment is that short."""
    start_pose, target = np.asarray(start_pose, dtype=float), np.asarray(target, dtype=float)
    idx = grid if grid else list(range(len(target)))
    if route is None or not grid:
        route = np.stack([start_pose[idx], target[idx]])
    seg = np.linalg.norm(np.diff(route, axis=0), axis=1)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    n = max(int(math.ceil(cum[-1] / spacing - 1e-9)), 1)
    f = np.arange(1, n) / n
    out = start_pose[None] + f[:, None] * (target - start_pose)[None]
    for c, a in enumerate(idx):
        out[:, a] = np.interp(f * cum[-1], cum, route[:, c])
    return out


def platform_route(scenario: Scenario, start_pose: np.ndarray, target: np.ndarray, grid: list[int]) -> np.ndarray | None:
    """The platform's floor route (k, 2) [m] from ``start_pose`` to ``target`` round the
    obstacles it would hit (those rising above the higher end's height less the platform's
    radius: the lower ones, under a way-point above a table, are left to the checker; :func:`planner.collision.floor_plan.floor_route` in the free floor of a disc of
    the platform's bounding radius), or None (no x-y-z pose, or no such route: the
    straight line is used)."""
    from planner.collision.floor_plan import floor_route

    coords = scenario.robot.platform.model.pose_coords
    if len(grid) != 2 or "z" not in coords:
        return None
    pl = scenario.robot.platform
    r = float(pl.radius) if pl.size is None else 0.5 * float(np.linalg.norm(pl.size))
    z = coords.index("z")
    high = max(float(start_pose[z]), float(target[z])) - r
    free = free_space(scenario, r, margin=FLOOR_EPS, above=high)
    return floor_route(free, np.asarray(start_pose, dtype=float)[grid], np.asarray(target, dtype=float)[grid])


def _via_segments(scenario: Scenario, k: int, start: Configuration, checker: ValidityChecker,
                  opts: IterativeOptions, floor: _Floor, deadline: float, hit_filter: _HitFilter,
                  after: ValidityChecker | None, label: str, stats: dict) -> SegmentResult:
    """Departure from the thesis (module docstring, *via points*): segment k as a chain of
    thesis segments (Algorithms 1 and 2, with the other departures) to platform poses
    :func:`via_poses` ``opts.via_spacing`` apart along :func:`platform_route`, then to the
    way-point itself (which alone must hold ``after``); :func:`_via_chain` plans them.
    Returns the joined poses (R, n), bases (R, p, 3) and margins (R,), or the failing
    piece's reason ('' when the segment is too short to split)."""
    coords = scenario.robot.platform.model.pose_coords
    grid = [coords.index(c) for c in ("x", "y") if c in coords]
    target = np.asarray(scenario.waypoints[k].platform, dtype=float)
    sp = np.asarray(start.platform, dtype=float)
    vias = via_poses(sp, target, float(opts.via_spacing), grid, platform_route(scenario, sp, target, grid))
    if len(vias) == 0:
        return SegmentResult(False, "")
    piece_stats: list[dict] = []
    stats["via_points"] = piece_stats

    def piece(cur: Configuration, goal, last: bool, name: str, sampled: bool) -> SegmentResult:
        sub = replace(scenario, waypoints=scenario.waypoints[:k] + (goal,) + scenario.waypoints[k + 1:])
        o = replace(opts, via_spacing=0.0, sampled_layouts=opts.sampled_layouts if sampled else 0)
        res = plan_segment(sub, k, cur, checker, o, floor, deadline, hit_filter, after if last else None, label=name)
        piece_stats.append(res.stats)
        return res

    res = _via_chain(piece, start, vias, scenario.waypoints[k], grid, float(opts.via_spacing), VIA_HALVINGS,
                     label, deadline)
    if not res.ok:
        why = res.reason.split("; try ")[0]  # the segment's own hint follows
        return SegmentResult(False, f"{len(vias)} via points {opts.via_spacing:g} m apart: {why}")
    return res


#: share of the time left that the sampled layouts of a segment may use before the via
#: points (the rest is theirs)
SAMPLED_SHARE = 0.25
#: how often a via piece that fails is split in half before its sampled layouts are tried
VIA_HALVINGS = 2


def _via_chain(piece, start: Configuration, vias: np.ndarray, goal, grid: list[int], spacing: float,
               halvings: int, label: str, deadline: float) -> SegmentResult:
    """Plan from ``start`` through the platform poses ``vias`` (n, n_pose) to the way-point
    ``goal``, one thesis segment per piece (``piece(cur, waypoint, last, name, sampled)``
    -> SegmentResult). A piece whose greedy search fails is split at its midpoint
    (``halvings`` times, recursively), and only then tried with sampled layouts."""
    from planner.scenario.model import Waypoint

    goals = [Waypoint(platform=v) for v in vias] + [goal]
    cur, parts = start, []
    for i, g in enumerate(goals):
        last = i == len(goals) - 1
        name = label if last else (f"{label}, midway" if len(vias) == 1 else f"{label}, via point {i + 1} of {len(vias)}")
        res = piece(cur, g, last, name, False)
        if not res.ok and halvings > 0 and "time limit" not in res.reason:
            mid = via_poses(np.asarray(cur.platform, dtype=float), np.asarray(g.platform, dtype=float),
                            0.5 * spacing, grid)
            if len(mid):
                res = _via_chain(piece, cur, mid, g if last else Waypoint(platform=g.platform), grid,
                                 0.5 * spacing, halvings - 1, name, deadline)
        if not res.ok and "time limit" not in res.reason:
            res = piece(cur, g, last, name, True)
        if not res.ok:
            return res
        parts.append(res)
        cur = Configuration(res.poses[-1], res.bases[-1])
    return SegmentResult(True, "", poses=np.concatenate([parts[0].poses] + [r.poses[1:] for r in parts[1:]]),
                         bases=np.concatenate([parts[0].bases] + [r.bases[1:] for r in parts[1:]]),
                         margins=np.concatenate([parts[0].margins] + [r.margins[1:] for r in parts[1:]]))


def _final_layout_problem(checker, after, target, layouts, search, label) -> str:
    """Why the base search's last layout cannot serve the way-point ('' when it can)."""
    final = Configuration(target, layouts[-1])
    v = checker.explain(final)
    if v.valid and after is not None:
        v = after.explain(final)
        if not v.valid:
            return (f"{label}: no valid layout: the base search ended ({search.stop}) at a layout that "
                    f"holds the {checker.payload:g} kg carried in but not the {after.payload:g} kg "
                    f"carried out ({v.reason}: {v.detail})")
    if v.valid:
        return ""
    it = len(layouts) - 1
    cause = search.stop
    if search.stats.get("blocked_bases") and search.stop == "mu stopped rising":
        cause = f"mu stopped rising, {search.stats['blocked_bases']} blocked base steps"
    if v.reason == "margin":
        binding = v.detail.split("(binding ")[-1].rstrip(")") if "(binding " in v.detail else ""
        why = f"mu = {v.margin:.4g} < margin_min {checker.margin_min:g}" + (f", binding {binding}" if binding else "")
    else:
        why = f"{v.reason}: {v.detail}"
    return (f"{label}: no valid layout: the greedy base search ended ({cause}, {it} iterations) "
            f"at a layout invalid with the platform at the way-point ({why})")


def routed_layouts(floor: "_Floor", start_bases: np.ndarray, goal_bases: np.ndarray, step: float) -> np.ndarray | None:
    """Layouts (k, p, 3) from ``start_bases`` to ``goal_bases`` (p, 3), each base along its
    shortest route round the obstacles in its free floor
    (:func:`planner.collision.floor_plan.floor_route`), all bases at the same fraction of
    their routes, at most ``step`` [m] apart per base; yaw the short way. None when a base
    cannot get there."""
    from planner.collision.floor_plan import floor_route

    routes = []
    for j in range(len(start_bases)):
        r = floor_route(floor.free[j], floor.snap(j, start_bases[j, :2]), goal_bases[j, :2])
        if r is None:
            return None
        r = np.concatenate([start_bases[j:j + 1, :2], r[1:]])
        routes.append(r)
    lengths = [float(np.sum(np.linalg.norm(np.diff(r, axis=0), axis=1))) for r in routes]
    k = max(1, int(math.ceil(max(lengths, default=0.0) / step))) + 1
    f = np.linspace(0.0, 1.0, k)
    out = np.empty((k, len(start_bases), 3))
    for j, (r, L) in enumerate(zip(routes, lengths)):
        if L <= 0.0:
            out[:, j, :2] = r[0]
        else:
            cum = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(r, axis=0), axis=1))]) / L
            out[:, j, 0] = np.interp(f, cum, r[:, 0])
            out[:, j, 1] = np.interp(f, cum, r[:, 1])
    dyaw = (goal_bases[:, 2] - start_bases[:, 2] + np.pi) % (2 * np.pi) - np.pi
    out[:, :, 2] = start_bases[None, :, 2] + f[:, None] * dyaw[None]
    return out


def _sampled_layouts(scenario: Scenario, k: int, start: Configuration, checker: ValidityChecker,
                     after: ValidityChecker | None, opts: "IterativeOptions"):
    """Departure from the thesis: valid layouts (p, 3) for way-point k (both payloads) from
    the OMPL planners' goal search (:func:`planner.planning.goals.goal_vectors`, seeded by
    k), nearest the start layout first (the largest base travel), at most
    ``opts.sampled_layouts``."""
    from planner.planning.goals import NoValidLayout, goal_vectors
    from planner.planning.state_space import StateSpaceMap

    problem = PlanningProblem.of(scenario, k, start, payload=checker.payload)
    smap = StateSpaceMap(scenario, start=start)
    try:
        pool = goal_vectors(problem, smap, checker, np.random.default_rng(k), after=after)
    except NoValidLayout:
        return
    sb = np.asarray(start.bases, dtype=float)
    layouts = [np.array(smap.vector_to_config(v).bases, dtype=float) for v in pool]
    layouts.sort(key=lambda b: float(np.max(np.linalg.norm(b[:, :2] - sb[:, :2], axis=1))))
    yield from layouts[: int(opts.sampled_layouts)]


def _phase2(scenario: Scenario, start: Configuration, checker: ValidityChecker, margins, floor, hit_filter,
            opts: "IterativeOptions", target: np.ndarray, layouts: np.ndarray, deadline: float,
            stats: dict) -> SegmentResult:
    """Smoothing and the platform path (Algorithm 2) over the base layouts ``layouts``
    (n_it, p, 3) from the start layout to the way-point's."""
    robot = scenario.robot
    t1 = _time.perf_counter()
    n_it = len(layouts)
    dist_all = float(np.linalg.norm(target - np.asarray(start.platform)))
    coords = robot.platform.model.pose_coords
    grid = [coords.index(c) for c in ("x", "y") if c in coords]
    dist_g = float(np.linalg.norm(target[grid] - np.asarray(start.platform)[grid])) if grid else 0.0
    oversample = int(opts.oversample)
    if n_it > 1:
        need = int(math.ceil(dist_all / opts.max_platform_step))
        oversample = max(oversample, int(math.ceil(need / (n_it - 1))))
        R = sample_count(n_it, oversample)
    else:
        R = max(2, int(math.ceil(dist_all / opts.max_platform_step)) + 1)
    d_mp = float(opts.platform_step) if opts.platform_step is not None else max(
        opts.platform_slack * dist_g / max(R - 1, 1), 0.005)
    stats.update({"samples": R, "oversample": oversample, "platform_step": d_mp})
    yaw = np.linspace(0.0, 1.0, R)[:, None] * _wrap(layouts[-1, :, 2] - layouts[0, :, 2])[None] + layouts[0, :, 2][None]
    p = robot.p
    fb = np.asarray(scenario.floor, dtype=float)
    dp_info: dict = {}

    def accept(flat: np.ndarray):
        xy = flat.reshape(len(flat), p, 2)
        for j in range(p):
            if not floor.path_free(j, xy[:, j]):
                return False, f"base {robot.bases[j].name} leaves the free floor"
        if not np.all(floor.pairs_ok(xy[:-1], xy[1:])):
            return False, "two bases come too close"
        B = np.concatenate([xy, yaw[:, :, None]], axis=2)
        B[0] = layouts[0]
        B[-1] = layouts[-1]
        sp = np.asarray(start.platform, dtype=float)
        ok, val = platform_path(checker, margins, fb, sp, target, B, d_mp, deadline)
        if ok:
            return True, (B, *val, "greedy")
        if not opts.lattice:
            return False, val
        ok2, val2 = platform_path_dp(checker, margins, fb, sp, target, B, opts.lattice_step, opts.corridor,
                                     hit_filter, deadline=deadline, info=dp_info)
        if ok2:
            return True, (B, *val2, "lattice")
        return False, f"greedy: {val}; lattice: {val2}"

    if n_it == 1:
        sm = smooth_until_valid(layouts[:, :, :2].reshape(1, 2 * p), R, accept, (None,), p)
    else:
        sm = smooth_until_valid(layouts[:, :, :2].reshape(n_it, 2 * p), R, accept, opts.smoothing, p)
    stats["smoothing_level"] = sm.level
    stats["smoothing_raw"] = sm.raw
    stats["smoothing_rejected"] = [[lv, why] for lv, why in sm.rejected]
    stats["phase2_time"] = _time.perf_counter() - t1
    if not sm.ok:
        whys = "; ".join(f"{'raw' if lv is None else f'level {lv:g} m'}: {why}" for lv, why in sm.rejected)
        lead = "time limit reached" if "time limit" in whys else "blocked"
        return SegmentResult(False, f"{lead}: no valid platform path over the smoothed base paths ({whys})")
    B, poses, mus, how = sm.value
    stats["platform_search"] = how
    if how == "lattice":
        stats.update(dp_info)
    return SegmentResult(True, "", poses=poses, bases=B, margins=mus)


def _wrap(a):
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


def plan_iterative(scenario: Scenario, seed: int | None = None, time_limit: float | None = None,
                   options: IterativeOptions | None = None, **named) -> Path:
    """Plan ``scenario`` way-point by way-point with the iterative planner (module
    docstring). ``time_limit`` [s] bounds the whole run (None: only the iteration caps);
    ``options`` an :class:`IterativeOptions` record (what the planner registry passes) or,
    for direct calls, its fields by name (``named``). ``seed`` is recorded only (the planner is
    deterministic)."""
    if options is not None and named:
        raise TypeError("plan_iterative takes an IterativeOptions record or its fields by name, not both")
    opts = options if options is not None else IterativeOptions.of(named)
    if time_limit is not None and not (math.isfinite(time_limit) and time_limit > 0):
        raise InputError("time", "", f"must be > 0 s, got {time_limit}")
    # the clock starts after the kernels are compiled or loaded (the margin, single and
    # batched, and the checker's state and edge checks): a one-time cost of the process,
    # not planning
    evaluator(scenario.robot).warm_up()
    warm = ValidityChecker(scenario, scenario.payloads()[0])
    warm(scenario.start)
    warm.motion(scenario.start, scenario.start)
    warm.world.check(scenario.start)
    t0 = _time.perf_counter()
    deadline = t0 + time_limit if time_limit is not None else math.inf
    robot = scenario.robot
    floor = _Floor(scenario)
    hit_filter = _HitFilter(scenario)
    payloads = scenario.payloads()
    n = len(scenario.waypoints)
    start = scenario.start
    states: list[PathState] = []
    seg_stats: list[dict] = []
    checkers: dict[int, ValidityChecker] = {}
    base = dict(robot=robot.name, scenario=scenario.name, planner=PLANNER_NAME, seed=seed, objective="margin")

    def finish(status: str, reason: str = "", failure: Failure | None = None, **extra) -> Path:
        if opts.binding:
            for s in states:
                s.binding = checkers[s.segment].binding(s.config)
        total = {key: sum(st.get(key, 0) for st in seg_stats)
                 for key in ("iterations", "combinations", "validity_checks", "margin_evaluations", "step_reductions")}
        return Path(planning_time=_time.perf_counter() - t0, status=status, reason=reason, states=states,
                    extra={"segments": seg_stats, "options": _jsonable(opts), **total, **extra},
                    failure="" if failure is None else failure.value, **base)

    for k in range(n):
        checker = checkers[k] = ValidityChecker(scenario, payloads[k])
        goal_payloads = PlanningProblem.of(scenario, k, start, payload=payloads[k]).goal_payloads
        after = None if len(goal_payloads) == 1 else checker.with_payload(goal_payloads[1])
        res = plan_segment(scenario, k, start, checker, opts, floor, deadline, hit_filter, after)
        seg_stats.append(res.stats)
        if not res.ok:
            return finish("failed", f"segment {k + 1} of {n}: {res.reason}", res.failure or Failure.OTHER,
                          failed_segment=k)
        for r in range(len(res.poses)):
            if r == 0 and states:
                continue  # the segment starts where the last one ended
            states.append(PathState(res.poses[r], res.bases[r], float(res.margins[r]), "", k))
        res.stats["min_margin"] = float(np.min(res.margins))
        start = Configuration(res.poses[-1], res.bases[-1])
    return finish("exact")


def _jsonable(opts: IterativeOptions) -> dict:
    return {f.name: (list(getattr(opts, f.name)) if isinstance(getattr(opts, f.name), tuple) else getattr(opts, f.name))
            for f in fields(opts)}
