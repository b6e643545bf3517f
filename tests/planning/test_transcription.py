"""Direct transcription (thesis 6.4): the solutions of the thesis' two scenarios satisfy
every constraint to IPOPT's tolerance at every step, checked here with numpy and shapely
from the returned states alone (not with CasADi, not with the planner's own check), and
the exact capacity margin from the project's fast evaluator; every edge between
consecutive states (transcription and hybrid paths) passes ``ValidityChecker.motion``,
the swept clearance rows are exact for a moving base (shapely), and the planner's own
check rejects an edge through an obstacle; the margin epigraph is exact
(an LP over its rows at a fixed geometry gives the fast evaluator's margin); failures are
reported with IPOPT's status; warm starts, the motion profile and the [transcription]
table behave as documented."""

from __future__ import annotations

import copy
import numpy as np
import pytest
from scipy.optimize import linprog, minimize_scalar
from shapely.geometry import LineString, Point, Polygon

from planner.errors import InputError
from planner.model.config import Configuration
from planner.model.loader import read_toml
from planner.planning.path import Path, PathState
from planner.planning.transcription import default_initial, initial_from_path, motion_profile, plan_transcription
from planner.planning.transcription.margin import margin_rows
from planner.planning.transcription.settings import default_waypoint_steps
from planner.planning.transcription.tables import facet_pairs, tension_intervals, tension_rows
from planner.planning.validity import ValidityChecker
from planner.scenario import load_scenario, scenario_from_dict
from planner.scenario.loader import SCENARIOS_DIR
from planner.scenario.model import Box
from planner.statics.snapshot import statics_at
from planner.wrench.aws_hrep import aws_facets
from planner.wrench.capacity_margin import required_wrench_set
from planner.wrench.tension_space import tension_spaces
from planner.wrench.fast_margin import evaluator
from planner.wrench.hsm_zonotope import zonotope_intervals

#: IPOPT's tolerance (the planner's default ``tol``)
TOL = 1e-6
THESIS = {"mopick_test": (47, (8, 32, 47), 0.75), "mopick_experiment": (26, (13, 26), 0.5)}


@pytest.fixture(scope="module")
def solved():
    out = {}
    for name in THESIS:
        sc = load_scenario(name)
        out[name] = (sc, plan_transcription(sc))
    return out


def _arrays(path):
    P = np.array([s.platform for s in path.states])
    B = np.array([s.bases for s in path.states])
    return P, B


def _geometry(robot, P, B):
    """Exits (N, m, 3) and anchors (N, m, 3) computed here from the robot's data."""
    a = np.empty((len(P), robot.m, 3))
    b = np.empty((len(P), robot.m, 3))
    for i, c in enumerate(robot.cables):
        yaw = B[:, c.base, 2]
        a[:, i, 0] = B[:, c.base, 0] + np.cos(yaw) * c.exit[0] - np.sin(yaw) * c.exit[1]
        a[:, i, 1] = B[:, c.base, 1] + np.sin(yaw) * c.exit[0] + np.cos(yaw) * c.exit[1]
        a[:, i, 2] = c.exit[2]
        b[:, i] = P + c.anchor
    return a, b


def _rws_of_steps(sc, path):
    """Required wrench vertices of every state: its segment's payload (and the one a way-point
    sets, carried out of it)."""
    pay = sc.payloads()
    ws = path.extra["waypoint_steps"]
    out = []
    for e, s in enumerate(path.states):
        loads = {pay[s.segment]}
        if e + 1 in ws and sc.waypoints[ws.index(e + 1)].payload is not None:
            loads.add(sc.waypoints[ws.index(e + 1)].payload)
        out.append(np.vstack([required_wrench_set(sc.robot, s.config, m, sc.planning.rws_box) for m in sorted(loads)]))
    return out


