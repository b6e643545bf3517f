"""Sampling-based planning of one segment with OMPL.

``plan(problem, planner_name, time, seed, objective)`` -> :class:`Path`.

* State space: :class:`StateSpaceMap` (flat RealVector for MoPICK, compound otherwise).
* Validity: the segment's :class:`ValidityChecker` (collision, cable lengths, capacity
  margin >= margin_min with the segment's payload), states checked through
  :class:`CompiledCheck` (one compiled call per state); edges: a ``MotionValidator`` subclass
  calling ``ValidityChecker.motion`` once per edge (the whole edge sampled in one call).
* Goal: :class:`WaypointGoal` (platform at the way-point, a pool of valid base layouts).
* Determinism: ``ompl.util.RNG.setSeed(seed)`` before any OMPL object of the run is made
  (every sampler and planner RNG then draws its seed from it), the layout search uses
  ``numpy.random.default_rng(seed)``, and the simplification uses a fixed number of
  steps (no time budget). Planners that stop at the first exact solution (RRTConnect, RRT,
  KPIECE, ...) are then deterministic; asymptotically optimal planners run until the time
  limit, so their result depends on the machine's speed.
* Simplification: ``reduceVertices`` + ``partialShortcutPath`` + ``collapseCloseVertices``
  with fixed step counts, then every state and edge of the simplified path is checked
  again with the checker; if any fails the unsimplified path is kept.
* Objectives: ``length`` (PathLengthOptimizationObjective), ``margin``
  (:class:`MarginObjective`: the path integral of mu_ref / mu, low margins cost more),
  ``both`` (their sum through MultiOptimizationObjective). Only the optimizing planners
  use it; every planner's path reports its cost under it.
* Measurements in the segment's ``extra`` (what a benchmark reports as OMPL's run
  columns): ``graph_states`` / ``graph_motions`` (vertices and edges of the planner data
  after solving), ``approximate`` (OMPL found only an approximate solution),
  ``raw_platform_length`` [m] (the platform's polyline length before simplification),
  ``simplify_time`` [s], ``cost_<objective>`` and, for the anytime planners of
  :data:`ANYTIME`, ``progress``: [[t, best cost], ...] with t [s] on the segment's planning
  clock, the cost of the best exact solution so far under the objective, sampled about
  :data:`PROGRESS_SAMPLES` times per segment (their solve runs in that many chunks: OMPL's
  planners continue from their tree when solve is called again).
"""

from __future__ import annotations

import subprocess
import threading
import time as _time

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from planner.errors import InputError
from planner.kernels import compile_margin_in_background, wait_for, wait_for_margin
from planner.planning.compiled_check import CompiledCheck
from planner.planning.failure import Failure
from planner.planning.goals import NoValidLayout, WaypointGoal, goal_vectors
from planner.planning.path_check import segment_failure
from planner.planning.path import Path, PathState
from planner.planning.problem import PlanningProblem
from planner.planning.state_space import StateSpaceMap
from planner.planning.validity import ValidityChecker, warm_config_parts
from planner.wrench.capacity_margin import capacity_margin

PLANNERS = ("PRM", "PRMstar", "RRT", "RRTConnect", "RRTstar", "InformedRRTstar", "SORRTstar", "AORRTC", "BITstar",
            "FMT", "BFMT", "KPIECE1", "BKPIECE1", "LBKPIECE1")
#: planners that need an informed sampler (RealVector, SE2, SE3, Dubins or ReedsShepp spaces only)
INFORMED = ("InformedRRTstar", "SORRTstar", "AORRTC", "BITstar")
#: planners that need a default projection (only the flat RealVector space has one here)
PROJECTION = ("KPIECE1", "BKPIECE1", "LBKPIECE1")
OBJECTIVES = ("length", "margin", "both")
#: asymptotically optimal planners whose best cost improves over time (progress recorded)
ANYTIME = ("RRTstar", "InformedRRTstar", "SORRTstar", "AORRTC", "BITstar")
#: progress samples per segment of an anytime planner
PROGRESS_SAMPLES = 20
#: planner range (longest edge) [state-space distance, ~m]: OMPL's default (a fifth of the
#: space's extent, ~3.5 here) gives long edges that mostly fail; 1.0 made RRTConnect ~30x
#: faster on mopick_test
DEFAULT_RANGE = 1.0

ou.setLogLevel(ou.LOG_WARN)


class PlannerUnsupported(InputError):
    """The planner cannot run on this problem's state space."""

    def __init__(self, planner: str, problem: str):
        super().__init__(f"planner {planner}", "", problem)


