"""Exact sparse derivatives of a staged NLP, assembled from the derivatives of its parts.

The transcription is a sum of a few small functions (one step's rows, one clearance pair's
rows), each used at many steps. Differentiating the whole inlined program symbolically, as
``nlpsol`` does by default, repeats the work at every step: on ``mopick_test`` (N = 47,
6,762 variables, 19,688 rows) its Jacobian and Lagrangian Hessian took 1.7 s and 4.2 s of
a 6.8 s build. Here each part is differentiated once (its Jacobian, objective gradient and
the upper triangle of its Lagrangian Hessian as SX functions of its own inputs) and every
use of a part calls those functions on its slice of the decision vector; the results are
scattered into the program's sparse Jacobian and Hessian, entries that several uses share
summed. The functions handed to ``nlpsol`` (``grad_f``, ``jac_g``, ``hess_lag``) evaluate
exactly the derivatives ``nlpsol`` would have generated (tested to rounding), with the
same SX virtual machine.

A *part* is an SX function ``(u, q) -> (g, f)``: ``u`` (n_u,) the inputs that may be
decision variables, ``q`` the parameters, ``g`` (n_g,) rows and ``f`` a scalar objective
term. A *use* (:class:`Use`) says where in ``[w; par]`` (the decision vector, then the
parameters) each entry of the part's ``u`` and ``q`` is taken from; derivatives are taken
with respect to the entries of ``u`` taken from ``w``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Part:
    """A function ``fn(u, q) -> (g, f)`` split into its rows and its objective term, and
    its derivative functions (see :func:`part`)."""

    rows: object  # (u, q) -> g, (n_g,)
    cost: object | None  # (u, q) -> f, scalar (None: f is 0)
    jac: object  # (u, q) -> dg/du, (n_g, n_u) sparse
    grad: object | None  # (u, q) -> df/du, (n_u,) sparse (None: f is 0)
    hess: object  # (u, q, sigma, lam) -> triu(d2(sigma f + lam.g)/du2), (n_u, n_u) sparse


def part(fn) -> Part:
    """Differentiate the SX function ``fn(u, q) -> (g, f)`` once. The part and its
    derivatives are never inlined: a program calls them (CasADi call nodes), so building it
    costs a node per use, not a copy of the part's expressions."""
    import casadi as ca

    u = ca.SX.sym("u", fn.size1_in(0))
    q = ca.SX.sym("q", fn.size1_in(1))
    g, f = fn(u, q)
    sigma = ca.SX.sym("sigma")
    lam = ca.SX.sym("lam", g.shape[0])
    hess = ca.triu(ca.hessian(sigma * f + ca.dot(lam, g), u)[0])
    opts = {"never_inline": True}
    costly = not ca.SX(f).is_zero()
    return Part(ca.Function("part_rows", [u, q], [g], opts),
                ca.Function("part_cost", [u, q], [f], opts) if costly else None,
                ca.Function("part_jac", [u, q], [ca.jacobian(g, u)], opts),
                ca.Function("part_grad", [u, q], [ca.gradient(f, u)], opts) if costly else None,
                ca.Function("part_hess", [u, q, sigma, lam], [hess], opts))


@dataclass(frozen=True)
class Use:
    """One use of a part: ``u`` (n_u,) and ``q`` (n_q,) int, where the part's inputs are
    taken from ``[w; par]`` (the decision vector, then the parameters; the ``u`` entries
    taken from ``w`` distinct)."""

    part: Part
    u: np.ndarray
    q: np.ndarray


def _scatter(nz, rows: np.ndarray, cols: np.ndarray, shape: tuple[int, int]):
    """The sparse matrix (of ``nz``'s type, SX or MX) with entries ``nz`` (k,) at
    (``rows``, ``cols``), entries at the same place summed."""
    import casadi as ca

    key = cols.astype(np.int64) * shape[0] + rows  # column-major, CasADi's nonzero order
    uniq, inverse = np.unique(key, return_inverse=True)
    if len(uniq) < len(key):
        A = ca.DM.triplet(inverse.tolist(), list(range(len(key))), ca.DM.ones(len(key)), len(uniq), len(key))
        nz = ca.mtimes(ca.sparsify(A), nz)
    else:
        nz = nz[np.argsort(inverse).tolist()]
    c, r = np.divmod(uniq, shape[0])
    return type(nz)(ca.Sparsity.triplet(shape[0], shape[1], r.tolist(), c.tolist()), nz)


