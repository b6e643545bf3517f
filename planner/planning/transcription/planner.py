"""``plan_transcription``: the direct transcription planner (thesis 6.4) end to end.

Resolve the settings, fetch (or build) the cached NLP (:mod:`.problem`), make the initial
guess (straight lines, or a warm start from any path), solve with IPOPT (MUMPS), check
the states and the edges between them independently (:mod:`.check`), and return a :class:`~planner.planning.path.Path`
with one state per step: the exact capacity margin from the fast evaluator, the binding
constraints' names from the reference margin, and the segment of each step. The status
is ``exact`` only when IPOPT reports success and the independent check passes; otherwise
``failed`` with IPOPT's status, the first violations and what to try as the reason (the
states are still returned, so a failure can be inspected).

From a path (``initial``) the timing is first fitted to it so that the NLP starts feasible
(:mod:`.seed`). Without one, the guess is by default the better by the independent check of
the thesis' straight lines and floor routes round the obstacles (:mod:`.route`; a departure
from the thesis: ``[transcription] guess = "straight"`` or ``guess="straight"`` for its guess
alone). When IPOPT stops without success, its last iterate is still returned as ``exact``
if, with ``dt`` raised to meet the speed limits, the independent check accepts it
(:mod:`.accept`; a departure, ``accept_iterate=False`` turns it off). Part-obstacle
clearance pairs far from the initial guess get no rows
(:func:`planner.planning.transcription.clearance.active_pairs`, when that leaves out at
least half of them); the pairs a solution comes near are added and the program re-solved.
"""

from __future__ import annotations

import time
from typing import Callable

import numpy as np

from planner.errors import InputError
from planner.model.config import Configuration
from planner.planning.failure import Failure, ipopt_failure
from planner.planning.options import TranscriptionOptions
from planner.planning.path import Path, PathState
from planner.planning.transcription import problem as pb
from planner.planning.transcription.accept import refit_iterate
from planner.planning.transcription.route import choose_guess
from planner.planning.transcription.check import check_states
from planner.planning.transcription import clearance as clr
from planner.planning.transcription.initial import decision_vector, default_initial, fill_directions, state_of
from planner.planning.transcription.seed import fit_to_seed
from planner.planning.transcription.settings import Settings, resolve
from planner.planning.transcription.tables import step_rws
from planner.scenario.model import Scenario
from planner.wrench.capacity_margin import binding_names
from planner.wrench.fast_margin import evaluator as margin_evaluator

#: IPOPT statuses counted as success (anything else is the failure reason); an acceptable-level
#: solution still has to pass the independent check at the requested tolerance
SUCCESS = ("Solve_Succeeded", "Solved_To_Acceptable_Level")
#: margin [N] and distances [m, m^2] kept beyond the limits in the NLP, so that solutions
#: within IPOPT's tolerance still pass the project's strict validity checker
SAFETY = 1e-5
OBJECTIVE = "-k3 sum mu + k4 sum |base step|^2"
#: re-solves allowed when the only violations are margin dips between steps
MARGIN_REPAIRS = 3
#: keyword arguments of :func:`plan_transcription` that are not settings (the rest go to
#: :func:`planner.planning.transcription.settings.resolve`)
RUN_KEYWORDS = ("margin_repairs", "progress", "progress_every", "fit_seed", "deadline", "active_distance",
                "accept_iterate")
#: initial guesses without a path (``[transcription] guess``, :mod:`.route`): the thesis'
#: straight lines, the floor routes, or the better of the two by the independent check (default)
GUESSES = ("straight", "routed", "best")
#: [m] a part-obstacle pair gets rows over a step interval only where a lower bound of its
#: slack there is below this (:func:`planner.planning.transcription.clearance.active_pairs`)
ACTIVE_DISTANCE = 1.0
#: re-solves allowed to add the pairs the solution came near (within ACTIVE_DISTANCE)
ACTIVE_ROUNDS = 3
#: pairs are left out only when at most this share of all (pair, step) rows would stay
PRUNE_SHARE = 0.5
#: names of the NLP's row kinds (:mod:`.problem`) in reports
KIND_NAMES = {pb.EQ: "Euler step", pb.LE: "margin epigraph", pb.GE: "clearance", pb.LEN: "cable length",
              pb.DIST: "base distance", pb.VBASE: "base speed", pb.VPLAT: "platform speed", pb.LRATE: "cable speed",
              pb.UNIT: "unit direction"}
