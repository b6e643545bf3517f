"""Available twist set (ATS, thesis 5.2): the platform twists the joints can produce within
their velocity limits.

Exact set. ``ATS = {t : exists q_dot in Q with A t = B q_dot}`` with Q the joint-velocity
box (:mod:`planner.kinematics.first_order`). Equivalently ``A t in Z`` where
``Z = B Q = {B_b q_dot_b + l_dot}`` is a centred zonotope in R^m (generators: the columns of
B_b scaled by the base limits and the cable limits along the axes). So the ATS is the
preimage under A of the section of Z by the n-dimensional subspace range(A):

* m = n, A invertible: the single polytope ``J Q``, ``J = A^-1 B`` (thesis Eq. 5.25);
* m > n: ``{t : c . (A t) <= h_Z(c)}`` over the facets (c, h_Z(c)) of Z. Since range(A)
  runs through the interior of Z (Z contains a box around 0), every facet of the section
  lies in a facet of Z, so these rows are an exact H-representation (with redundant rows,
  dropped by ``facets_only``). Cables without a speed limit add no row.

Thesis sets (Eq. 5.26). For each of the C(m, n) cable subsets s with A_s invertible, the
thesis takes ``P_s = J^s Q = A_s^-1 [B_b,s  I_s] Q``: the twists the base joints and the
cables of s alone can produce, ignoring the other cables' limits. It calls the ATS "the
region bounded by" these polytopes. How they relate to the exact set (tested in
``tests/kinematics``):

    exact ATS  subset of  intersection_s P_s  subset of  union_s P_s.

* Equality with the intersection holds whenever, for every base j, the base's joints move
  its cables like e_j <= n - 1 independent platform twists (B_b,j = A_j T_j, T_j of rank
  e_j, the ``A_j Ad J_bj`` of thesis Eq. 5.19) and every e_j + 1 of its cables lie in an
  invertible subset. Proof: t is feasible iff for each base the convex sets
  ``{w in T_j Q_j : |A_i (t - w)| <= l_i}`` of its cables i intersect; t in every P_s
  makes every n of them intersect, and by Helly's theorem in R^{e_j} every e_j + 1
  suffice. A base's planar motion is a rigid motion, so e_j <= 3 < 6 for ``spatial6``,
  e_j <= 2 < 3 for ``point3`` (only the velocity at the point platform matters) and
  e_j <= 1 for the planar models with bases on the x axis: the four platform models
  always satisfy it (fixed bases trivially: e_j = 0).
* A model whose base joints span n or more twist directions can make the inclusion
  strict (e.g. n = 1, one joint shared by two cables: exact |t| <= 1, each P_s |t| <= 2).
* The union contains twists that need some cable beyond its speed limit, so it
  over-states the ATS: use the exact set (or the intersection) for feasibility.

Units: twist components as in :mod:`planner.kinematics.first_order` (m/s and rad/s mixed).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linprog

from planner.kinematics.first_order import FirstOrderModel
from planner.kinematics.zonotope import facet_mask, hrep_vertices, zonotope_facets

RANK_TOL = 1e-9


@dataclass(frozen=True, eq=False)
class TwistSet:
    """A twist polytope ``normals @ t <= offsets``.

    ``normals`` (F, n) unit, ``offsets`` (F,) [twist units]; ``binding`` per row the joints
    held at a limit on the whole face (``"<joint>:+"`` or ``"<joint>:-"``); ``vertices``
    (V, n), empty when ``bounded`` is False (A of rank < n, or too few limited cables: some
    twist direction needs no joint velocity at all); ``names`` (n,) twist components.
    """

    normals: np.ndarray
    offsets: np.ndarray
    binding: tuple[tuple[str, ...], ...]
    vertices: np.ndarray
    bounded: bool
    names: tuple[str, ...]

    def contains(self, T: np.ndarray, tol: float = 1e-9) -> np.ndarray:
        """(q,) bool for twists ``T`` (q, n): inside or within ``tol`` (scaled by the
        offsets) of the boundary."""
        T = np.atleast_2d(np.asarray(T, dtype=float))
        if len(self.offsets) == 0:
            return np.ones(len(T), dtype=bool)
        scale = max(1.0, float(np.abs(self.offsets).max()))
        return np.all(T @ self.normals.T <= self.offsets + tol * scale, axis=1)

    def slack(self, T: np.ndarray) -> np.ndarray:
        """(q,) ``min_f (offset_f - normal_f . t)``: the signed distance to the nearest facet
        plane (positive inside; the Euclidean distance to the boundary when inside)."""
        T = np.atleast_2d(np.asarray(T, dtype=float))
        if len(self.offsets) == 0:
            return np.full(len(T), np.inf)
        return np.min(self.offsets[None, :] - T @ self.normals.T, axis=1)


def _generators(model: FirstOrderModel, rows: np.ndarray) -> tuple[np.ndarray, list[str]]:
    """Generators (len(rows), k + len(rows)) of the joint box image B Q restricted to the
    cable ``rows``, and the joint name of each generator."""
    Bb = model.B_b[rows] * model.base_limits[None, :]
    L = np.diag(model.cable_limits[rows])
    names = list(model.base_joints) + [model.cable_names[i] for i in rows]
    return np.hstack([Bb, L]), names


def _binding(signs: np.ndarray, names: list[str]) -> tuple[str, ...]:
    return tuple(f"{names[g]}:{'+' if s > 0 else '-'}" for g, s in enumerate(signs) if s != 0)


def available_twist_set(model: FirstOrderModel, facets_only: bool = True) -> TwistSet:
    """The exact ATS of ``model`` (module docstring), by the facets of the zonotope
    ``Z = B Q`` pulled back through A.

    With ``facets_only`` (and a bounded set) rows whose plane is not a facet of the ATS
    (redundant or supporting a lower-dimensional face) are dropped: they never change the
    margin of an inside twist but would make an outside one more negative.
    """
    n = model.n
    rows = np.where(np.isfinite(model.cable_limits))[0]
    if np.any(model.cable_limits[rows] <= 0) or np.any(model.base_limits < 0):
        raise ValueError("joint velocity limits must be positive")
    if len(rows) == 0:
        return TwistSet(np.zeros((0, n)), np.zeros(0), (), np.zeros((0, n)), False, model.twist_names)
    A = model.A[rows]
    G, names = _generators(model, rows)
    C, h, signs = zonotope_facets(G)
    N = C @ A  # (F, n): rows of the pulled-back H-representation
    norms = np.linalg.norm(N, axis=1)
    scale = max(float(np.abs(A).max()), 1e-300)
    keep = norms > RANK_TOL * scale
    N, h, signs, norms = N[keep], h[keep], signs[keep], norms[keep]
    E = N / norms[:, None]
    d = h / norms
    E, d, idx = _tightest_per_direction(E, d)
    signs = signs[idx]
    bounded = np.linalg.matrix_rank(A, tol=RANK_TOL * scale * max(A.shape)) == n
    V = np.zeros((0, n))
    if bounded:
        V = hrep_vertices(E, d, np.zeros(n))
        if facets_only:
            f = facet_mask(E, d, V)
            E, d, signs = E[f], d[f], signs[f]
    binding = tuple(_binding(sg, names) for sg in signs)
    return TwistSet(E, d, binding, V, bool(bounded), model.twist_names)


def _tightest_per_direction(E: np.ndarray, d: np.ndarray, tol: float = 1e-9):
    """Among rows with the same unit normal keep the one with the smallest offset."""
    key = np.round(E / tol).astype(np.int64)
    order = np.lexsort((d,))
    _, first = np.unique(key[order], axis=0, return_index=True)
    idx = np.sort(order[first])
    return E[idx], d[idx], idx


def twist_feasible_lp(model: FirstOrderModel, t: np.ndarray, tol: float = 1e-9) -> bool:
    """Whether the twist ``t`` (n,) is in the exact ATS, by a linear program over the base
    joint velocities: ``exists q_dot_b, |q_dot_b| <= base limits, |A t - B_b q_dot_b| <= l``.

    The reference for :func:`available_twist_set`, and usable for any number of joints."""
    t = np.asarray(t, dtype=float)
    rows = np.where(np.isfinite(model.cable_limits))[0]
    r = model.A[rows] @ t
    lim = model.cable_limits[rows]
    scale = max(1.0, float(lim.max(initial=1.0)))
    if model.k == 0:
        return bool(np.all(np.abs(r) <= lim + tol * scale))
    Bb = model.B_b[rows]
    # variables q (k) and slack s: max s s.t. |r - Bb q| + s <= lim
    k = model.k
    A_ub = np.vstack([np.hstack([-Bb, np.ones((len(rows), 1))]), np.hstack([Bb, np.ones((len(rows), 1))])])
    b_ub = np.concatenate([lim - r, lim + r])
    bounds = [(-q, q) for q in model.base_limits] + [(None, scale)]
    c = np.zeros(k + 1)
    c[-1] = -1.0
    res = linprog(c, A_ub=A_ub, b_ub=b_ub, bounds=bounds, method="highs")
    if res.status != 0:
        return False
    return bool(res.x[-1] >= -tol * scale)


# --------------------------------------------------------------------------------------
# the thesis' subsystem polytopes (Eq. 5.26)


@dataclass(frozen=True, eq=False)
class SubsystemTwistSet:
    """``P_s = J^s Q``: ``cables`` (n,) indices of the subset s; ``J`` (n, k + n) maps
    ``[q_dot_b, l_dot_s]`` to the twist; ``polytope`` its H-representation and vertices."""

    cables: tuple[int, ...]
    J: np.ndarray
    polytope: TwistSet


@dataclass(frozen=True, eq=False)
class ThesisTwistSets:
    """The C(m, n) subsystem polytopes of thesis Eq. 5.26 (``singular``: subsets whose A_s
    is not invertible, skipped)."""

    sets: tuple[SubsystemTwistSet, ...]
    singular: tuple[tuple[int, ...], ...]

    def contains_each(self, T: np.ndarray, tol: float = 1e-9) -> np.ndarray:
        """(S, q) bool: twist q in polytope s."""
        return np.array([s.polytope.contains(T, tol) for s in self.sets]).reshape(len(self.sets), -1)

    def union_contains(self, T: np.ndarray, tol: float = 1e-9) -> np.ndarray:
        """(q,) bool: in at least one P_s (the thesis' 'region bounded by' the polytopes,
        read as their union)."""
        return self.contains_each(T, tol).any(axis=0)

    def intersection_contains(self, T: np.ndarray, tol: float = 1e-9) -> np.ndarray:
        """(q,) bool: in every P_s."""
        return self.contains_each(T, tol).all(axis=0)


def subsystem_twist_sets(model: FirstOrderModel) -> ThesisTwistSets:
    """The thesis' polytopes ``P_s = A_s^-1 [B_b,s  I_s] Q`` for every n-subset s of the
    cables (all cable limits must be finite)."""
    n, m = model.n, model.m
    if not np.all(np.isfinite(model.cable_limits)):
        raise ValueError("the thesis' subsystem polytopes need finite cable speed limits")
    sets, singular = [], []
    for s in itertools.combinations(range(m), n):
        rows = np.array(s)
        As = model.A[rows]
        sv = np.linalg.svd(As, compute_uv=False)
        if sv[-1] <= RANK_TOL * max(sv[0], 1e-300):
            singular.append(s)
            continue
        Bs, names = _generators(model, rows)  # (n, k + n), scaled by the limits
        Js = np.linalg.solve(As, np.hstack([model.B_b[rows], np.eye(n)]))
        G = np.linalg.solve(As, Bs)
        E, d, signs = zonotope_facets(G)
        V = hrep_vertices(E, d, np.zeros(n))
        f = facet_mask(E, d, V)
        poly = TwistSet(E[f], d[f], tuple(_binding(sg, names) for sg in signs[f]), V, True,
                        model.twist_names)
        sets.append(SubsystemTwistSet(s, Js, poly))
    return ThesisTwistSets(tuple(sets), tuple(singular))