@pytest.mark.parametrize("name", list(THESIS))
def test_solution_satisfies_every_constraint(solved, name):
    sc, path = solved[name]
    N, ws, dt = THESIS[name]
    assert path.ok, path.reason
    assert path.planner == "transcription" and path.extra["ipopt_status"] == "Solve_Succeeded"
    assert len(path.states) == N and path.extra["waypoint_steps"] == list(ws) and path.extra["dt"] == dt
    robot = sc.robot
    P, B = _arrays(path)
    # start, way-points (Eq. 6.23-6.25), yaw held
    assert np.array_equal(P[0], sc.start.platform) and np.array_equal(B[0], sc.start.bases)
    for k, wp in enumerate(sc.waypoints):
        np.testing.assert_allclose(P[ws[k] - 1], wp.platform, atol=TOL)
    np.testing.assert_allclose(B[:, :, 2], np.broadcast_to(sc.start.bases[:, 2], B[:, :, 2].shape), atol=0)
    # segments from the way-point steps
    seg = [s.segment for s in path.states]
    expected = [0] + [int(np.searchsorted(ws, e)) for e in range(2, N + 1)]
    assert seg == expected
    # state bounds (Eq. 6.28a): floor, platform height range
    (x0, y0), (x1, y1) = sc.floor
    for X in (B[:, :, 0], P[:, 0]):
        assert X.min() >= x0 - TOL and X.max() <= x1 + TOL
    for Y in (B[:, :, 1], P[:, 1]):
        assert Y.min() >= y0 - TOL and Y.max() <= y1 + TOL
    zs = [sc.start.platform[2]] + [w.platform[2] for w in sc.waypoints]
    assert P[:, 2].min() >= min(zs) - TOL and P[:, 2].max() <= max(zs) + TOL
    # cable lengths (Eq. 6.27a) and cable speeds
    a, b = _geometry(robot, P, B)
    L = np.linalg.norm(a - b, axis=2)
    for i, c in enumerate(robot.cables):
        assert L[:, i].min() >= c.length[0] - TOL and L[:, i].max() <= c.length[1] + TOL
        assert np.abs(np.diff(L[:, i])).max() / dt <= c.speed + TOL
    # velocity bounds (Eq. 6.28b): platform at most the slowest cable, bases their own speed
    vp = np.linalg.norm(np.diff(P, axis=0), axis=1) / dt
    assert vp.max() <= min(c.speed for c in robot.cables) + TOL
    for j, base in enumerate(robot.bases):
        vb = np.linalg.norm(np.diff(B[:, j, :2], axis=0), axis=1) / dt
        assert vb.max() <= base.speed + TOL, (base.name, vb.max())
    # base-base distance (Eq. 6.27b), bodies included
    for j in range(robot.p):
        for h in range(j + 1, robot.p):
            d = np.linalg.norm(B[:, j, :2] - B[:, h, :2], axis=1)
            need = max(sc.planning.d_min, robot.bases[j].radius + robot.bases[h].radius)
            assert d.min() >= need - TOL
    # obstacle clearance (Eq. 6.27c done right): base discs and cables, shapely distances
    c = sc.planning.clearance
    for o in sc.obstacles:
        if isinstance(o, Box):
            foot = Polygon(o.footprint()).buffer(c, join_style=2)  # inflated with sharp corners
            for e in range(N):
                for j, base in enumerate(robot.bases):
                    assert foot.distance(Point(B[e, j, :2])) >= base.radius - TOL, (e, o.name, base.name)
        else:
            for e in range(N):
                for j, base in enumerate(robot.bases):
                    assert np.linalg.norm(B[e, j, :2] - o.center) >= o.radius + c + base.radius - TOL
                for i, cb in enumerate(robot.cables):  # cables stay below the cylinders' tops here
                    assert max(a[e, i, 2], b[e, i, 2]) < o.height
                    d = LineString([a[e, i, :2], b[e, i, :2]]).distance(Point(o.center))
                    assert d >= o.radius + c + 0.5 * cb.diameter - TOL, (e, o.name, cb.name)
    # the exact capacity margin (fast evaluator), >= margin_min, equal to the epigraph values
    ev = evaluator(robot)
    rws = _rws_of_steps(sc, path)
    mu = np.array([ev(P[e], B[e], rws[e]) for e in range(N)])
    np.testing.assert_allclose(path.margins, mu, rtol=0, atol=1e-12)
    assert mu.min() >= sc.planning.margin_min - TOL
    epi = np.array(path.extra["epigraph_margins"])
    assert np.all(epi <= mu[1:] + TOL * np.maximum(1, mu[1:]))
    # k3 > 0 maximises every step's mu, so every epigraph binds: equal to the exact margin
    np.testing.assert_allclose(epi, mu[1:], rtol=1e-5)
    assert all(s.binding for s in path.states)
    # and the project's validity checker (FCL collision, lengths, margin) accepts every state
    checkers = {}
    for s in path.states:
        pay = sc.payloads()[s.segment]
        ch = checkers.setdefault(pay, ValidityChecker(sc, pay))
        v = ch.explain(s.config)
        assert v.valid, v