def assemble(uses: list[Use], w, par, tick: Callable[[], None] | None = None):
    """The program of ``uses`` over decision vector ``w`` (n_w,) and parameters ``par``:
    ``(f, g, options)``, ``g`` the uses' rows stacked in the order of ``uses`` and
    ``options`` the ``nlpsol`` entries ``grad_f``, ``jac_g`` and ``hess_lag`` giving its
    exact derivatives. The uses of one part are evaluated together (``Function.map``), so
    the cost of building grows with the number of parts, not of uses, in Python calls.
    ``tick``, if given, is called before each part (it may raise to abandon the build)."""
    import casadi as ca

    n_w = w.shape[0]
    n_rows = np.array([u.part.rows.size1_out(0) for u in uses], dtype=np.int64)
    row0 = np.r_[0, np.cumsum(n_rows)[:-1]]
    n_g = int(n_rows.sum())
    sigma = type(w).sym("lam_f")
    lam = type(w).sym("lam_g", n_g)
    groups: dict[int, list[int]] = {}
    ext = ca.vertcat(w, par)
    for j, use in enumerate(uses):
        var = np.asarray(use.u)[np.asarray(use.u) < n_w]
        if len(np.unique(var)) < len(var):  # the Hessian's off-diagonal entries would need doubling
            raise ValueError(f"use {j}: an input's decision variables must be distinct, got {var.tolist()}")
        groups.setdefault(id(use.part), []).append(j)
    f = type(w)(1, 1)  # a structural zero
    g_parts, g_at = [], np.empty(n_g, dtype=np.int64)  # g_at: row -> place in the stacked parts
    nz = {"grad": [], "jac": [], "hess": []}
    at = {"grad": [], "jac": [], "hess": []}
    placed = 0
    for members in groups.values():
        if tick is not None:
            tick()
        P = uses[members[0]].part
        n, ng = len(members), P.rows.size1_out(0)
        u_at = np.stack([np.asarray(uses[j].u, dtype=np.int64) for j in members], axis=1)  # (n_u, n)
        q_at = np.stack([np.asarray(uses[j].q, dtype=np.int64) for j in members], axis=1)
        U = ca.reshape(ext[u_at.T.reshape(-1).tolist()], u_at.shape[0], n)
        Q = ca.reshape(ext[q_at.T.reshape(-1).tolist()], q_at.shape[0], n) if q_at.size else type(w)(0, n)
        index = np.where(u_at < n_w, u_at, -1)  # the decision variable of each input, -1 none
        rows = row0[members][None, :] + np.arange(ng)[:, None]  # (n_g, n) program rows
        g = P.rows.map(n)(U, Q)
        if P.cost is not None:
            f = f + ca.sum2(P.cost.map(n)(U, Q))
        g_parts.append(ca.vec(g))
        g_at[rows.T.reshape(-1)] = placed + np.arange(n * ng)
        placed += n * ng
        lam_u = ca.reshape(lam[rows.T.reshape(-1).tolist()], ng, n)
        for name, out, rmap, cmap in (
                ("grad", None if P.grad is None else P.grad.map(n)(U, Q), index, None),
                ("jac", P.jac.map(n)(U, Q), rows, index),
                ("hess", P.hess.map(n)(U, Q, ca.repmat(sigma, 1, n), lam_u), index, index)):
            if out is None:
                continue
            sp = getattr(P, name).sparsity_out(0)
            r, c = (np.asarray(a, dtype=np.int64) for a in sp.get_triplet())
            pr = rmap[r]  # (k, n): each nonzero's program row per use
            pc = np.zeros_like(pr) if cmap is None else cmap[c]
            keep = ((pr >= 0) & (pc >= 0)).T.reshape(-1)  # the mapped output's nonzeros: use by use
            nz[name].append(ca.vec(out.nz[np.flatnonzero(keep).tolist()]))
            pr, pc = pr.T.reshape(-1)[keep], pc.T.reshape(-1)[keep]
            if name == "hess":  # the upper triangle of the program
                pr, pc = np.minimum(pr, pc), np.maximum(pr, pc)
            at[name].append((pr, pc))
    G = ca.vertcat(*g_parts)[g_at.tolist()]
    mats = {}
    for name, shape in (("grad", (n_w, 1)), ("jac", (n_g, n_w)), ("hess", (n_w, n_w))):
        if not at[name]:  # no part has an objective term
            mats[name] = type(w)(*shape)
            continue
        pr = np.concatenate([a for a, _ in at[name]])
        pc = np.concatenate([b for _, b in at[name]])
        mats[name] = _scatter(ca.vertcat(*nz[name]), pr, pc, shape)
    options = {
        "grad_f": ca.Function("nlp_grad_f", [w, par], [f, mats["grad"]], ["x", "p"], ["f", "grad_f_x"]),
        "jac_g": ca.Function("nlp_jac_g", [w, par], [G, mats["jac"]], ["x", "p"], ["g", "jac_g_x"]),
        "hess_lag": ca.Function("nlp_hess_l", [w, par, sigma, lam], [mats["hess"]], ["x", "p", "lam_f", "lam_g"],
                                ["triu_hess_gamma_x_x"]),
    }
    return f, G, options
