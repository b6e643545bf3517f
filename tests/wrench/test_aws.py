"""The available wrench set both ways: vertices and Qhull (planner/wrench/aws_vrep.py)
against facets by the generalised hyperplane shifting method (planner/wrench/aws_hrep.py).

AWS = sum_j W_j T_j. On random robots of every platform model (200 per model, with the
base rows; fewer without them, where the AWS is a zonotope) and on degenerate generator
sets (two cables with the same direction, on one line or parallel lines; coplanar anchors):

* every V-representation point satisfies every H-representation facet (1e-9 x the wrench
  scale, the largest |component| of a point);
* every HSM facet is supported by the points (the largest normal . x equals its offset)
  and the supported points span n - 1 dimensions (a facet, not a lower face);
* every Qhull facet plane (scipy's ConvexHull of the points, taken here) is among the HSM
  facets, normals and offsets to 1e-7: the HSM misses no facet; and conversely;
* volumes agree to 1e-6 relative: Qhull's hull of the points, planner's ``aws_hull`` and
  the H-representation's own volume (HalfspaceIntersection + ConvexHull).
"""

from __future__ import annotations

import copy

import numpy as np
import pytest
from scipy.spatial import ConvexHull, QhullError, cKDTree
from hypothesis import event, given, note
from hypothesis import strategies as st

import planner
from planner.model.loader import robot_from_dict
from planner.statics.snapshot import statics_at
from planner.wrench.aws_hrep import aws_facets
from planner.wrench.aws_vrep import aws_hull, aws_points
from planner.wrench.tension_space import tension_spaces

from conftest import (MODELS, base_to_world, examples, hrep_support, hrep_vertices, hull_volume, make_case,
                      planar3_r5_cases, platform_position, platform_rotation, qhull_planes,
                      reference_wrench_matrix, rot_z, sized_cases, zonotope_volume)

TOL = 1e-9
PLANE_TOL = 1e-7
VOLUME_RTOL = 1e-6
#: r values and base counts per model: spatial6 with m = 7..8 cables on 2..4 bases keeps the
#: Qhull reference at a fraction of a second per robot
SIZES = {"point2": ((0, 1, 2, 3), None), "planar3": ((0, 1, 2, 3), None),
         "point3": ((0, 1, 2, 3), None), "spatial6": ((1, 2), (2, 3, 4))}
ROBOTS_PER_MODEL = 200


def cases(model: str):
    r_values, p_values = SIZES[model]
    return sized_cases(model, r_values, p_values)