#: how much earlier than a whole-run ``deadline`` IPOPT is stopped: FINISH_RESERVE [s] plus
#: CHECKS_AFTER times the check of the NLP's start point (timed before IPOPT: the check of
#: the solution and that of an accepted iterate's refit come after IPOPT), at most
#: FINISH_SHARE of the time left; IPOPT's last iteration is foreseen by the deadline callback
#: (:func:`.problem.Deadline`). With a fixed 2.5 s (at most 5 %) and no foresight the
#: warehouse hybrid ended 0.2 s (load 1) to 4.6 s (load 5) past its 60 s: each of its
#: checks takes 0.7-1.4 s and an IPOPT iteration up to 1.5 s.
FINISH_RESERVE, CHECKS_AFTER, FINISH_SHARE = 1.0, 2.0, 0.15
#: a repaired step's margin floor is raised by this multiple of its edge's deficit
REPAIR_GAIN = 1.5


def ipopt_options(settings: Settings) -> dict:
    """IPOPT options (part of the build's cache key).

    The adaptive barrier update is globalised by the KKT error (``kkt-error``) instead of
    IPOPT's default filter: from the straight-line guess the default let the barrier
    parameter jump to ~2.5 in the first iterations, which throws the margins away and
    costs 100 iterations to win them back (mopick_test: 103 iterations, 5.7 s in IPOPT;
    with ``kkt-error`` 26 iterations, 1.4 s; mopick_experiment 32 -> 20, mopick_iterative
    93 -> 38; warm starts from RRTConnect paths and the detection of an infeasible
    ``margin_min`` (93 -> 57 iterations) are no slower)."""
    return {
        "ipopt.linear_solver": "mumps",
        "ipopt.tol": settings.tol,
        "ipopt.constr_viol_tol": settings.tol,
        "ipopt.max_iter": settings.max_iter,
        "ipopt.mu_strategy": "adaptive",
        "ipopt.adaptive_mu_globalization": "kkt-error",
        "ipopt.print_level": 0,
        "ipopt.sb": "yes",
        "print_time": False,
    }


def variable_bounds(built: pb.Built, scenario: Scenario, settings: Settings) -> tuple[np.ndarray, np.ndarray]:
    """(lbx, ubx) of the decision vector: floor and height bounds, way-points (equal
    bounds), velocity boxes, margin >= margin_min, tension bounds, unit directions."""
    lay = built.layout
    robot = scenario.robot
    S = built.steps - 1
    lb = np.full((S, lay.size), -np.inf)
    ub = np.full((S, lay.size), np.inf)
    (x0, y0), (x1, y1) = np.asarray(scenario.floor, dtype=float)
    xl = np.r_[x0, y0, settings.platform_z[0], np.tile([x0, y0], robot.p)]
    xu = np.r_[x1, y1, settings.platform_z[1], np.tile([x1, y1], robot.p)]
    vmax = np.r_[np.full(3, settings.platform_speed), np.repeat(settings.base_speed, 2)]
    lb[:, lay.x:lay.x + lay.nx] = xl
    ub[:, lay.x:lay.x + lay.nx] = xu
    lb[:, lay.v:lay.v + lay.nx] = -vmax
    ub[:, lay.v:lay.v + lay.nx] = vmax
    start = state_of(scenario.start.platform, scenario.start.bases)
    for j, b in enumerate(robot.bases):
        if b.mobility == "fixed":
            sl = slice(lay.x + 3 + 2 * j, lay.x + 5 + 2 * j)
            lb[:, sl] = ub[:, sl] = start[3 + 2 * j:5 + 2 * j]
    for k, wp in enumerate(scenario.waypoints):
        e = settings.waypoint_steps[k] - 2
        lb[e, lay.x:lay.x + 3] = ub[e, lay.x:lay.x + 3] = np.asarray(wp.platform, dtype=float)
        if wp.bases is not None:
            sl = slice(lay.x + 3, lay.x + lay.nx)
            lb[e, sl] = ub[e, sl] = np.asarray(wp.bases, dtype=float)[:, :2].ravel()
    lb[:, lay.mu] = settings.margin_min + SAFETY
    t_min, t_max = built.rows.t_min, built.rows.t_max
    lb[:, lay.hi:lay.hi + lay.m] = t_min
    ub[:, lay.hi:lay.hi + lay.m] = t_max
    for r, i in enumerate(lay.lo_var):
        lb[:, lay.lo + r] = t_min[i]
        ub[:, lay.lo + r] = t_max[i]
    from planner.planning.transcription.margin import others, t_index

    for s, pair in enumerate(built.pairs):
        for sign in (0, 1):
            for o, j in enumerate(others(pair, lay.m)):
                col = lay.t + t_index(s, sign, o, lay.n_other)
                lb[:, col] = t_min[j]
                ub[:, col] = t_max[j]
    for i, (ao, na) in enumerate(lay.aux):
        if na:
            lb[:, ao:ao + na] = -1.0
            ub[:, ao:ao + na] = 1.0
            if built.active is not None:  # the directions of pairs without rows are fixed
                off = ~built.active[:, i]
                lb[off, ao:ao + na] = ub[off, ao:ao + na] = 0.0
    return lb.ravel(), ub.ravel()