def test_report_fields(solved):
    for _sc, path in solved.values():
        e = path.extra
        for key in ("ipopt_status", "iterations", "build_time", "solve_time", "objective", "step_times", "dt"):
            assert key in e, key
        np.testing.assert_allclose(e["step_times"], np.arange(len(path.states)) * e["dt"])
        assert e["iterations"] > 0 and e["solve_time"] > 0 and e["build_time"] >= 0  # 0 when the build was cached
        # the speed (against the thesis' fmincon: 2174 s and 636 s) is measured by
        # scripts/bench_transcription.py, not here: a wall-clock bound fails on a loaded machine


def test_cached_build_and_warm_start_from_ompl(solved):
    from planner.planning.multi_segment import plan_scenario

    sc, first = solved["mopick_experiment"]
    again = plan_transcription(sc)
    assert again.ok and again.extra["cache_hit"] and again.extra["build_time"] == 0.0
    ompl = plan_scenario(sc, "RRTConnect", 5.0, seed=4)
    assert ompl.ok, ompl.reason
    warm = plan_transcription(sc, initial=ompl)
    assert warm.ok, warm.reason
    assert warm.extra["initial"] == "path from RRTConnect"
    # same local optimum class: objectives close to the default start's
    assert warm.extra["objective"] == pytest.approx(first.extra["objective"], rel=1e-3)


def test_failures_report_ipopt_status(solved):
    sc, _ = solved["mopick_experiment"]
    p = plan_transcription(sc, margin_min=8.0)  # above any reachable margin (about 6.4 N)
    assert p.status == "failed" and p.extra["ipopt_status"] != "Solve_Succeeded"
    assert p.extra["ipopt_status"] in p.reason and "IPOPT" in p.reason
    assert len(p.states) == 26  # the states are returned for inspection
    p = plan_transcription(sc, time_limit=0.0, accept_iterate=False)
    assert p.status == "failed" and "User_Requested_Stop" in p.reason


def test_a_build_past_the_deadline_is_abandoned():
    """A whole-run deadline stops the NLP build between its parts: the run fails with the
    time limit, names the build, and ends soon after the deadline (not after the build);
    the abandoned build is not cached."""
    import time

    from planner.planning.transcription import problem as pb

    sc = load_scenario("mopick_test")
    pb.clear_cache()
    t0 = time.perf_counter()
    p = plan_transcription(sc, deadline=t0 + 0.02, guess="straight")
    took = time.perf_counter() - t0
    assert p.status == "failed" and p.failure == "time limit" and p.extra.get("build_interrupted"), (p.reason, took)
    assert "NLP build" in p.reason and "try more time" in p.reason and p.extra["iterations"] == 0
    full = plan_transcription(sc, guess="straight")  # the same structure: built now, not taken from the cache
    assert full.ok and not full.extra["cache_hit"]
    assert took < 0.02 + 0.5 * full.extra["build_time"], (took, full.extra["build_time"])


def test_unsupported_robots_are_refused():
    for name in ("fastkit_shelf", "planar_2base"):
        with pytest.raises(InputError, match="not supported"):
            plan_transcription(load_scenario(name))