def check_aws(W: np.ndarray, spaces, m: int, generators: np.ndarray | None = None) -> str:
    """All V-rep / H-rep agreements for one AWS; returns 'empty', 'flat' or 'full'."""
    n = W.shape[0]
    pts = aws_points(W, spaces)
    try:
        hull = aws_hull(W, spaces)
    except QhullError:  # Qhull cannot build this hull (test_aws_hull_on_degenerate_points)
        hull = None
    fac = aws_facets(W, spaces, m)
    if any(sp.empty for sp in spaces):
        assert pts.shape == (0, n) and not hull.full_dimensional
        assert len(fac.offsets) == 0 and fac.normals.shape == (0, n)
        return "empty"
    # the points: every combination of tension-space vertices, mapped by W
    assert len(pts) == np.prod([len(sp.vertices) for sp in spaces])
    if hull is not None:
        np.testing.assert_array_equal(hull.points, pts)
    scale = max(1.0, float(np.abs(pts).max()))
    N, d = fac.normals, fac.offsets
    assert N.shape == (len(d), n) and len(fac.binding) == len(d)
    np.testing.assert_allclose(np.linalg.norm(N, axis=1), 1.0, atol=1e-12)

    rank = np.linalg.matrix_rank(pts - pts[0], tol=1e-9 * scale) if len(pts) > 1 else 0
    if rank < n:
        assert not hull.full_dimensional and hull.volume == 0.0
        assert len(d) == 0, "a flat AWS has no facets"
        return "flat"
    # the references: Qhull's facets and volume computed here. Highly degenerate point sets
    # (many points on each facet) can make Qhull's default options fail; options that
    # allow wide merges (Q12) or joggle (QJ) give wrong or inexact hulls there, so the
    # facet comparison with Qhull is skipped then (the vertex check below still proves
    # that no facet is missing)
    try:
        QN, Qd, v_q = qhull_planes(pts)
        references = {"Qhull": (QN, Qd)}
    except QhullError:
        v_q = None
        references = {}
        event("Qhull failed on the points with its default options")
        if hull is None:
            # known limitation (test_aws_hull_on_degenerate_points): aws_hull raises here
            note("aws_hull raised QhullError on a full-dimensional AWS")
    if v_q is not None and hull is not None:
        assert hull.full_dimensional
        references["aws_hull"] = (hull.normals, hull.offsets)
        assert abs(hull.volume - v_q) <= VOLUME_RTOL * v_q, (hull.volume, v_q)

    # V-rep points inside every H-rep facet
    viol = pts @ N.T - d  # (k, F)
    i, k = np.unravel_index(np.argmax(viol), viol.shape)
    assert viol[i, k] <= TOL * scale, f"point {pts[i]} violates HSM facet {N[k]}, {d[k]} by {viol[i, k]:.3e}"
    # each H-rep facet supported by the points, on an (n - 1)-dimensional face
    top = viol.max(axis=0)
    assert np.all(top >= -TOL * scale), f"HSM facet above the points by {-top.min():.3e}"
    for k in range(len(d)):
        face = pts[viol[:, k] >= -TOL * scale]
        dim = np.linalg.matrix_rank(face - face[0], tol=1e-7 * scale)
        assert dim == n - 1, f"HSM facet {N[k]}, {d[k]} supports a {dim}-dimensional face, not a facet"

    # every Qhull facet is an HSM facet (the HSM misses none), and the other way round
    for name, (AN, Ad) in references.items():
        dn = np.abs(AN[:, None, :] - N[None, :, :]).max(axis=2)  # (Fq, F)
        hit = (dn <= PLANE_TOL) & (np.abs(Ad[:, None] - d[None, :]) <= PLANE_TOL * scale)
        q = int(np.argmin(hit.any(axis=1)))
        assert hit.any(axis=1).all(), (f"{name} facet {AN[q]}, offset {Ad[q]} missing from the HSM "
                                       f"(nearest normal off by {dn[q].min():.3e})")
        k = int(np.argmin(hit.any(axis=0)))
        assert hit.any(axis=0).all(), f"HSM facet {N[k]}, {d[k]} is not a {name} facet"

    # the support functions agree in random directions (HiGHS over the H-rep, the largest
    # e . x over the points): the H-rep polytope contains the points' hull, and a missing
    # facet would make it larger near that facet's normal
    # (where Qhull failed on the points or the H-rep, which the checks against Qhull cover)
    # the H-rep polytope's vertices are AWS points (where Qhull's half-space intersection
    # works): had the HSM missed a facet, the H-rep polytope would have a vertex outside
    # the hull of the points
    VH = hrep_vertices(N, d)
    if VH is None:
        event("Qhull's half-space intersection failed on the H-rep")
    if VH is None or not references:
        E = np.random.default_rng(len(pts)).normal(size=(10 * n, n))
        E /= np.linalg.norm(E, axis=1)[:, None]
        gap = hrep_support(N, d, E) - (pts @ E.T).max(axis=0)
        assert np.abs(gap).max() <= TOL * scale, f"support functions differ by {np.abs(gap).max():.3e}"
    if VH is not None:
        dist, _ = cKDTree(pts).query(VH, p=np.inf)
        assert dist.max() <= PLANE_TOL * scale, (f"H-rep vertex {VH[np.argmax(dist)]} is no AWS point "
                                                 f"({dist.max():.3e} away): a facet is missing")

    # volumes: Qhull's hull of the points, the H-rep's own, the exact zonotope volume
    volumes = {"Qhull(points)": v_q, "aws_hull": hull.volume if hull is not None and hull.full_dimensional else None,
               "H-rep": None if VH is None else hull_volume(VH),
               "zonotope": None if generators is None else zonotope_volume(generators)}
    volumes = {k: v for k, v in volumes.items() if v is not None}
    ref = volumes.get("zonotope", volumes.get("Qhull(points)"))
    if ref is not None:
        for k, v in volumes.items():
            assert abs(v - ref) <= VOLUME_RTOL * ref, f"{k} volume {v} against {ref} ({volumes})"
    return "full"