def start_violation(built: pb.Built, w0: np.ndarray, par: np.ndarray, lbg: np.ndarray, ubg: np.ndarray,
                    lbx: np.ndarray, ubx: np.ndarray) -> dict:
    """How far the start point ``w0`` is from feasible: ``max`` the largest violation of a
    row or variable bound (the bounds the solver gets, safety margins included; 0:
    feasible), ``kind`` the row kind where it is largest, ``rows`` the number of violated
    rows (by more than 1e-9) per kind, ``bounds`` the largest bound violation (the planner
    replaces it by how far the guess was outside the bounds before it was clipped to
    them)."""
    g = np.asarray(built.solver.get_function("nlp_g")(w0, par), dtype=float).ravel()
    excess = np.maximum(lbg - g, g - ubg)
    excess = np.where(np.isfinite(excess), excess, 0.0)
    xb = float(np.max(np.maximum(lbx - w0, w0 - ubx), initial=0.0))
    bad = excess > 1e-9
    rows = {KIND_NAMES[int(k)]: int(np.sum(bad & (built.kinds == k))) for k in np.unique(built.kinds[bad])}
    worst = float(excess.max(initial=0.0))
    return {"max": max(worst, xb, 0.0), "kind": KIND_NAMES[int(built.kinds[int(np.argmax(excess))])] if worst > 0 else "",
            "rows": rows, "bounds": max(xb, 0.0)}


def advice(status: str, report=None) -> str:
    """What to try after a failure with IPOPT status ``status`` (and the check's report)."""
    if status == "User_Requested_Stop":
        tips = "more time (--time)", "the hybrid planner (--planner hybrid), which starts from a valid OMPL path"
    elif status == "Maximum_Iterations_Exceeded":
        tips = "more iterations (--set max_iter=N)", "the hybrid planner (--planner hybrid)"
    elif status in SUCCESS:
        tips = ("more steps (--set steps=N: shorter edges between the checked steps)",
                "more margin repairs (--set margin_repairs=N)", "a lower --margin-min")
    else:  # infeasible, restoration failed, ...
        tips = ("a lower --margin-min", "more steps or a larger dt (--set steps=N, --set dt=S)",
                "the hybrid planner (--planner hybrid) or an OMPL planner")
    return "try " + ", ".join(tips[:-1]) + " or " + tips[-1]