def planner_class(name: str):
    if name not in PLANNERS:
        close = [p for p in PLANNERS if p.lower() == str(name).lower()]
        hint = f" (did you mean {close[0]}?)" if close else ""
        raise InputError("planner", "", f"unknown planner {name!r}{hint}; choose from {', '.join(PLANNERS)}")
    return getattr(og, name)


def check_supported(name: str, smap: StateSpaceMap) -> None:
    planner_class(name)
    if smap.is_compound and name in INFORMED:
        raise PlannerUnsupported(name, f"needs an informed sampler, which OMPL offers only for RealVector, SE2, SE3, "
                                 f"Dubins and ReedsShepp spaces; this robot's space is a compound space "
                                 f"({smap.describe()}). Use RRTstar, PRMstar, FMT or BFMT, or hold the base yaws "
                                 f"(hold_symmetric_yaw) so the space is flat")
    if smap.is_compound and name in PROJECTION:
        raise PlannerUnsupported(name, f"needs a default projection, which this compound space has not "
                                 f"({smap.describe()}); use RRTConnect, RRT or PRM")


def seed_ompl(seed: int) -> None:
    """Seed OMPL's global seed generator (quietly: OMPL logs an error when RNGs already
    exist, but every RNG of a run is created afterwards, so runs stay deterministic)."""
    level = ou.getLogLevel()
    ou.setLogLevel(ou.LOG_NONE)
    try:
        ou.RNG.setSeed(int(seed) if int(seed) > 0 else 1)
    finally:
        ou.setLogLevel(level)


#: planners whose solve() runs a second C++ thread that calls back into Python (PRM's
#: solution checker adds goal milestones and connects them): see :func:`threaded_termination`
THREADED = ("PRM", "PRMstar")


def threaded_termination(budget: float) -> ob.PlannerTerminationCondition:
    """A termination condition (``budget`` [s]) that lets PRM's solution thread finish.

    OMPL 2's bindings hold the GIL through ``solve``. PRM's solution-checking thread
    needs it for every Python callback and gets it whenever the planning thread runs
    Python code, but once time is up the planning thread joins that thread inside C++,
    still holding the GIL: if the solution thread is waiting for it at that moment, both
    wait forever. Here the planning thread, on seeing the time up, first sleeps (releasing
    the GIL) until the solution thread has seen it too, then returns True; the solution
    thread leaves its loop without calling Python again, so the join returns."""
    main = threading.get_ident()
    t_end = _time.perf_counter() + float(budget)
    seen = [False]

    def done() -> bool:
        if _time.perf_counter() < t_end:
            return False
        if threading.get_ident() != main:
            seen[0] = True
            return True
        wait_end = _time.perf_counter() + 1.0  # the solution thread may have ended on its own
        while not seen[0] and _time.perf_counter() < wait_end:
            _time.sleep(0.0005)
        return True

    return ob.PlannerTerminationCondition(done)


class EdgeValidator(ob.MotionValidator):
    """One Python call per edge: ``ValidityChecker.motion`` samples the whole edge.
    ``lock`` (a ``threading.Lock`` or None) serialises calls from planners that check
    from two threads (the collision world moves shared FCL objects)."""

    def __init__(self, si, smap: StateSpaceMap, checker: ValidityChecker, lock=None):
        super().__init__(si)
        self.smap, self.checker, self.lock = smap, checker, lock
        self.edges = 0

    def checkMotion(self, s1, s2) -> bool:
        if self.lock is not None:
            with self.lock:
                return self._check(s1, s2)
        return self._check(s1, s2)

    def _check(self, s1, s2) -> bool:
        self.edges += 1
        v1, v2 = self.smap.vector(s1), self.smap.vector(s2)
        if not (self.smap.in_bounds(v2)):
            return False
        return self.checker.motion(self.smap.vector_to_config(v1), self.smap.vector_to_config(v2))


class MarginObjective(ob.OptimizationObjective):
    """Path integral of ``mu_ref / max(mu, eps)``: 1 per metre at the reference margin,
    more where the capacity margin mu is low. ``stateCost`` and ``motionCost`` are Python
    overrides called from C++ (a StateCostIntegralObjective subclass would be ignored)."""

    def __init__(self, si, smap: StateSpaceMap, checker: ValidityChecker, mu_ref: float):
        super().__init__(si)
        self.si_, self.smap, self.checker = si, smap, checker
        self.mu_ref = max(float(mu_ref), 1e-3)
        self.eps = 1e-3 * self.mu_ref
        self.setCostThreshold(ob.Cost(0.0))

    def _c(self, s) -> float:
        mu = self.checker.margin(self.smap.to_config(s))
        return self.mu_ref / max(mu, self.eps)

    def stateCost(self, s):
        return ob.Cost(self._c(s))

    def motionCost(self, s1, s2):
        return ob.Cost(0.5 * (self._c(s1) + self._c(s2)) * self.si_.distance(s1, s2))


