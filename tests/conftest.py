"""Shared test support: random MCDPR robots for every platform model, reference LPs and
independent geometry helpers.

Random robots are built as plain dicts (the format of a robot file) and go through
``robot_from_dict``, so every random case also exercises the loader. A case is drawn by
hypothesis as (platform model, redundancy r, seed, friendly); every continuous value
comes from ``numpy.random.default_rng(seed)``, so a failing example prints everything
needed to rebuild it: ``make_case(model, r, seed, p=None, friendly=False)``.

Platform models: point2 and planar3 robots live in the x-z plane (bases on the x axis
facing +x or -x, exits and anchors at y = 0); point3 and spatial6 bases stand around the
platform at random yaw. Every base has a random strictly convex CCW contact polygon
(rectangle, jittered ellipse or hull of random points), a com strictly inside it, random
mass and friction (sometimes infinite); cables get random exits, anchors and tension
limits; m = n + r with r in 0..3, plus a 4-base 8-cable planar3 robot (r = 5).

The helpers here deliberately do not call planner code other than ``robot_from_dict``,
``Configuration.of`` and ``statics_at`` (the thing under test for the TDA): the reference
values are computed with numpy, scipy and shapely from the robot dict.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

import numpy as np
from hypothesis import HealthCheck, assume, settings
from hypothesis import strategies as st
from scipy.optimize import linprog
from scipy.spatial.transform import Rotation

import planner
from planner.model.loader import robot_from_dict

# the CLI's first-run compile notices (planner.kernels) would land in the stderr that tests
# compare; tests of the notices themselves run the CLI in a subprocess without this
os.environ.setdefault("MCDPR_COMPILE_NOTICE", "0")

# ---------------------------------------------------------------------------------------
# hypothesis: no deadline (numba compiles on first call); example counts are set per test
# with ``examples(n)``, sized so the whole suite stays well under two minutes on 2 cores.
#
# Profiles (HYPOTHESIS_PROFILE picks one; by default "ci" when the CI variable is set, as CI
# sets it, else "dev"):
#   ci        derandomized: the same commit always draws the same cases, so a CI run
#             fails only on a change, never on a newly drawn case;
#   dev       random draws on every run (what a developer runs locally);
#   thorough  random draws, for releases and for hunting cases; with
#             HYPOTHESIS_EXAMPLES_FACTOR=10 ten times as many examples (see the README).
# Every profile prints the reproduce blob of a failing example.
_COMMON = dict(deadline=None, print_blob=True, suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("ci", derandomize=True, database=None, **_COMMON)
settings.register_profile("dev", **_COMMON)
settings.register_profile("thorough", **_COMMON)
HYPOTHESIS_PROFILE = os.environ.get("HYPOTHESIS_PROFILE") or ("ci" if os.environ.get("CI") else "dev")
settings.load_profile(HYPOTHESIS_PROFILE)
EXAMPLES_FACTOR = float(os.environ.get("HYPOTHESIS_EXAMPLES_FACTOR", "1"))


def examples(n: int, **kw):
    """``settings(max_examples=n, **kw)`` with n scaled by HYPOTHESIS_EXAMPLES_FACTOR."""
    return settings(max_examples=max(1, int(round(n * EXAMPLES_FACTOR))), **kw)


MODELS = ("point2", "planar3", "point3", "spatial6")
N_OF = {"point2": 2, "planar3": 3, "point3": 3, "spatial6": 6}
PLANAR = ("point2", "planar3")
WRENCH_ROWS = {"point2": [0, 2], "planar3": [0, 2, 4], "point3": [0, 1, 2],
               "spatial6": [0, 1, 2, 3, 4, 5]}


# ---------------------------------------------------------------------------------------
# random robots


def ccw_polygon(rng: np.random.Generator) -> np.ndarray:
    """A random strictly convex counter-clockwise polygon (k, 2) around the origin-ish.

    Three kinds: a rectangle, k points on a random ellipse at jittered angles, or the
    convex hull of random points (scipy lists 2-D hull vertices counter-clockwise).
    """
    kind = rng.integers(3)
    centre = rng.uniform(-0.05, 0.05, 2)
    if kind == 0:
        hx, hy = rng.uniform(0.15, 0.6, 2)
        P = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
    elif kind == 1:
        k = int(rng.integers(3, 9))
        base = np.arange(k) * 2 * np.pi / k
        ang = base + rng.uniform(-0.3, 0.3, k) * (2 * np.pi / k)
        a, b = rng.uniform(0.15, 0.6, 2)
        rot = rng.uniform(0, np.pi)
        E = np.c_[a * np.cos(ang), b * np.sin(ang)]
        c, s = np.cos(rot), np.sin(rot)
        P = E @ np.array([[c, s], [-s, c]])
    else:
        from scipy.spatial import ConvexHull
        while True:
            pts = rng.uniform(-0.5, 0.5, (int(rng.integers(5, 12)), 2))
            hull = ConvexHull(pts)
            P = pts[hull.vertices]
            if len(P) >= 3 and polygon_is_strictly_convex(P, 1e-3):
                break
    return P + centre


def polygon_is_strictly_convex(P: np.ndarray, margin: float = 0.0) -> bool:
    e = np.roll(P, -1, axis=0) - P
    f = np.roll(e, -1, axis=0)
    turn = e[:, 0] * f[:, 1] - e[:, 1] * f[:, 0]
    return bool(np.all(turn > margin * np.max(np.linalg.norm(e, axis=1)) ** 2))


def interior_point(rng: np.random.Generator, P: np.ndarray, shrink: float = 0.8) -> np.ndarray:
    """A random point strictly inside the convex polygon P."""
    wts = rng.dirichlet(np.ones(len(P)))
    q = wts @ P
    return P.mean(axis=0) + shrink * (q - P.mean(axis=0))


@dataclass(eq=False)
class RobotCase:
    """A random robot (its dict and the loaded Robot) and a random configuration."""

    model: str
    r: int
    seed: int
    spec: dict = field(repr=False)
    robot: planner.Robot = field(repr=False)
    platform: np.ndarray = field(repr=False)
    bases: np.ndarray = field(repr=False)
    config: planner.Configuration = field(repr=False)
    p_arg: int | None = None
    friendly: bool = False
    #: external wrench (6,) on the platform, passed to tension_distribution (None: weight only)
    external: np.ndarray | None = field(default=None, repr=False)

    def __repr__(self) -> str:  # what hypothesis prints for a falsifying example
        return (f"make_case({self.model!r}, {self.r}, {self.seed}, p={self.p_arg}, "
                f"friendly={self.friendly})  # p={self.robot.p} m={self.robot.m}")

    def _repr_pretty_(self, printer, cycle):  # hypothesis' pretty printer
        printer.text(repr(self))


def _distribute(rng, m: int, p: int) -> list[int]:
    """Base index of each of m cables over p bases, every base carrying at least one."""
    owners = list(range(p)) + list(rng.integers(0, p, m - p))
    rng.shuffle(owners)
    return sorted(int(o) for o in owners)


def make_spec(model: str, r: int, seed: int, p: int | None = None, friendly: bool = False):
    """A random robot dict, platform pose and base poses for ``model`` with m = n + r.

    ``friendly`` draws heavier bases, a lighter platform, stronger cables and a platform
    below the exit points, so that more of the tension sets are non-empty.
    """
    rng = np.random.default_rng(seed)
    n = N_OF[model]
    m = n + r
    if p is None:
        p = int(rng.integers(1, min(4, m) + 1))
    planar = model in PLANAR
    owners = _distribute(rng, m, p)

    bases, poses = [], []
    if planar:
        xs = np.sort(rng.uniform(-3.5, 3.5, p))
        xs = xs + np.arange(p) * 1.5 - 0.75 * (p - 1)  # keep them apart
    for j in range(p):
        contacts = ccw_polygon(rng)
        com2 = interior_point(rng, contacts)
        friction = math.inf if rng.random() < 0.2 else float(rng.uniform(0.2, 1.0))
        bases.append({
            "name": f"B{j + 1}",
            "mass": float(np.exp(rng.uniform(np.log(20.0 if friendly else 5.0), np.log(300.0)))),
            "com": [float(com2[0]), float(com2[1]), float(rng.uniform(0.1, 1.0))],
            "contacts": contacts.tolist(),
            "friction": friction,
            "radius": 0.7,
            "height": 1.0,
            "mobility": "holonomic",
            "speed": 0.5,
            "yaw_rate": 1.0,
        })
        if planar:
            poses.append([float(xs[j]), 0.0, float(rng.choice([0.0, np.pi]))])
        else:
            ang = 2 * np.pi * j / p + rng.uniform(-0.4, 0.4)
            rad = rng.uniform(1.5, 2.5) if friendly else rng.uniform(1.5, 4.0)
            poses.append([rad * np.cos(ang), rad * np.sin(ang), float(rng.uniform(-np.pi, np.pi))])
    poses = np.array(poses, dtype=float)

    cables = []
    centre = poses[:, :2].mean(axis=0)
    for i, j in enumerate(owners):
        if planar:
            ex = [float(rng.uniform(-0.5, 0.5)), 0.0, float(rng.uniform(0.3, 3.5))]
        else:
            ex = [float(rng.uniform(-0.4, 0.4)), float(rng.uniform(-0.4, 0.4)),
                  float(rng.uniform(2.0 if friendly else 0.3, 3.0))]
        if model == "planar3":
            an = [float(rng.uniform(-0.3, 0.3)), 0.0, float(rng.uniform(-0.3, 0.3))]
        elif model == "spatial6" and friendly and p > 1:
            # anchors on the side of the platform facing the cable's base (as on real robots)
            d = poses[j, :2] - centre
            d = d / max(np.linalg.norm(d), 1e-9)
            an = [*(0.25 * d + rng.uniform(-0.12, 0.12, 2)), float(rng.uniform(0.0, 0.2))]
        elif model == "spatial6":
            an = rng.uniform(-0.3, 0.3, 3).tolist()
        else:
            an = rng.uniform(-0.1, 0.1, 3).tolist() if rng.random() < 0.3 else [0.0, 0.0, 0.0]
            if model == "point2":
                an[1] = 0.0
        t_min = 0.0 if rng.random() < 0.4 else float(rng.uniform(0.0, 1.0 if friendly else 5.0))
        t_max = t_min + float(np.exp(rng.uniform(np.log(100.0 if friendly else 20.0), np.log(600.0))))
        cables.append({"name": f"c{i + 1}", "base": f"B{j + 1}", "exit": ex, "anchor": an,
                       "tension": [t_min, t_max], "speed": 1.0, "length": [0.0, 20.0]})

    com = rng.uniform(-0.2, 0.2, 3)
    if friendly and model == "spatial6":  # hanging below the anchors, like a pendulum
        com = np.r_[rng.uniform(-0.1, 0.1, 2), rng.uniform(-0.3, -0.1)]
    if planar:
        com[1] = 0.0
    m_lo, m_hi = (1.0, 10.0) if friendly else (0.5, 20.0)
    mass = float(np.exp(rng.uniform(np.log(m_lo), np.log(m_hi))))
    spec = {"name": f"random-{model}-r{r}-{seed}", "gravity": 9.81,
            "platform": {"model": model, "mass": mass, "com": com.tolist()},
            "bases": bases, "cables": cables}

    cx, cy = poses[:, 0].mean(), poses[:, 1].mean()
    if friendly:  # below the exits (well below for spatial6: steeper cables)
        z_hi = max(0.3, (0.5 if model == "spatial6" else 0.8) * min(c["exit"][2] for c in cables))
    else:
        z_hi = 2.5
    if model == "point2":
        pose = [cx + rng.uniform(-1.0, 1.0), rng.uniform(0.2, z_hi)]
    elif model == "planar3":
        pose = [cx + rng.uniform(-1.0, 1.0), rng.uniform(0.2, z_hi), rng.uniform(-0.4, 0.4)]
    elif model == "point3":
        pose = [cx + rng.uniform(-0.8, 0.8), cy + rng.uniform(-0.8, 0.8), rng.uniform(0.2, z_hi)]
    else:
        pose = [cx + rng.uniform(-0.8, 0.8), cy + rng.uniform(-0.8, 0.8), rng.uniform(0.2, z_hi),
                *rng.uniform(-0.3, 0.3, 3)]
    return spec, np.array(pose, dtype=float), poses


def make_case(model: str, r: int, seed: int, p: int | None = None,
              friendly: bool = False) -> RobotCase:
    spec, pose, poses = make_spec(model, r, seed, p, friendly)
    robot = robot_from_dict(spec, source=f"<random {model} r={r} seed={seed}>")
    config = planner.Configuration.of(robot, pose, poses)
    case = RobotCase(model, r, seed, spec, robot, pose, poses, config, p, friendly)
    if friendly and model == "spatial6":
        # Randomly placed 6-DoF platforms can rarely balance their own weight (a few per
        # cent of the cases). Friendly spatial cases add an external wrench on the platform
        # that makes random tensions t0 inside the cable limits a solution of W t = w; the
        # base conditions may still make the set empty.
        rng = np.random.default_rng([seed, 1])
        a, b, u, L = reference_geometry(case)
        pos = platform_position(model, pose)
        ra = robot.arrays
        t0 = ra.t_min + rng.uniform(0.02, 0.3, robot.m) * (ra.t_max - ra.t_min)
        W6 = np.vstack([u.T, np.cross(b - pos, u).T])
        case.external = -(W6 @ t0) - weight_wrench6(case)
    return case


@st.composite
def robot_cases(draw, models=MODELS, r_values=(0, 1, 2, 3), feasible: bool = False,
                base_conditions: bool = True, p: int | None = None):
    """Hypothesis strategy: a random :class:`RobotCase`.

    By default a mix of plain random robots (mostly empty tension sets) and "friendly"
    ones (heavier bases, lighter platform, stronger cables, more often non-empty). With
    ``feasible=True`` only cases whose tension set clearly has an interior (LP slack >
    NEAR_BOUNDARY, with the base rows unless ``base_conditions=False``): friendly robots
    are drawn from seed, seed + 1, ... until one qualifies.
    """
    model = draw(st.sampled_from(models), label="model")
    r = draw(st.sampled_from(r_values), label="r")
    seed = draw(st.integers(0, 2**32 - 100), label="seed")
    if not feasible:
        return make_case(model, r, seed, p=p, friendly=draw(st.booleans(), label="friendly"))
    for k in range(100):
        case = make_case(model, r, seed + k, p=p, friendly=True)
        s, W, w, G, h = problem_of(case, base_conditions)
        if not well_conditioned(W):
            continue
        scale = tension_scale(case.robot)
        if lp_max_slack(W, w, G, h, cap=scale) > NEAR_BOUNDARY * scale:
            return case
    assume(False)


def planar3_r5_cases(feasible: bool = False, base_conditions: bool = True):
    """A 4-base, 8-cable planar3 robot (r = 5; every base carries at least one cable)."""
    return robot_cases(models=("planar3",), r_values=(5,), feasible=feasible,
                       base_conditions=base_conditions, p=4)


# ---------------------------------------------------------------------------------------
# independent geometry (numpy/scipy only, from the robot dict)


def rot_z(yaw: float) -> np.ndarray:
    return Rotation.from_euler("z", yaw).as_matrix()


def platform_rotation(model: str, pose: np.ndarray) -> np.ndarray:
    """R of the platform frame: identity for point models, Ry(theta) for planar3 and
    Rz(yaw) Ry(pitch) Rx(roll) for spatial6."""
    if model == "planar3":
        return Rotation.from_euler("y", pose[2]).as_matrix()
    if model == "spatial6":
        roll, pitch, yaw = pose[3:6]
        return (Rotation.from_euler("z", yaw) * Rotation.from_euler("y", pitch)
                * Rotation.from_euler("x", roll)).as_matrix()
    return np.eye(3)


def platform_position(model: str, pose: np.ndarray) -> np.ndarray:
    if model in PLANAR:
        return np.array([pose[0], 0.0, pose[1]])
    return np.array(pose[:3], dtype=float)


def base_to_world(pose: np.ndarray, local) -> np.ndarray:
    """World point of a base-frame point (2- or 3-vector; z = 0 for 2-vectors)."""
    local = np.asarray(local, dtype=float)
    loc3 = np.r_[local, 0.0] if local.shape[0] == 2 else local
    return np.array([pose[0], pose[1], 0.0]) + rot_z(pose[2]) @ loc3


def reference_geometry(case: RobotCase):
    """Exits, anchors (m, 3), unit vectors u = (a - b)/|a - b| and lengths, from the dict."""
    spec = case.spec
    names = [b["name"] for b in spec["bases"]]
    pos = platform_position(case.model, case.platform)
    R = platform_rotation(case.model, case.platform)
    a = np.array([base_to_world(case.bases[names.index(c["base"])], c["exit"]) for c in spec["cables"]])
    b = np.array([pos + R @ np.asarray(c.get("anchor", [0, 0, 0]), dtype=float) for c in spec["cables"]])
    d = a - b
    L = np.linalg.norm(d, axis=1)
    return a, b, d / L[:, None], L


def weight_wrench6(case: RobotCase, payload: float = 0.0) -> np.ndarray:
    """The weight of platform plus payload as a wrench (6,) about the platform origin."""
    spec = case.spec
    mass = spec["platform"]["mass"] + payload
    R = platform_rotation(case.model, case.platform)
    rG = R @ np.asarray(spec["platform"].get("com", [0, 0, 0]), dtype=float)
    F = np.array([0.0, 0.0, -mass * spec.get("gravity", 9.81)])
    return np.r_[F, np.cross(rG, F)]


def reference_wrench(case: RobotCase, payload: float = 0.0, external="case") -> np.ndarray:
    """w (n,) the cables must supply: minus the weight (at the com) and the external wrench
    (by default the case's own)."""
    if isinstance(external, str):
        external = case.external
    ext = np.zeros(6) if external is None else np.asarray(external, dtype=float)
    w6 = -(weight_wrench6(case, payload) + ext)
    return w6[WRENCH_ROWS[case.model]]


def tda(case: RobotCase, base_conditions: bool = True):
    """planner's tension distribution for a case (with the case's external wrench)."""
    from planner.tensions import tension_distribution
    return tension_distribution(case.robot, case.config, external=case.external,
                                base_conditions=base_conditions)


def tension_scale(robot) -> float:
    return max(1.0, float(robot.arrays.t_max.max()))


# ---------------------------------------------------------------------------------------
# reference linear programs


def lp_max_slack(W, w, G, h, cap: float) -> float:
    """Largest s with ``W t = w`` and ``G_k t + s |G_k| <= h_k`` for all rows (s <= cap);
    -inf when even that is infeasible (zero rows with negative h, or W t = w unsolvable).

    s > 0: the constraint set has an interior (strictly feasible); s < 0: it is empty,
    and every t violates some row by at least |s| (in tension units, rows normalised).
    """
    W = np.asarray(W, float)
    G = np.asarray(G, float)
    n, m = W.shape
    norms = np.linalg.norm(G, axis=1)
    c = np.zeros(m + 1)
    c[-1] = -1.0
    res = linprog(c, A_ub=np.hstack([G, norms[:, None]]), b_ub=np.asarray(h, float),
                  A_eq=np.hstack([W, np.zeros((n, 1))]), b_eq=np.asarray(w, float),
                  bounds=[(None, None)] * m + [(None, cap)], method="highs")
    if res.status == 2:
        return -math.inf
    assert res.status == 0, res.message
    return float(res.x[-1])


#: a constraint set whose LP slack is within this (times the largest tension bound) of zero
#: is "near the boundary": there the answer of any floating-point method (the TDA's
#: tolerances 1e-10, HiGHS's 1e-7 primal feasibility tolerance) may go either way, so
#: property tests do not compare feasibility there.
NEAR_BOUNDARY = 1e-7


def well_conditioned(W, ratio: float = 1e-6) -> bool:
    s = np.linalg.svd(np.asarray(W, float), compute_uv=False)
    return bool(s[-1] > ratio * s[0])


def own_lambda(W, w, G, h):
    """An independent parametrisation t = tP + N lam of W t = w (scipy null space, lstsq
    minimum-norm particular solution) and the rows A lam <= b."""
    from scipy.linalg import lstsq, null_space
    N = null_space(np.asarray(W, float))
    tP = lstsq(np.asarray(W, float), np.asarray(w, float))[0]
    return tP, N, G @ N, h - G @ tP


def own_chebyshev(A, b, cap: float):
    """Centre and radius of the largest ball in A lam <= b (rows with A_k = 0 skipped)."""
    norms = np.linalg.norm(A, axis=1)
    keep = norms > 0
    r = A.shape[1]
    c = np.zeros(r + 1)
    c[-1] = -1
    res = linprog(c, A_ub=np.hstack([A[keep], norms[keep, None]]), b_ub=b[keep],
                  bounds=[(None, None)] * r + [(None, cap)], method="highs")
    assert res.status == 0, res.message
    return res.x[:r], float(res.x[-1])


def problem_of(case: RobotCase, base_conditions: bool = True):
    """(Statics, W, w, G, h) of a case, w and the row selection computed by the test."""
    from planner.statics.snapshot import statics_at
    s = statics_at(case.robot, case.config, with_bases=base_conditions)
    R = len(s.h) if base_conditions else 2 * case.robot.m
    return s, s.W, reference_wrench(case), s.G[:R], s.h[:R]


# ---------------------------------------------------------------------------------------
# wrench analysis (tests/wrench: tension spaces, AWS, capacity margin, workspace): random
# cases of a chosen size, vertex enumeration by brute force, Qhull planes and H-rep volumes,
# all independent of planner.wrench.


@st.composite
def sized_cases(draw, model: str, r_values=(0, 1, 2, 3), p_values=None, friendly=None):
    """A random :class:`RobotCase` of ``model`` with r from ``r_values`` and p from
    ``p_values`` (None: the generator's choice; p is clipped to m); ``friendly`` None draws
    it."""
    r = draw(st.sampled_from(r_values), label="r")
    seed = draw(st.integers(0, 2**32 - 100), label="seed")
    p = None
    if p_values is not None:
        p = min(draw(st.sampled_from(p_values), label="p"), N_OF[model] + r)
    fr = draw(st.booleans(), label="friendly") if friendly is None else friendly
    return make_case(model, r, seed, p=p, friendly=fr)


def reference_wrench_matrix(case: RobotCase) -> np.ndarray:
    """W (n, m) from the independent cable geometry: columns [u; (b - p) x u], the platform
    model's rows."""
    a, b, u, L = reference_geometry(case)
    pos = platform_position(case.model, case.platform)
    W6 = np.vstack([u.T, np.cross(b - pos, u).T])
    return W6[WRENCH_ROWS[case.model]]


def unique_points(P: np.ndarray, tol: float) -> np.ndarray:
    """Merge points closer than ``tol`` (max norm): of every such pair the later one is
    dropped (unless already dropped), first occurrences kept, order kept."""
    from scipy.spatial import cKDTree

    P = np.asarray(P, dtype=float)
    if len(P) <= 1:
        return P
    pairs = cKDTree(P).query_pairs(tol, p=np.inf, output_type="ndarray")
    keep = np.ones(len(P), dtype=bool)
    for i, j in pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))] if len(pairs) else ():
        if keep[i]:
            keep[j] = False
    return P[keep]