def plan_transcription(scenario: Scenario, seed: int | None = None, time_limit: float | None = None,
                       initial: Path | None = None, margin_repairs: int = MARGIN_REPAIRS,
                       progress: Callable[[int, float, float], None] | None = None, progress_every: float = 5.0,
                       fit_seed: bool = True, deadline: float | None = None,
                       active_distance: float | None = ACTIVE_DISTANCE, accept_iterate: bool = True,
                       solver: TranscriptionOptions | None = None, **options) -> Path:
    """Plan ``scenario`` by direct transcription (see the module docstring).

    ``seed`` is recorded only (the method is deterministic); ``time_limit`` [s] bounds
    IPOPT's wall time (None: no limit besides ``max_iter``); ``initial`` a path to warm
    start from (resampled by :func:`initial_from_path`; default the straight-line guess);
    ``options`` override the scenario's ``[transcription]`` settings (``guess`` among them; see
    :func:`planner.planning.transcription.settings.resolve`). ``extra`` holds
    ``ipopt_status``, ``iterations``, ``build_time``, ``solve_time``, ``total_time``,
    ``cache_hit``, ``objective``, ``dt``, ``step_times``, ``waypoint_steps``, the
    problem size, the epigraph margins, the check's summary and its edge counts
    (``edges_checked``, ``edges_invalid``: edges that fail ``ValidityChecker.motion``),
    and ``margin_repairs``: the re-solves made because the margin dipped below
    ``margin_min`` between steps (at most ``margin_repairs`` of them, see
    :func:`_raise_margin_floors`; 0 turns them off), each with its edges, deficit, IPOPT
    status, iterations and solve time. ``iterations`` and ``solve_time`` are totals over
    all solves (``max_iter`` and ``time_limit`` apply per solve and to the whole run
    respectively); ``ipopt_status`` and ``objective`` are those of the returned solution.
    No re-solve starts after the time limit, and a re-solve IPOPT does not accept leaves
    the previous solution (and its violations) as the result. ``progress``, if given, is
    called as ``progress(iteration, objective, seconds)`` at most every ``progress_every``
    seconds of a solve (0: every iteration). ``deadline`` (a ``time.perf_counter()``
    value) also stops IPOPT, whichever of it and ``time_limit`` comes first.

    With ``initial`` and ``fit_seed`` (default), the way-point steps, ``dt`` and the
    platform height range are fitted to the path so that it meets the speed limits at
    the steps (:func:`planner.planning.transcription.seed.fit_to_seed`; recorded in
    ``extra["seed_fit"]``). ``extra["start_violation"]`` says how far the NLP's start
    point is from feasible (:func:`start_violation`) and ``extra["inf_pr0"]`` IPOPT's
    primal infeasibility at its iteration 0 (after its push of the start into the
    bounds' interior). A failure's reason ends with what to try (:func:`advice`).

    With ``accept_iterate`` (default; a departure from a plain transcription, see
    :mod:`planner.planning.transcription.accept`), when IPOPT stops without success its
    last iterate is checked again with ``dt`` raised to meet the speed limits, and
    returned as ``exact`` if every other limit holds (``extra["accepted_iterate"]``:
    IPOPT's status, the old and new ``dt``); ``ipopt_status`` stays IPOPT's.

    ``solver`` (:class:`~planner.planning.options.TranscriptionOptions`, what the planner
    registry passes): its set fields replace the keyword arguments of the same names
    (``tol`` and ``max_iter`` join ``options``)."""
    t_start = time.perf_counter()
    if solver is not None:
        rec = solver.keywords()
        margin_repairs = rec.pop("margin_repairs", margin_repairs)
        active_distance = rec.pop("active_distance", active_distance)
        accept_iterate = bool(rec.pop("accept_iterate", accept_iterate))
        progress = rec.pop("progress", progress)
        options = {**rec, **options}
    if not (isinstance(margin_repairs, int) and not isinstance(margin_repairs, bool) and margin_repairs >= 0):
        raise InputError("plan_transcription", "margin_repairs", f"must be an integer >= 0, got {margin_repairs!r}")
    if accept_iterate not in (True, False, 0, 1):
        raise InputError("plan_transcription", "accept_iterate", f"must be true or false (1 or 0), got {accept_iterate!r}")
    st = resolve(scenario, **options)
    robot = scenario.robot
    fit_info = None
    table = scenario.transcription
    fixed = set(options) | ({f for f in ("waypoint_steps", "platform_z", "profile_time")
                             if getattr(table, f) is not None} if table is not None else set())
    guess = options.get("guess", table.guess if table is not None else None) or "best"
    if guess not in GUESSES:
        raise InputError("plan_transcription", "guess", f"must be one of {', '.join(GUESSES)}, got {guess!r}")
    guess_info = None
    if initial is not None and fit_seed:
        st, X0, fit_info = fit_to_seed(scenario, st, initial, fixed)
    elif initial is None and guess != "straight":
        st, X0, guess_info = choose_guess(scenario, st, fixed, guess)
    seg = st.segment_of_step()
    rws = step_rws(scenario, seg, st.waypoint_steps)
    q = rws.shape[1]
    if initial is None:
        if guess_info is None:
            X0 = default_initial(scenario, st.steps, st.waypoint_steps)
        init_kind = "straight lines" if guess_info is None else guess_info["chosen"]
    else:
        if fit_info is None:
            from planner.planning.transcription.initial import initial_from_path

            X0 = initial_from_path(initial, st.steps, st.waypoint_steps)
        init_kind = f"path from {initial.planner}"
    X0[0] = state_of(scenario.start.platform, scenario.start.bases)
    items = clr.clearance_items(scenario, st.platform_z)
    yaw = np.asarray(scenario.start.bases, dtype=float)[:, 2]
    active = None if active_distance is None else clr.active_pairs(items, robot, yaw, X0, float(active_distance))
    if active is not None and active.sum() > PRUNE_SHARE * active.size:
        active = None  # little to leave out: the full program (cached across guesses, no re-solves)
    try:
        built, hit = pb.get_built(scenario, st.steps, st.platform_z, q, ipopt_options(st), active, deadline=deadline)
    except pb.BuildInterrupted as exc:
        return _build_interrupted(scenario, seed, t_start, exc, st, init_kind)
    build_time = 0.0 if hit else built.build_time
    w0 = decision_vector(built, scenario, X0, rws, st.dt, st.margin_min)
    lbx, ubx = variable_bounds(built, scenario, st)
    outside = float(np.max(np.maximum(lbx - w0, w0 - ubx), initial=0.0))
    w0 = np.clip(w0, lbx, ubx)
    lbg, ubg = _row_bounds(built, scenario, st)
    par = np.r_[X0[0], st.dt, st.k3, st.k4, rws[1:].reshape(-1)]
    violation = {**start_violation(built, w0, par, lbg, ubg, lbx, ubx), "bounds": outside}
    now = time.perf_counter()
    # a deadline bounds the whole run: IPOPT stops early enough for its last iteration, the
    # check and the accepted-iterate refit to end before it
    reserve, start_check = 0.0, None
    if deadline is not None:  # the check after IPOPT takes about as long as this one
        t_check = time.perf_counter()
        P0, B0, _ = _states(built, scenario, st, X0[:1], w0)
        rep0 = check_states(scenario, st, P0, B0, rws, tol=st.tol)
        now = time.perf_counter()
        start_check = {"seconds": now - t_check, "violations": len(rep0.violations), "summary": rep0.summary(3)}
        reserve = min(FINISH_RESERVE + CHECKS_AFTER * start_check["seconds"],
                      FINISH_SHARE * max(float(deadline) - now, 0.0))
    end_time = min(np.inf if time_limit is None else now + float(time_limit),
                   np.inf if deadline is None else float(deadline) - reserve)
    built.deadline.deadline = end_time
    inf_pr0 = None
    repairs: list[dict] = []
    activations: list[dict] = []
    resolve_kind = None  # what the current solve re-solves for: None, "repair" or "activation"
    solve_time, iters = 0.0, 0
    kept = None  # the last solve IPOPT accepted, kept when a repair's re-solve does not succeed
    while True:
        t_solve = time.perf_counter()
        built.deadline.reset(progress, progress_every)
        sol = built.solver(x0=w0, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg, p=par)
        dt_solve = time.perf_counter() - t_solve
        solve_time += dt_solve
        stats = built.solver.stats()
        if inf_pr0 is None:
            inf_pr0 = [float(v) for v in stats.get("iterations", {}).get("inf_pr", [float("nan")])[:1]][0]
        status = str(stats.get("return_status", "unknown"))
        n_it = int(stats.get("iter_count", 0))
        iters += n_it
        w = np.asarray(sol["x"], dtype=float).ravel()
        if resolve_kind is not None:
            (repairs if resolve_kind == "repair" else activations)[-1].update(
                status=status, iterations=n_it, solve_time=dt_solve)
            if resolve_kind == "repair" and status not in SUCCESS:  # keep the previous solution
                break
        P, B, epi = _states(built, scenario, st, X0[:1], w)
        report = check_states(scenario, st, P, B, rws, tol=st.tol, epigraph_mu=epi)
        kept = (sol, status, n_it, w, P, B, epi, report)
        if time.perf_counter() >= end_time or status not in SUCCESS:
            break
        if active is not None and len(activations) < ACTIVE_ROUNDS:
            X = np.c_[P, B[:, :, :2].reshape(st.steps, -1)]
            need = clr.active_pairs(items, robot, yaw, X, float(active_distance)) & ~active
            if need.any():
                active = active | need
                activations.append({"pairs": int(need.sum()), "steps": sorted({int(k) + 2 for k in np.where(need)[0]})})
                mu_cols = np.arange(st.steps - 1) * built.layout.size + built.layout.mu
                floors = lbx[mu_cols].copy()
                try:
                    rebuilt, hit = pb.get_built(scenario, st.steps, st.platform_z, q, ipopt_options(st), active,
                                                deadline=end_time)
                except pb.BuildInterrupted as exc:  # keep the solution at hand
                    activations[-1].update(status="build interrupted", build_time=exc.seconds)
                    break
                built = rebuilt
                build_time += 0.0 if hit else built.build_time
                built.deadline.deadline = end_time
                lbx, ubx = variable_bounds(built, scenario, st)
                lbx[mu_cols] = floors
                lbg, ubg = _row_bounds(built, scenario, st)
                blocks = built.layout.blocks(w, st.steps).copy()
                fill_directions(blocks, built, robot, X, need)
                w0 = np.clip(blocks.ravel(), lbx, ubx)
                resolve_kind = "activation"
                continue
        if not report.only_edge_margins or len(repairs) >= margin_repairs:
            break
        repairs.append(_raise_margin_floors(lbx, built.layout, st, report))
        w0 = np.clip(w, lbx, ubx)
        resolve_kind = "repair"
    sol, status, last_iters, w, P, B, epi, report = kept
    accepted = None
    if accept_iterate and status not in SUCCESS:
        st_fit, refit, accepted = refit_iterate(scenario, st, P, B, rws, "profile_time" in fixed)
        if refit.ok:
            st, report = st_fit, refit
            accepted = {"ipopt_status": status, "iterations": last_iters, **accepted}
        else:
            accepted = None
    mu = report.margins
    states = []
    ev = margin_evaluator(robot)
    for e in range(st.steps):
        cfg = Configuration(P[e], B[e])
        try:
            binding = ", ".join(binding_names(robot, cfg, rws[e], ev)[1])
        except Exception as exc:  # noqa: BLE001 - naming must not lose the path
            binding = f"? ({type(exc).__name__})"
        states.append(PathState(P[e].copy(), B[e].copy(), float(mu[e]), binding, int(seg[e])))
    ok = (status in SUCCESS or accepted is not None) and report.ok
    if ok:
        reason = ""
    elif status not in SUCCESS:
        reason = f"IPOPT: {status} after {last_iters} iterations" + ("" if report.ok else f"; check: {report.summary(3)}")
    else:
        reason = f"IPOPT: {status}, but the independent check failed: {report.summary(3)}"
        if repairs and repairs[-1].get("status", status) not in SUCCESS:
            reason += f" (margin repair {len(repairs)} stopped: IPOPT {repairs[-1]['status']})"
        elif repairs:
            reason += f" (after {len(repairs)} margin repairs)"
    if reason:
        reason += "; " + advice(status, report)
    total = time.perf_counter() - t_start
    extra = {
        "ipopt_status": status, "iterations": iters, "build_time": build_time, "solve_time": solve_time,
        "total_time": total, "cache_hit": hit, "objective": float(sol["f"]), "dt": st.dt,
        "step_times": [e * st.dt for e in range(st.steps)], "steps": st.steps,
        "waypoint_steps": list(st.waypoint_steps), "profile_time": st.profile_time,
        "n_variables": int(len(w)), "n_constraints": int(len(lbg)), "initial": init_kind,
        "epigraph_margins": [float(v) for v in epi], "check": report.summary(10),
        "check_worst": {k: float(v) for k, v in report.worst.items()}, "k3": st.k3, "k4": st.k4,
        "edges_checked": report.edges_checked, "edges_invalid": report.edges_invalid,
        "margin_repairs": repairs, "active_pairs": activations,
        "clearance_pairs": {"items": len(items), "distance": active_distance,
                            "active": None if active is None else int(active.sum()),
                            "of": len(items) * (st.steps - 1)},
        "start_violation": violation, "start_check": start_check, "inf_pr0": inf_pr0, "seed_fit": fit_info,
        "accepted_iterate": accepted,
        "guess": guess_info,
    }
    return Path(robot=robot.name, scenario=scenario.name, planner="transcription", seed=seed,
                planning_time=total, status="exact" if ok else "failed", reason=reason,
                objective=OBJECTIVE, states=states, extra=extra,
                failure="" if ok else ipopt_failure(status).value)


