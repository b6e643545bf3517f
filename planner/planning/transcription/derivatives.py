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
term. A *use* (:class:`Use`) gives the part's ``u`` as an expression and, per entry of
``u``, its index in the decision vector ``w`` or -1 where the entry depends on the
parameters only (no derivative is taken with respect to it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Part:
    """A function ``fn(u, q) -> (g, f)`` and its derivative functions (see
    :func:`part`)."""

    fn: object
    jac: object  # (u, q) -> dg/du, (n_g, n_u) sparse
    grad: object  # (u, q) -> df/du, (n_u,) sparse
    hess: object  # (u, q, sigma, lam) -> triu(d2(sigma f + lam.g)/du2), (n_u, n_u) sparse


def part(fn) -> Part:
    """Differentiate the SX function ``fn(u, q) -> (g, f)`` once."""
    import casadi as ca

    u = ca.SX.sym("u", fn.size1_in(0))
    q = ca.SX.sym("q", fn.size1_in(1))
    g, f = fn(u, q)
    sigma = ca.SX.sym("sigma")
    lam = ca.SX.sym("lam", g.shape[0])
    hess = ca.triu(ca.hessian(sigma * f + ca.dot(lam, g), u)[0])
    return Part(fn, ca.Function("part_jac", [u, q], [ca.jacobian(g, u)]),
                ca.Function("part_grad", [u, q], [ca.gradient(f, u)]),
                ca.Function("part_hess", [u, q, sigma, lam], [hess]))


@dataclass(frozen=True)
class Use:
    """One use of a part: ``u`` (n_u,) SX input, ``index`` (n_u,) int its entries' places in
    the decision vector (-1: a parameter expression; the others distinct), ``q`` the
    parameter input."""

    part: Part
    u: object
    index: np.ndarray
    q: object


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


def assemble(uses: list[Use], w, par):
    """The program of ``uses`` over decision vector ``w`` (n_w,) and parameters ``par``:
    ``(f, g, options)``, ``g`` the uses' rows stacked in the order of ``uses`` and
    ``options`` the ``nlpsol`` entries ``grad_f``, ``jac_g`` and ``hess_lag`` giving its
    exact derivatives. The uses of one part are evaluated together (``Function.map``), so
    the cost of building grows with the number of parts, not of uses, in Python calls."""
    import casadi as ca

    n_w = w.shape[0]
    n_rows = np.array([u.part.fn.size1_out(0) for u in uses], dtype=np.int64)
    row0 = np.r_[0, np.cumsum(n_rows)[:-1]]
    n_g = int(n_rows.sum())
    sigma = type(w).sym("lam_f")
    lam = type(w).sym("lam_g", n_g)
    groups: dict[int, list[int]] = {}
    for j, use in enumerate(uses):
        var = np.asarray(use.index)[np.asarray(use.index) >= 0]
        if len(np.unique(var)) < len(var):  # the Hessian's off-diagonal entries would need doubling
            raise ValueError(f"use {j}: an input's decision variables must be distinct, got {var.tolist()}")
        groups.setdefault(id(use.part), []).append(j)
    f = 0
    g_parts, g_at = [], np.empty(n_g, dtype=np.int64)  # g_at: row -> place in the stacked parts
    nz = {"grad": [], "jac": [], "hess": []}
    at = {"grad": [], "jac": [], "hess": []}
    placed = 0
    for members in groups.values():
        P = uses[members[0]].part
        n, ng = len(members), P.fn.size1_out(0)
        U = ca.horzcat(*[uses[j].u for j in members])
        Q = ca.horzcat(*[uses[j].q for j in members])
        index = np.stack([np.asarray(uses[j].index, dtype=np.int64) for j in members], axis=1)  # (n_u, n)
        rows = row0[members][None, :] + np.arange(ng)[:, None]  # (n_g, n) program rows
        g, fu = P.fn.map(n)(U, Q)
        f = f + ca.sum2(fu)
        g_parts.append(ca.vec(g))
        g_at[rows.T.reshape(-1)] = placed + np.arange(n * ng)
        placed += n * ng
        lam_u = ca.reshape(lam[rows.T.reshape(-1).tolist()], ng, n)
        for name, out, rmap, cmap in (
                ("grad", P.grad.map(n)(U, Q), index, None),
                ("jac", P.jac.map(n)(U, Q), rows, index),
                ("hess", P.hess.map(n)(U, Q, ca.repmat(sigma, 1, n), lam_u), index, index)):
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
