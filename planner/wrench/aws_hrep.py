"""Available wrench set by its facets: the hyperplane shifting method (thesis 4.1.2),
generalised to tipping and sliding facets.

A facet of AWS = sum_j W_j T_j with unit normal e is the image of the face of T where
``(W^T e) . t`` is largest, so ``W^T e`` lies in that face's normal cone:
``W^T e = sum_{k in S} beta_k (+-e_k) + sum_{c in C} lambda_c a_c`` with S cables held at a
tension bound and C active base rows (tipping, sliding or lift-off; each lives on one base's
cables). On the free cables F (not in S) this reads ``W_F^T e - A_{C,F}^T lambda = 0``:
|F| equations in n + |C| unknowns, so a normal comes from every choice with
|F| = n - 1 + |C| whose system has a one-dimensional null space. C empty is the classical
HSM (normals orthogonal to n - 1 cable columns); |C| = 1 gives the thesis' tipping and
sliding hyperplanes (Eq. 4.20-4.30); |C| >= 2 covers facets where several base conditions
bind at once. Offsets are the exact support function
``h(e) = sum_j max_{v in vert(T_j)} (W_j^T e) . v`` (Eq. 4.12).

Only base rows that touch T_j (hold at one of its vertices) enter C, and bases with a
single cable contribute none: their rows only move that cable's bounds.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from planner.wrench.tension_space import TensionPolytope

RANK_TOL = 1e-9


@dataclass(frozen=True, eq=False)
class WrenchFacets:
    """H-representation ``normals @ w <= offsets``: ``normals`` (F, n) unit, ``offsets`` (F,),
    and per facet the constraint names active on the whole face of T it comes from."""

    normals: np.ndarray
    offsets: np.ndarray
    binding: tuple[tuple[str, ...], ...]


def candidate_normals(W: np.ndarray, spaces: list[TensionPolytope], total_cables: int) -> np.ndarray:
    """Unit normals (K, n), both signs, of every HSM generator set (duplicates removed)."""
    n, m = W.shape
    base_rows = []  # (global cable indices of the row's base, coefficient row over all cables)
    for sp in spaces:
        if len(sp.cables) < 2 or sp.empty:
            continue
        slack = sp.A @ sp.vertices.T - sp.b[:, None]  # (R_j, v_j)
        scale = max(1.0, float(np.abs(sp.b).max()))
        for k, g in enumerate(sp.rows):
            if g < 2 * total_cables:
                continue  # a cable bound: handled by S
            if slack[k].max() < -1e-9 * scale:
                continue  # does not touch T_j
            a = np.zeros(m)
            a[sp.cables] = sp.A[k]
            base_rows.append(a)
    out = []
    for nc in range(0, min(len(base_rows), m - n + 1) + 1):
        nf = n - 1 + nc
        if nf > m:
            break
        for C in itertools.combinations(range(len(base_rows)), nc):
            AC = np.array([base_rows[c] for c in C]).reshape(nc, m)
            for F in itertools.combinations(range(m), nf):
                F = list(F)
                M = np.hstack([W[:, F].T, -AC[:, F].T])  # (nf, n + nc)
                e = _null_vector(M, n)
                if e is not None:
                    out.append(e)
    if not out:
        return np.zeros((0, n))
    E = np.array(out)
    E = np.vstack([E, -E])
    return _unique_directions(E)


def _null_vector(M: np.ndarray, n: int) -> np.ndarray | None:
    """The e-part (unit) of the one-dimensional null space of M (rows < columns), or None."""
    if M.shape[0] == 0:
        return None if n != 1 else np.ones(1)
    _, s, Vt = np.linalg.svd(M)
    if s[-1] <= RANK_TOL * max(1.0, s[0]):
        return None  # rank-deficient rows: the null space is more than one-dimensional
    z = Vt[-1]
    e = z[:n]
    ne = np.linalg.norm(e)
    if ne <= RANK_TOL:
        return None
    return e / ne


def _unique_directions(E: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    key = np.round(E / tol).astype(np.int64)
    _, idx = np.unique(key, axis=0, return_index=True)
    return E[np.sort(idx)]


def support(W: np.ndarray, spaces: list[TensionPolytope], E: np.ndarray) -> np.ndarray:
    """Support function h(e) (K,) of the AWS for unit directions E (K, n)."""
    h = np.zeros(len(E))
    for sp in spaces:
        proj = sp.vertices @ (W[:, sp.cables].T @ E.T)  # (v_j, K)
        h += proj.max(axis=0)
    return h


def face_info(W: np.ndarray, spaces: list[TensionPolytope], e: np.ndarray, tol: float = 1e-9):
    """Dimension of the face of the AWS with outward normal ``e`` and the constraint names
    active on the whole face of T that maps onto it."""
    n = W.shape[0]
    diffs = []
    names: list[str] = []
    for sp in spaces:
        c = W[:, sp.cables].T @ e
        val = sp.vertices @ c
        scale = max(1.0, float(np.abs(val).max()), float(np.abs(sp.vertices).max()))
        arg = sp.vertices[val >= val.max() - tol * scale]
        diffs.append((arg - arg[0]) @ W[:, sp.cables].T)
        act = np.ones(len(sp.b), dtype=bool)
        for v in arg:
            act &= sp.active(v)
        names += [sp.labels[k] for k in np.where(act)[0]]
    D = np.vstack(diffs) if diffs else np.zeros((0, n))
    dim = int(np.linalg.matrix_rank(D, tol=1e-8 * max(1.0, float(np.abs(D).max(initial=0.0))))) if len(D) else 0
    return dim, tuple(names)


def aws_facets(W: np.ndarray, spaces: list[TensionPolytope], total_cables: int,
               facets_only: bool = True) -> WrenchFacets:
    """The AWS as ``normals @ w <= offsets`` by the generalised HSM.

    An empty or flat AWS (no interior) gets no facets. With ``facets_only`` the candidate
    planes that support a lower-dimensional face are dropped (they never change the margin of an inside point, but would make an outside
    point's margin more negative than its distance-to-facet definition)."""
    E = candidate_normals(W, spaces, total_cables)
    empty = WrenchFacets(np.zeros((0, W.shape[0])), np.zeros(0), ())
    if any(sp.empty for sp in spaces):
        return empty
    h = support(W, spaces, E)
    # a flat AWS (zero width along a candidate normal) has no facets: the margin is -inf,
    # as for the V-representation
    width = h + support(W, spaces, -E)
    scale = max(1.0, float(np.abs(h).max(initial=0.0)))
    if len(E) and width.min() <= 1e-9 * scale:
        return empty
    keep, binding = [], []
    for k, e in enumerate(E):
        dim, names = face_info(W, spaces, e)
        if facets_only and dim < W.shape[0] - 1:
            continue
        keep.append(k)
        binding.append(names)
    return WrenchFacets(E[keep], h[keep], tuple(binding))