def brute_force_vertices(A: np.ndarray, b: np.ndarray, tol: float, cond: float = 1e-9) -> np.ndarray:
    """Vertices (k, d) of the bounded polytope {x : A x <= b}: solve every d-row subset
    whose matrix is non-singular (smallest singular value > ``cond`` x largest), keep the
    solutions that satisfy every row to ``tol`` and merge those closer than ``tol``."""
    import itertools

    A = np.asarray(A, dtype=float)
    b = np.asarray(b, dtype=float)
    R, d = A.shape
    combos = np.array(list(itertools.combinations(range(R), d)), dtype=np.int64).reshape(-1, d)
    found = [np.zeros((0, d))]
    for chunk in np.array_split(combos, max(1, len(combos) // 20000)):
        if len(chunk) == 0:
            continue
        M, rhs = A[chunk], b[chunk]
        s = np.linalg.svd(M, compute_uv=False)
        ok = s[:, -1] > cond * np.maximum(s[:, 0], 1e-300)
        if not ok.any():
            continue
        x = np.linalg.solve(M[ok], rhs[ok][..., None])[..., 0]
        feas = np.all(x @ A.T <= b + tol, axis=1)
        found.append(x[feas])
    return unique_points(np.vstack(found), tol)


def same_point_sets(P: np.ndarray, Q: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray]:
    """(points of P farther than ``tol`` from every point of Q, and the other way round)."""
    P = np.asarray(P, dtype=float)
    Q = np.asarray(Q, dtype=float)
    if len(P) == 0 or len(Q) == 0:
        return P, Q
    D = np.abs(P[:, None, :] - Q[None, :, :]).max(axis=2)
    return P[D.min(axis=1) > tol], Q[D.min(axis=0) > tol]


def qhull_planes(points: np.ndarray, tol: float = 1e-8, options: str | None = None):
    """Facet planes of the convex hull of ``points`` straight from scipy's Qhull: unit
    outward normals (F, n), offsets (F,) with normals @ x <= offsets inside, and the
    volume. The triangulated simplices of one facet are merged by rounding normals and
    offsets (relative to the largest) to ``tol`` (a plane split by the rounding stays
    listed twice, which is harmless for membership tests)."""
    from scipy.spatial import ConvexHull

    hull = ConvexHull(points, qhull_options=options)
    E = hull.equations
    n = points.shape[1]
    N, d = E[:, :n], -E[:, n]
    scale = max(1.0, float(np.abs(d).max()))
    key = np.round(np.hstack([N, d[:, None] / scale]) / tol).astype(np.int64)
    _, idx = np.unique(key, axis=0, return_index=True)
    idx = np.sort(idx)
    return N[idx], d[idx], float(hull.volume)


def hrep_vertices(normals: np.ndarray, offsets: np.ndarray) -> np.ndarray | None:
    """Vertices (k, n) of {x : normals @ x <= offsets} (bounded, full-dimensional) by
    Qhull's half-space intersection around a Chebyshev centre (HiGHS), with its default
    options, copies closer than 1e-10 (relative) merged; None where Qhull fails or returns
    points that violate the planes (degenerate input)."""
    from scipy.spatial import HalfspaceIntersection, QhullError

    N = np.asarray(normals, dtype=float)
    d = np.asarray(offsets, dtype=float)
    n = N.shape[1]
    c = np.zeros(n + 1)
    c[-1] = -1.0
    res = linprog(c, A_ub=np.hstack([N, np.linalg.norm(N, axis=1)[:, None]]), b_ub=d,
                  bounds=[(None, None)] * n + [(None, None)], method="highs")
    assert res.status == 0 and res.x[-1] > 0, res.message
    scale = max(1.0, float(np.abs(d).max()))
    try:
        V = HalfspaceIntersection(np.hstack([N, -d[:, None]]), res.x[:n]).intersections
    except QhullError:
        return None
    if not (np.all(np.isfinite(V)) and (V @ N.T - d).max() <= 1e-9 * scale):
        return None
    return unique_points(V, 1e-10 * scale)


def hrep_support(normals: np.ndarray, offsets: np.ndarray, directions: np.ndarray) -> np.ndarray:
    """Support function (K,) of {x : normals @ x <= offsets} in each of ``directions``
    (K, n), one HiGHS LP each."""
    N = np.asarray(normals, dtype=float)
    d = np.asarray(offsets, dtype=float)
    out = np.empty(len(directions))
    for k, e in enumerate(directions):
        res = linprog(-np.asarray(e, dtype=float), A_ub=N, b_ub=d,
                      bounds=[(None, None)] * N.shape[1], method="highs")
        assert res.status == 0, res.message
        out[k] = -res.fun
    return out


def hull_volume(points: np.ndarray) -> float | None:
    """Qhull's volume of the hull of ``points`` with its default options, None where Qhull
    fails (degenerate input; options that allow wide merges or joggle the input were seen
    to give volumes off by 1e-3 and 1e-5 relative, so they are not used)."""
    from scipy.spatial import ConvexHull, QhullError

    try:
        return float(ConvexHull(points).volume)
    except QhullError:
        return None


def zonotope_volume(generators: np.ndarray) -> float:
    """Exact volume of the zonotope sum_i [0, 1] g_i (generators (n, m)): the sum of
    |det| over every n-subset of the generators."""
    import itertools

    n, m = generators.shape
    return float(sum(abs(np.linalg.det(generators[:, list(c)]))
                     for c in itertools.combinations(range(m), n)))