def test_epigraph_is_exact_at_fixed_geometry():
    """For a fixed configuration the margin rows are linear in (mu, hi, t); the largest mu
    they allow (HiGHS) is the fast evaluator's capacity margin."""
    import casadi as ca

    sc = load_scenario("mopick_test")
    robot = sc.robot
    rows = tension_rows(robot, sc.start.bases)
    pairs = facet_pairs(robot.m)
    rws = required_wrench_set(robot, sc.start, 0.0, sc.planning.rws_box)
    ev = evaluator(robot)
    rng = np.random.default_rng(7)
    n_t = 2 * len(pairs) * (robot.m - 2)
    z = ca.SX.sym("z", 1 + robot.m + n_t)
    checked = 0
    for _ in range(25):
        bases = np.array(sc.start.bases)
        bases[:, :2] += rng.uniform(-0.6, 0.6, (robot.p, 2))
        pose = np.array([0.8, 2.0, 0.5]) + rng.uniform([-0.5, -0.5, -0.2], [0.5, 0.5, 0.4])
        d = np.array([[bases[c.base, 0] - pose[0], bases[c.base, 1] - pose[1], c.exit[2] - pose[2]]
                      for c in robot.cables])
        u = d / np.linalg.norm(d, axis=1)[:, None]
        mu_ref = ev(pose, bases, rws)
        lo_ref, hi_ref = tension_intervals(rows, u)
        _, _, lo_fast, hi_fast = zonotope_intervals(ev.zonotope_tables, pose, bases)
        np.testing.assert_allclose(hi_ref, hi_fast, atol=1e-9)
        if mu_ref < -1e3:
            continue
        # the facet normals are exactly the project's AWS H-representation's
        st = statics_at(robot, Configuration.of(robot, pose, bases))
        hrep = aws_facets(st.W, tension_spaces(robot, st, True), robot.m)
        ours = []
        for i, k in pairs:
            e = np.cross(u[i], u[k])
            ours += [e / np.linalg.norm(e), -e / np.linalg.norm(e)]
        D = np.abs(np.array(ours)[:, None, :] - hrep.normals[None, :, :]).max(axis=2)
        assert len(hrep.normals) == len(ours) and D.min(axis=0).max() < 1e-9 and D.min(axis=1).max() < 1e-9
        expr = ca.vertcat(*[e for e, _ in margin_rows([ca.DM(v) for v in u], z[0], [z[1 + i] for i in range(robot.m)],
                                                       [float(t) for t in rows.t_min], z[1 + robot.m:], rows, pairs,
                                                       rws, ())])
        f = ca.Function("f", [z], [expr, ca.jacobian(expr, z)])
        g0, A = f(np.zeros(z.shape[0]))
        A = np.asarray(ca.DM(A))
        c = np.zeros(z.shape[0])
        c[0] = -1.0
        bounds = [(None, None)] + [(rows.t_min[i], rows.t_max[i]) for i in range(robot.m)] + [(0.0, 15.0)] * n_t
        res = linprog(c, A_ub=A, b_ub=-np.asarray(g0).ravel(), bounds=bounds, method="highs")
        assert res.status == 0, res.message
        assert -res.fun == pytest.approx(mu_ref, abs=1e-7)
        checked += 1
    assert checked >= 20


def test_initial_guesses():
    sc = load_scenario("mopick_test")
    X = default_initial(sc, 47, (8, 32, 47))
    start_off = sc.start.bases[:, :2] - sc.start.platform[:2]
    for e in (0, 7, 20, 31, 46):
        np.testing.assert_allclose(X[e, 3:].reshape(-1, 2) - X[e, :2], start_off, atol=1e-12)
    for k, s in enumerate((8, 32, 47)):
        np.testing.assert_allclose(X[s - 1, :3], sc.waypoints[k].platform)
    np.testing.assert_allclose(X[4, :3], sc.start.platform + (4 / 7) * (sc.waypoints[0].platform - sc.start.platform))
    # any path: way-point states land on the given steps, states spread by arc length
    states = [PathState(sc.start.platform, sc.start.bases, 0.0, "", 0)]
    for k, wp in enumerate(sc.waypoints):
        for s in np.linspace(0, 1, 3 + 2 * k)[1:]:
            prev = states[-1]
            plat = prev.platform + s * (wp.platform - prev.platform) if s < 1 else wp.platform
            states.append(PathState(np.array(plat), np.array(sc.start.bases), 0.0, "", k))
    path = Path("MoPICK", sc.name, "test", None, 0.0, states=states)
    Y = initial_from_path(path, 20, (5, 12, 20))
    assert Y.shape == (20, 11)
    np.testing.assert_allclose(Y[0, :3], sc.start.platform)
    for k, s in enumerate((5, 12, 20)):
        np.testing.assert_allclose(Y[s - 1, :3], sc.waypoints[k].platform, atol=1e-12)
    steps = np.linalg.norm(np.diff(Y[0:5, :3], axis=0), axis=1)
    np.testing.assert_allclose(steps, steps[0], rtol=1e-9)
    with pytest.raises(InputError, match="segment"):
        initial_from_path(Path("MoPICK", sc.name, "test", None, 0.0, states=states[:2]), 20, (5, 12, 20))