def _build_interrupted(scenario: Scenario, seed, t_start: float, exc: "pb.BuildInterrupted", st: Settings,
                       init_kind: str) -> Path:
    """The failed path of a run whose NLP build passed the run's deadline."""
    total = time.perf_counter() - t_start
    reason = (f"time limit: {exc} (N = {st.steps} steps), before IPOPT could start; try more time, fewer steps "
              "(a larger transcription.step_length) or an OMPL planner (RRTConnect)")
    return Path(robot=scenario.robot.name, scenario=scenario.name, planner="transcription", seed=seed,
                planning_time=total, status="failed", reason=reason, objective=OBJECTIVE, states=[],
                extra={"ipopt_status": "not started", "iterations": 0, "build_time": exc.seconds, "solve_time": 0.0,
                       "total_time": total, "steps": st.steps, "initial": init_kind, "build_interrupted": True},
                failure=Failure.TIME_LIMIT.value)


def _row_bounds(built: pb.Built, scenario: Scenario, st: Settings) -> tuple[np.ndarray, np.ndarray]:
    """(lbg, ubg) of the built rows with the planner's safety margins."""
    lbg, ubg = pb.row_bounds(built, scenario.robot, scenario.planning.d_min, st.base_speed, st.platform_speed,
                             st.cable_speed)
    lbg = np.where(pb.safety_rows(built) & np.isfinite(lbg), lbg + SAFETY, lbg)
    ubg = np.where(pb.safety_upper(built) & np.isfinite(ubg), ubg - SAFETY, ubg)
    return lbg, ubg