def check_case(case, with_bases: bool = True) -> str:
    s = statics_at(case.robot, case.config)
    np.testing.assert_allclose(s.W, reference_wrench_matrix(case), atol=1e-12)
    ra = case.robot.arrays
    # without the base rows the AWS is the zonotope of the generators (t_max - t_min) W_i
    gen = None if with_bases else s.W * (ra.t_max - ra.t_min)
    return check_aws(s.W, tension_spaces(case.robot, s, with_bases), case.robot.m, gen)


@pytest.mark.parametrize("model", MODELS)
@examples(ROBOTS_PER_MODEL)
@given(data=st.data())
def test_vrep_and_hrep_agree(model, data):
    case = data.draw(cases(model), label="case")
    event(f"AWS {check_case(case, with_bases=True)}")


@pytest.mark.parametrize("source", [pytest.param(cases(mdl), id=mdl) for mdl in MODELS]
                         + [pytest.param(planar3_r5_cases(), id="planar3-r5")])
@examples(20)
@given(data=st.data())
def test_vrep_and_hrep_agree_cable_limits_only(source, data):
    """The classical CDPR's AWS (a zonotope) the same way."""
    case = data.draw(source, label="case")
    check_case(case, with_bases=False)


@examples(25)
@given(data=st.data())
def test_vrep_and_hrep_agree_planar3_r5(data):
    """4 bases, 8 cables, planar3 (r = 5) with the base rows."""
    check_case(data.draw(planar3_r5_cases(), label="case"), with_bases=True)


# ---------------------------------------------------------------------------------------
# degenerate generator sets


def _world_exit_to_local(pose: np.ndarray, world: np.ndarray) -> list[float]:
    """Base-frame coordinates of a world point (inverse of base_to_world)."""
    d = np.asarray(world, dtype=float) - np.array([pose[0], pose[1], 0.0])
    return (rot_z(pose[2]).T @ d).tolist()


def degenerate_case(case, kind: str, rng: np.random.Generator):
    """The case with a degenerate generator set (same configuration):

    * ``same_line``: cable k's anchor is cable i's and its exit lies on cable i's line
      (0.6 to 1.4 times as far): both have the same direction and the same W column;
    * ``parallel``: cable k keeps its anchor, its exit is moved so that its direction is
      cable i's (parallel lines: the same force column, another moment);
    * ``coplanar``: every anchor in the platform's z = 0 plane (for planar3 on its x axis).
    """
    spec = copy.deepcopy(case.spec)
    cables = spec["cables"]
    names = [b["name"] for b in spec["bases"]]
    pos = platform_position(case.model, case.platform)
    R = platform_rotation(case.model, case.platform)
    if kind == "coplanar":
        for c in cables:
            an = list(c.get("anchor", [0.0, 0.0, 0.0]))
            an[2] = 0.0
            if case.model == "spatial6":
                an[:2] = rng.uniform(-0.3, 0.3, 2).tolist()
            c["anchor"] = an
    else:
        i, k = rng.choice(len(cables), 2, replace=False)
        ci, ck = cables[i], cables[k]
        bi = pos + R @ np.asarray(ci.get("anchor", [0, 0, 0]), dtype=float)
        ai = base_to_world(case.bases[names.index(ci["base"])], ci["exit"])
        if kind == "same_line":
            ck["anchor"] = list(ci.get("anchor", [0.0, 0.0, 0.0]))
            new_exit = bi + rng.uniform(0.6, 1.4) * (ai - bi)
        else:
            bk = pos + R @ np.asarray(ck.get("anchor", [0, 0, 0]), dtype=float)
            new_exit = bk + rng.uniform(0.6, 1.4) * (ai - bi)
        ck["exit"] = _world_exit_to_local(case.bases[names.index(ck["base"])], new_exit)
    robot = robot_from_dict(spec, source=f"<{kind} variant>")
    config = planner.Configuration.of(robot, case.platform, case.bases)
    out = copy.copy(case)
    out.spec, out.robot, out.config = spec, robot, config
    return out


KINDS = {"point2": ("same_line",), "planar3": ("same_line", "parallel", "coplanar"),
         "point3": ("same_line",), "spatial6": ("same_line", "parallel", "coplanar")}