def make_objective(kind: str, si, smap, checker, mu_ref: float):
    if kind not in OBJECTIVES:
        raise InputError("objective", "", f"unknown objective {kind!r}; choose from {', '.join(OBJECTIVES)}")
    length = ob.PathLengthOptimizationObjective(si)
    if kind == "length":
        return length, [length]
    margin = MarginObjective(si, smap, checker, mu_ref)
    if kind == "margin":
        return margin, [margin]
    multi = ob.MultiOptimizationObjective(si)
    multi.addObjective(length, 1.0)
    multi.addObjective(margin, 1.0)
    return multi, [length, margin, multi]


def warm_up(smap: StateSpaceMap, checker: ValidityChecker, compiled: CompiledCheck,
            helper: subprocess.Popen | None = None) -> None:
    """Run every compiled kernel of the checks once (at the start configuration), so the
    first run in a process compiles or loads them before the planning clock starts.
    ``helper``: a :func:`~planner.kernels.compile_margin_in_background` process compiling
    the margin kernel meanwhile (None: none runs)."""
    checks = checker.checks
    v = smap.config_to_vector(smap.start, check=False)
    c = smap.vector_to_config(v)
    if helper is not None:
        # on a cold cache: what needs no margin kernel first, while the helper compiles it;
        # the collision kernel first of all, which the helper's second stage waits for
        warm_config_parts(np.array(c.platform, dtype=float), np.array(c.bases, dtype=float), checker.kernel_args)
        checker.world.check(c)
        capacity_margin(checker.robot, c, checker.rws(c))
        wait_for_margin(helper)
        compiled.vector(v)
        wait_for(helper)  # its second stage: the edge checks' kernel
    compiled.vector(v)
    checker.motion(c, c)
    checker.margin(c)
    checker.binding(c)
    checker.checks = checks


def graph_size(si, planner) -> dict[str, int]:
    """``graph_states`` and ``graph_motions``: vertices and edges of the planner's data
    (its tree or roadmap) after solving, as OMPL's benchmark reports them."""
    pd = ob.PlannerData(si)
    planner.getPlannerData(pd)
    return {"graph_states": int(pd.numVertices()), "graph_motions": int(pd.numEdges())}


def platform_length(configs, pose_coords) -> float:
    """Polyline length [m] of the platform's linear coordinates over ``configs``."""
    from planner.planning.path import LINEAR

    lin = [k for k, c in enumerate(pose_coords) if c in LINEAR]
    P = np.array([np.asarray(c.platform, dtype=float)[lin] for c in configs])
    return float(np.linalg.norm(np.diff(P, axis=0), axis=1).sum()) if len(P) > 1 else 0.0


def _solve_in_chunks(ss, objective, budget: float, t_start: float, progress: list) -> ob.PlannerStatus:
    """Solve for ``budget`` [s] in :data:`PROGRESS_SAMPLES` chunks, appending [t, best
    cost] (t on the clock started at ``t_start``) after every chunk with an exact
    solution."""
    t_end = _time.perf_counter() + float(budget)
    chunk = max(float(budget) / PROGRESS_SAMPLES, 0.02)
    status = None
    while True:
        left = t_end - _time.perf_counter()
        if left <= 1e-4:
            break
        status = ss.solve(min(chunk, left))
        if ss.haveExactSolutionPath():
            cost = ss.getProblemDefinition().getSolutionPath().cost(objective)
            progress.append([_time.perf_counter() - t_start, float(cost.value())])
            if objective.isSatisfied(cost):  # the planner would return at once from now on
                break
    return status if status is not None else ss.solve(1e-3)