def test_motion_profile_is_the_clamped_spline():
    """Through the points, zero end velocities, and the second derivatives of the thesis'
    linear system (Eq. 6.38-6.42) solved here independently."""
    rng = np.random.default_rng(3)
    t = np.cumsum(rng.uniform(0.5, 2.0, 9)) - 0.5
    y = rng.normal(size=(9, 2))
    ts, pos, vel = motion_profile(y, t, rate=1000.0)
    assert ts[0] == t[0] and ts[-1] == t[-1]
    np.testing.assert_allclose(vel[0], 0, atol=1e-12)
    np.testing.assert_allclose(vel[-1], 0, atol=1e-12)
    n = len(t)
    h = np.diff(t)
    A = np.zeros((n, n))
    rhs = np.zeros((n, 2))
    A[0, :2] = [2 * h[0], h[0]]
    rhs[0] = 6 * (y[1] - y[0]) / h[0]
    A[-1, -2:] = [h[-1], 2 * h[-1]]
    rhs[-1] = -6 * (y[-1] - y[-2]) / h[-1]
    for k in range(1, n - 1):
        A[k, k - 1:k + 2] = [h[k - 1], 2 * (h[k - 1] + h[k]), h[k]]
        rhs[k] = 6 * ((y[k + 1] - y[k]) / h[k] - (y[k] - y[k - 1]) / h[k - 1])
    M = np.linalg.solve(A, rhs)  # second derivatives at the knots
    # the profile's samples against the cubics (Eq. 6.29, 6.32-6.35) from these M
    k = np.clip(np.searchsorted(t, ts, side="right") - 1, 0, n - 2)
    s = (ts - t[k])[:, None]
    a_ = (M[k + 1] - M[k]) / (6 * h[k][:, None])
    c_ = (y[k + 1] - y[k]) / h[k][:, None] - h[k][:, None] * (M[k + 1] + 2 * M[k]) / 6
    np.testing.assert_allclose(pos, a_ * s ** 3 + M[k] / 2 * s ** 2 + c_ * s + y[k], atol=1e-9)
    np.testing.assert_allclose(vel, 3 * a_ * s ** 2 + M[k] * s + c_, atol=1e-9)


def test_transcription_table_and_defaults():
    raw = read_toml(SCENARIOS_DIR / "mopick_test.toml")
    sc = scenario_from_dict(copy.deepcopy(raw), "t.toml", SCENARIOS_DIR)
    assert sc.transcription.steps == 47 and sc.transcription.waypoint_steps == (8, 32, 47)
    assert sc.transcription.dt == 0.75 and sc.transcription.profile_time == 85.0
    for mut, field, words in [({"steps": 47.0}, "transcription.steps", "integer"),
                              ({"waypoint_steps": [8, 8, 47]}, "transcription.waypoint_steps", "increase"),
                              ({"waypoint_steps": [8, 47]}, "transcription.waypoint_steps", "one step per way-point"),
                              ({"waypoint_steps": [8, 32, 46]}, "transcription.waypoint_steps", "last"),
                              ({"dt": "0.5"}, "transcription.dt", "number"),
                              ({"k3": True}, "transcription.k3", "number"),
                              ({"stpes": 3}, "transcription.stpes", "unknown field")]:
        r = copy.deepcopy(raw)
        r["transcription"].update(mut)
        with pytest.raises(InputError) as exc:
            scenario_from_dict(r, "bad.toml", SCENARIOS_DIR)
        msg = str(exc.value)
        assert msg.startswith("bad.toml: ") and field in msg and words in msg, msg
    # without the table: N from the path length, way-point steps proportional to distance
    r = copy.deepcopy(raw)
    r.pop("transcription")
    bare = scenario_from_dict(r, "t.toml", SCENARIOS_DIR)
    assert bare.transcription is None
    ws = default_waypoint_steps(bare, 0.12)
    pts = [bare.start.platform] + [w.platform for w in bare.waypoints]
    d = [np.linalg.norm(q - p) for p, q in zip(pts, pts[1:])]
    assert np.diff(np.r_[1, ws]).tolist() == [int(np.ceil(x / 0.12)) for x in d]
    ws47 = default_waypoint_steps(bare, 0.12, steps=47)
    assert ws47[-1] == 47 and np.allclose(np.diff(np.r_[1, ws47]), np.array(d) / sum(d) * 46, atol=1.0)


def _invalid_edges(sc, path) -> list[int]:
    """1-based end steps of the edges that ``ValidityChecker.motion`` rejects, each edge
    checked with the payload of the segment of its end state."""
    pay = sc.payloads()
    checkers = {}
    cf = path.configurations()
    bad = []
    for e in range(len(cf) - 1):
        load = pay[path.states[e + 1].segment]
        ch = checkers.setdefault(load, ValidityChecker(sc, load))
        if not ch.motion(cf[e], cf[e + 1]):
            bad.append(e + 2)
    return bad