def run_degenerate(model, kind, with_bases, data):
    r_values, p_values = SIZES[model]
    case = data.draw(sized_cases(model, tuple(r for r in r_values if r >= 1), p_values), label="case")
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1), label="variant seed"))
    dcase = degenerate_case(case, kind, rng)
    s = statics_at(dcase.robot, dcase.config)
    if kind != "coplanar":
        # two equal columns (same_line), or two equal force parts (parallel)
        rows = slice(None) if kind == "same_line" else slice(0, 2 if model == "planar3" else 3)
        cols = s.W[rows].T
        assert any(np.allclose(cols[a], cols[b], atol=1e-9) for a in range(len(cols)) for b in range(a))
    check_case(dcase, with_bases)


@pytest.mark.parametrize("with_bases", [True, False], ids=["mcdpr", "cdpr"])
@pytest.mark.parametrize("model,kind", [(mdl, k) for mdl in ("point2", "planar3", "point3")
                                        for k in KINDS[mdl]])
@examples(25)
@given(data=st.data())
def test_degenerate_generators(model, kind, with_bases, data):
    """Same-direction cables (one line or parallel lines) and coplanar anchors (planar3:
    collinear): the HSM skips rank-deficient generator sets and still finds every facet.
    (For point platforms only the direction matters: 'same_line' covers parallel cables.)"""
    run_degenerate(model, kind, with_bases, data)


@pytest.mark.parametrize("with_bases", [True, False], ids=["mcdpr", "cdpr"])
@pytest.mark.parametrize("kind", KINDS["spatial6"])
@examples(12)
@given(data=st.data())
def test_degenerate_generators_spatial6(kind, with_bases, data):
    """As above for spatial6 (m = 7..8 on 2..4 bases)."""
    run_degenerate("spatial6", kind, with_bases, data)


MOPICK_BASES = [[1.5, 1.5, 0.0], [-1.5, 1.5, 0.0], [-1.5, -1.5, 0.0], [1.5, -1.5, 0.0]]


def test_mopick_zonotope():
    """MoPICK (one cable per base): its AWS is a zonotope with C(4, 2) = 6 normal pairs,
    with or without the base rows."""
    robot = planner.load_robot("mopick")
    s = statics_at(robot, planner.Configuration.of(robot, [0.4, 0.4, 0.4], MOPICK_BASES))
    for wb in (True, False):
        spaces = tension_spaces(robot, s, wb)
        assert check_aws(s.W, spaces, robot.m) == "full"
        assert len(aws_facets(s.W, spaces, robot.m).offsets) == 12




def test_flat_aws_has_no_facets():
    """MoPICK with the platform at the exits' height (1.2 m): every cable is horizontal,
    W has rank 2, the AWS is flat: no facets, either way."""
    robot = planner.load_robot("mopick")
    s = statics_at(robot, planner.Configuration.of(robot, [0.4, 0.4, 1.2], MOPICK_BASES))
    assert np.linalg.matrix_rank(s.W) == 2
    for wb in (True, False):
        assert check_aws(s.W, tension_spaces(robot, s, wb), robot.m) == "flat"


@pytest.mark.xfail(strict=True, reason=(
    "planner/wrench/aws_vrep.py aws_hull: a QhullError from ConvexHull(pts) with default "
    "options (a topology error on a degenerate but full-dimensional point set) is taken to "
    "mean 'flat' (now: retried on de-duplicated points, then raised, still not built), so capacity_margin(method="
    "'hull') returns -inf 'aws_empty_or_flat'; joggled Qhull (QJ) builds the hull"))
def test_aws_hull_on_degenerate_points():
    """A spatial6 robot with two cables on one line (equal W columns): 320 points of rank
    6 on which Qhull's default options fail; the HSM's H-representation has vertices among
    the points and a volume; aws_hull should give the same volume, not 'flat'."""
    case = make_case("spatial6", 2, 1068, p=3, friendly=True)
    dcase = degenerate_case(case, "same_line", np.random.default_rng(12079))
    s = statics_at(dcase.robot, dcase.config)
    spaces = tension_spaces(dcase.robot, s)
    pts = aws_points(s.W, spaces)
    assert np.linalg.matrix_rank(pts - pts[0]) == 6
    with pytest.raises(QhullError):
        ConvexHull(pts)
    fac = aws_facets(s.W, spaces, dcase.robot.m)
    VH = hrep_vertices(fac.normals, fac.offsets)
    v_h = hull_volume(VH)
    assert v_h is not None and v_h > 0
    hull = aws_hull(s.W, spaces)
    assert hull.full_dimensional and abs(hull.volume - v_h) <= VOLUME_RTOL * v_h