def _states(built: pb.Built, scenario: Scenario, st: Settings, x_start: np.ndarray,
            w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Platform positions (N, 3), base poses (N, p, 3) and epigraph margins (N - 1,) of the
    decision vector ``w``, the start and the way-points snapped to their exact values."""
    lay = built.layout
    robot = scenario.robot
    blocks = lay.blocks(w, st.steps)
    X = np.vstack([x_start, blocks[:, lay.x:lay.x + lay.nx]])
    P = X[:, :3].copy()
    B = np.empty((st.steps, robot.p, 3))
    B[:, :, :2] = X[:, 3:].reshape(st.steps, robot.p, 2)
    B[:, :, 2] = built.yaw
    P[0], B[0] = np.asarray(scenario.start.platform), np.asarray(scenario.start.bases)
    for k, wp in enumerate(scenario.waypoints):
        P[st.waypoint_steps[k] - 1] = np.asarray(wp.platform, dtype=float)
    return P, B, blocks[:, lay.mu].copy()


def _raise_margin_floors(lbx: np.ndarray, lay: pb.Layout, st: Settings, report) -> dict:
    """Raise, in place, the margin floors of both ends of every edge whose margin dips
    below ``margin_min`` between its steps, by ``REPAIR_GAIN`` times the dip's depth.

    The NLP bounds the margin at the steps only; where it binds (length-dominated weights,
    or a ``margin_min`` near what the scenario allows) the straight motion between two
    steps can dip below it. Raising the ends' floors and re-solving from the previous
    solution is the thesis' remedy for collisions between nodes (6.4.3: a larger safety
    distance) applied to the margin. Returns the round's record: the edges (1-based end
    steps) and the largest deficit [N]."""
    S = len(lbx) // lay.size
    col = np.arange(S) * lay.size + lay.mu
    deficit = {e: st.margin_min - m for e, m in report.edge_margins.items()}
    raise_by: dict[int, float] = {}
    for e, d in deficit.items():
        for state in (e, e + 1):
            if state >= 1:  # state 0 is the fixed start, not a decision
                raise_by[state] = max(raise_by.get(state, 0.0), REPAIR_GAIN * max(d, 0.0) + 1e-4)
    for state, r in raise_by.items():
        lbx[col[state - 1]] += r
    return {"edges": sorted(e + 2 for e in deficit), "max_deficit": float(max(deficit.values()))}