@pytest.mark.parametrize("name", list(THESIS))
def test_every_edge_passes_the_validity_checker(solved, name):
    """The straight motion between consecutive states is valid too (the swept rows), not
    only the states: before them, a base cut through a pillar (mopick_test) or the crate
    (mopick_experiment) between two valid states."""
    sc, path = solved[name]
    assert path.ok, path.reason
    assert _invalid_edges(sc, path) == []
    assert path.extra["edges_checked"] == len(path.states) - 1 and path.extra["edges_invalid"] == 0


@pytest.mark.parametrize("name", list(THESIS))
def test_hybrid_paths_have_valid_edges(name):
    from planner.planning.hybrid import plan_hybrid

    sc = load_scenario(name)
    path = plan_hybrid(sc, seed=1, time_limit=30.0)  # the whole run's budget, seed and build included
    assert path.planner == "hybrid" and path.ok, path.reason
    assert path.extra["seed_path"]["status"] == "exact", path.extra["seed_path"]
    assert path.extra["initial"] == "path from RRTConnect"
    assert _invalid_edges(sc, path) == []


def test_check_rejects_an_edge_through_an_obstacle(solved):
    """The independent check validates the edges: a base moved so that its straight edge
    cuts the crate's corner (both end states clear of it) fails the check on that edge."""
    from planner.planning.transcription.check import check_states
    from planner.planning.transcription.settings import resolve
    from planner.planning.transcription.tables import step_rws

    sc, path = solved["mopick_experiment"]
    st = resolve(sc)
    P, B = _arrays(path)
    rws = step_rws(sc, st.segment_of_step(), st.waypoint_steps)
    rep = check_states(sc, st, P, B, rws, tol=TOL)
    assert rep.ok and rep.edges_checked == len(P) - 1 and rep.edges_invalid == 0
    # M4 at step 5 beside the crate's inflated corner (1.75, 0.25): clear by 2.1 cm, and
    # the edge to its position at step 6 passes the corner 1.3 cm inside its radius
    B[4, 3, :2] = (1.45, 0.45)
    foot = Polygon(sc.obstacles[0].footprint()).buffer(sc.planning.clearance, join_style=2)
    r = sc.robot.bases[3].radius
    assert foot.distance(Point(B[4, 3, :2])) > r and foot.distance(Point(B[5, 3, :2])) > r
    assert foot.distance(LineString([B[4, 3, :2], B[5, 3, :2]])) < r - 0.01
    rep = check_states(sc, st, P, B, rws, tol=TOL)
    assert rep.edges_invalid == 1
    edge = [w for e, w, _ in rep.violations if w.startswith("edge")]
    assert len(edge) == 1 and "edge from step 5" in edge[0] and "base:M4 / obstacle:crate" in edge[0], edge


def test_swept_rows_are_exact_for_a_moving_base():
    """For a base moving between two steps the rows ``n . (m - o) >= R`` (both steps,
    |n| <= 1) hold for some n iff the stadium it sweeps clears the pillar: the best
    direction's least row value is the segment's distance from the pillar's centre minus
    R (shapely), also for chords whose end positions are both clear."""
    from planner.planning.transcription import clearance as clr

    sc = load_scenario("mopick_test")
    items = clr.clearance_items(sc, (0.5, 0.6))
    it = next(i for i in items if i.kind == "base-disc")
    grid = clr.direction_grid(2)
    rng = np.random.default_rng(11)
    chords = 0
    for _ in range(300):
        m0, m1 = it.center + rng.uniform(-1.2, 1.2, (2, 2))
        g0 = clr.Parts(np.zeros(3), [m0] * sc.robot.p, [], [])
        g1 = clr.Parts(np.zeros(3), [m1] * sc.robot.p, [], [])
        # the largest least row value over unit n: the grid's best angle, then refined
        k = int(np.argmax(clr.separation(it, g0, g1, grid)))
        th0, dth = 2 * np.pi * k / len(grid), 2 * np.pi / len(grid)
        res = minimize_scalar(lambda th, g0=g0, g1=g1: -clr.separation(it, g0, g1, np.array([[np.cos(th), np.sin(th)]]))[0],
                              bounds=(th0 - dth, th0 + dth), method="bounded", options={"xatol": 1e-12})
        best = -res.fun
        exact = LineString([m0, m1]).distance(Point(it.center)) - it.R
        assert best == pytest.approx(exact, abs=1e-7), (m0, m1)
        ends_clear = min(np.linalg.norm(m0 - it.center), np.linalg.norm(m1 - it.center)) > it.R
        if ends_clear and exact < 0:
            chords += 1
            assert best < 0
    assert chords >= 10