def plan(problem: PlanningProblem, planner_name: str = "RRTConnect", time: float | None = None,
         seed: int | None = None, objective: str = "length", simplify: bool = True,
         hold_symmetric_yaw: bool = True, flat: bool = True, range_: float | None = DEFAULT_RANGE,
         checker: ValidityChecker | None = None, relative: bool = True, num_samples: int | None = None) -> Path:
    """Plan one segment; a failure comes back as a Path with ``status='failed'`` and the
    reason. ``num_samples`` sets the batch size of the planners that sample one batch
    first (FMT, BFMT; OMPL's default 1000). Unknown planner or objective names and planners that cannot run on the space
    raise :class:`InputError` (``PlannerUnsupported``)."""
    sc = problem.scenario
    robot = sc.robot
    t_budget = float(sc.planning.time if time is None else time)
    if not t_budget > 0:
        raise InputError("time", "", f"must be > 0 s, got {t_budget}")
    planner_class(planner_name)
    if objective not in OBJECTIVES:
        raise InputError("objective", "", f"unknown objective {objective!r}; choose from {', '.join(OBJECTIVES)}")
    if planner_name in THREADED and objective != "length":
        raise PlannerUnsupported(planner_name, f"the {objective!r} objective is evaluated in Python, and {planner_name} "
                                 "evaluates costs in a second thread while holding its roadmap lock, which deadlocks "
                                 "with OMPL 2's Python bindings; use objective 'length', or RRTstar / FMT / BITstar "
                                 "for the margin objective")
    if seed is None:
        seed = int(np.random.SeedSequence().entropy % (2 ** 31 - 1)) + 1
    seed = int(seed)
    t_setup = _time.perf_counter()
    seed_ompl(seed + 7919 * problem.segment)
    rng = np.random.default_rng([seed, problem.segment])

    # on a cold cache, a second process starts compiling the margin kernel at once
    helper = compile_margin_in_background()
    smap = StateSpaceMap(sc, start=problem.start, hold_symmetric_yaw=hold_symmetric_yaw, flat=flat,
                         relative=relative)
    check_supported(planner_name, smap)
    checker = checker or ValidityChecker(sc, problem.payload, problem.margin_min)
    compiled = CompiledCheck(smap, checker)
    warm_up(smap, checker, compiled, helper)
    # the planning clock starts here: compiling (or loading) the kernels is a one-time
    # cost of the process, not planning, and must not eat the time budget
    t_start = _time.perf_counter()
    setup_time = t_start - t_setup
    base = dict(robot=robot.name, scenario=sc.name, planner=planner_name, seed=seed, objective=objective)

    def failed(kind: Failure, reason: str, **extra) -> Path:
        return Path(planning_time=_time.perf_counter() - t_start, status="failed", reason=reason,
                    extra={"segment": problem.segment, **extra}, failure=kind.value, **base)

    start_v = smap.config_to_vector(problem.start)
    if not smap.in_bounds(start_v):
        return failed(Failure.INVALID_START, f"segment to {problem.waypoint_label}: start lies outside the planning bounds; "
                      "check the start (or the previous way-point's layout) against the floor bounds")
    verdict = checker.explain(smap.vector_to_config(start_v))
    if not verdict.valid:
        return failed(Failure.INVALID_START, f"segment to {problem.waypoint_label}: start configuration is invalid ({verdict.reason}: "
                      f"{verdict.detail}); try a lower margin_min (--margin-min) or move the start")
    payloads = problem.goal_payloads
    after = None if len(payloads) == 1 else checker.with_payload(payloads[1])
    try:
        pool = goal_vectors(problem, smap, checker, rng, after=after)
    except NoValidLayout as exc:
        return failed(Failure.NO_GOAL_LAYOUT, str(exc))
    t_goal = _time.perf_counter() - t_start

    ss = og.SimpleSetup(smap.space)
    si = ss.getSpaceInformation()
    checks = [0]
    lock = threading.Lock() if planner_name in THREADED else None

    def valid(s) -> bool:
        checks[0] += 1
        return compiled.vector(smap.vector(s))

    def valid_locked(s) -> bool:
        with lock:
            return valid(s)

    ss.setStateValidityChecker(valid if lock is None else valid_locked)
    mv = EdgeValidator(si, smap, checker, lock)
    si.setMotionValidator(mv)
    obj, objs = make_objective(objective, si, smap, checker, verdict.margin)
    ss.setOptimizationObjective(obj)
    st = smap.alloc()
    smap.set_vector(st, start_v)
    ss.setStartState(st)
    if planner_name in THREADED:
        # PRM's solution thread must not call Python while it holds PRM's graph mutex:
        # a C++ goal (one layout of the pool) keeps its goal handling in C++
        goal = ob.GoalState(si)
        gs = smap.alloc()
        smap.set_vector(gs, pool[0])
        goal.setState(gs)
        goal.setThreshold(1e-9)
    else:
        goal = WaypointGoal(si, smap, problem.goal.platform, pool, after=after)
    ss.setGoal(goal)
    pl = planner_class(planner_name)(si)
    if range_ is not None and hasattr(pl, "setRange"):
        pl.setRange(float(range_))
    if num_samples is not None and hasattr(pl, "setNumSamples"):
        pl.setNumSamples(int(num_samples))
    ss.setPlanner(pl)
    checks0 = checker.checks
    remaining = max(t_budget - t_goal, 0.05)
    progress: list[list[float]] = []
    try:
        if planner_name in ANYTIME:
            status = _solve_in_chunks(ss, obj, remaining, t_start, progress)
        else:
            status = ss.solve(threaded_termination(remaining) if planner_name in THREADED else remaining)
    except RuntimeError as exc:
        msg = str(exc)
        if "only supports" in msg or "projection" in msg.lower():
            raise PlannerUnsupported(planner_name, msg) from None
        return failed(Failure.PLANNER_ERROR, f"segment to {problem.waypoint_label}: {planner_name} raised: {msg}; try another planner "
                      "(--planner RRTConnect)")
    t_solve = _time.perf_counter() - t_start - t_goal
    stats = {"segment": problem.segment, "setup_time": setup_time, "goal_layouts": len(pool), "layout_search_time": t_goal,
             "solve_time": t_solve, "state_checks": checks[0], "edges_checked": mv.edges,
             "full_checks": checker.checks - checks0, "space": smap.describe()}
    stats["checks_per_second"] = stats["full_checks"] / max(t_solve, 1e-9)
    stats.update(graph_size(si, pl))
    stats["approximate"] = bool(ss.haveSolutionPath() and not ss.haveExactSolutionPath())
    if planner_name in ANYTIME:
        stats["progress"] = progress
    if not ss.haveExactSolutionPath():
        return failed(Failure.TIME_LIMIT, f"segment to {problem.waypoint_label}: {planner_name} found no path in {t_budget:g} s "
                      f"({status.asString()}); try more time (--time {2 * t_budget:g}), another planner (RRTConnect, "
                      "BITstar, hybrid) or a lower margin_min (--margin-min)", **stats)
    path = ss.getSolutionPath()
    raw = [smap.vector(s) for s in path.getStates()]
    raw_cfgs = [smap.vector_to_config(v) for v in raw]
    stats["raw_states"] = len(raw)
    stats["raw_platform_length"] = platform_length(raw_cfgs, sc.robot.platform.model.pose_coords)
    vectors = raw
    if simplify and len(raw) > 2:
        t0 = _time.perf_counter()
        ps = og.PathSimplifier(si)
        n = len(raw)
        ps.reduceVertices(path, 2 * n, n, 0.33)
        ps.partialShortcutPath(path, 2 * n, n, 0.33, 0.005)
        ps.reduceVertices(path, 2 * n, n, 0.33)
        ps.collapseCloseVertices(path, n, n)
        simp = [smap.vector(s) for s in path.getStates()]
        problem_found = segment_failure(checker, [smap.vector_to_config(v) for v in simp])
        if problem_found:
            stats["simplification_rejected"] = problem_found
        else:
            vectors = simp
        stats["simplify_time"] = _time.perf_counter() - t0
    # the goal states come from the pool and the start is exact; pin them anyway
    cfgs = [smap.vector_to_config(v) for v in vectors]
    if vectors is raw:
        bad = segment_failure(checker, raw_cfgs)
        if bad:
            return failed(Failure.OTHER, f"segment to {problem.waypoint_label}: returned path fails re-check: {bad}; try another "
                          "seed (--seed)", **stats)
    if after is not None and not after(cfgs[-1]):
        v = after.explain(cfgs[-1])
        return failed(Failure.NO_GOAL_LAYOUT, f"segment to {problem.waypoint_label}: the end layout does not hold the {after.payload:g} kg "
                      f"carried out of it ({v.reason}: {v.detail}); try a lighter payload or a lower margin_min", **stats)
    try:
        for o, name in zip(objs, [objective] if len(objs) == 1 else ["length", "margin", "both"]):
            stats[f"cost_{name}"] = float(path.cost(o).value()) if vectors is not raw else None
    except Exception:  # noqa: BLE001 - cost reporting is informative only
        pass
    states = []
    for c in cfgs:
        mu, binding = checker.margin(c), checker.binding(c)
        states.append(PathState(np.asarray(c.platform), np.asarray(c.bases), mu, binding, problem.segment))
    stats["length"] = float(sum(np.linalg.norm(vectors[i + 1] - vectors[i]) for i in range(len(vectors) - 1)))
    return Path(planning_time=_time.perf_counter() - t_start, status="exact", reason="", states=states,
                extra=stats, **base)
