"""The transcription's assembled derivatives (planner.planning.transcription.derivatives)
against CasADi's own differentiation of the whole program."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planner.planning.transcription import derivatives as dv
from planner.planning.transcription import problem as pb
from planner.planning.transcription.planner import ipopt_options, step_rws
from planner.planning.transcription.settings import resolve
from planner.scenario.loader import load_scenario


def _dense(m) -> np.ndarray:
    return np.array(ca.densify(m), dtype=float)


def _random_part(rng: np.random.Generator, n_u: int, n_q: int, n_g: int) -> dv.Part:
    """A nonlinear part whose rows mix products, sines and the parameters."""
    u, q = ca.SX.sym("u", n_u), ca.SX.sym("q", n_q)
    rows = []
    for _ in range(n_g):
        i, j = rng.integers(0, n_u, size=2)
        e = u[i] * u[j] + ca.sin(u[(i + 1) % n_u]) * float(rng.normal())
        if n_q:
            e = e + q[int(rng.integers(0, n_q))] * u[j] ** 2
        rows.append(e)
    f = sum(float(rng.normal()) * u[k] ** 2 * u[(k + 1) % n_u] for k in range(n_u))
    if rng.random() < 0.3:
        f = 0  # a part with rows only (as the clearance pairs)
    return dv.part(ca.Function("toy", [u, q], [ca.vertcat(*rows), f]))


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), n_w=st.integers(4, 12), n_uses=st.integers(1, 7))
def test_assembled_equals_casadi_on_random_programs(seed, n_w, n_uses):
    rng = np.random.default_rng(seed)
    w, par = ca.SX.sym("w", n_w), ca.SX.sym("par", 3)
    parts = [_random_part(rng, int(rng.integers(1, 5)), int(rng.integers(0, 3)), int(rng.integers(1, 4)))
             for _ in range(2)]
    uses = []
    for _ in range(n_uses):
        P = parts[int(rng.integers(0, 2))]
        n_u, n_q = P.rows.size1_in(0), P.rows.size1_in(1)
        at = rng.permutation(n_w)[:n_u]  # places in [w; par]: decision variables distinct,
        at = np.where(rng.random(n_u) < 0.25, n_w + rng.integers(0, 3, size=n_u), at)  # or parameters
        uses.append(dv.Use(P, at, n_w + rng.integers(0, 3, size=n_q)))
    f, G, opts = dv.assemble(uses, w, par)
    # CasADi's own derivatives of the same assembled program
    lam_f, lam_g = ca.SX.sym("s"), ca.SX.sym("l", G.shape[0])
    ref_grad = ca.Function("g", [w, par], [ca.gradient(f, w)])
    ref_jac = ca.Function("j", [w, par], [ca.jacobian(G, w)])
    ref_hess = ca.Function("h", [w, par, lam_f, lam_g], [ca.triu(ca.hessian(lam_f * f + ca.dot(lam_g, G), w)[0])])
    x, p = rng.normal(size=n_w), rng.normal(size=3)
    s, lg = rng.normal(), rng.normal(size=G.shape[0])
    np.testing.assert_allclose(_dense(opts["grad_f"](x, p)[1]), _dense(ref_grad(x, p)), atol=1e-10)
    np.testing.assert_allclose(_dense(opts["jac_g"](x, p)[1]), _dense(ref_jac(x, p)), atol=1e-10)
    np.testing.assert_allclose(_dense(opts["hess_lag"](x, p, s, lg)), _dense(ref_hess(x, p, s, lg)), atol=1e-10)
    np.testing.assert_allclose(_dense(opts["jac_g"](x, p)[0]), _dense(ca.Function("G", [w, par], [G])(x, p)))


@pytest.mark.parametrize("name,pruned", [("mopick_experiment", False), ("mopick_test", True)])
def test_transcription_derivatives_equal_nlpsols_own(name, pruned):
    """The solver built with assembled derivatives evaluates the same objective gradient,
    constraint Jacobian and Lagrangian Hessian as nlpsol's generated ones, with every pair
    at every step and with a pruned set of pairs (different pairs at different steps)."""
    sc = load_scenario(name)
    s = resolve(sc)
    steps = min(s.steps, 12)  # the build needs no way-points
    rws = step_rws(sc, s.segment_of_step(), s.waypoint_steps)
    q = rws.shape[1]
    active = None
    if pruned:
        items = pb.clr.clearance_items(sc, s.platform_z)
        rng = np.random.default_rng(3)
        active = rng.random((steps - 1, len(items))) < 0.5
        assert len(items) > 1 and 0 < active.sum() < active.size
    new = pb.build(sc, steps, s.platform_z, q, ipopt_options(s), active, assembled=True)
    old = pb.build(sc, steps, s.platform_z, q, ipopt_options(s), active, assembled=False)
    assert np.array_equal(new.kinds, old.kinds) and np.array_equal(new.index, old.index)
    rng = np.random.default_rng(0)
    for fname in ("nlp_grad_f", "nlp_jac_g", "nlp_hess_l"):
        fo, fn = old.solver.get_function(fname), new.solver.get_function(fname)
        args = [rng.normal(size=fo.size_in(i)) for i in range(fo.n_in())]
        ro, rn = fo(*args), fn(*args)
        ro, rn = (r if isinstance(r, (list, tuple)) else [r] for r in (ro, rn))
        for a, b in zip(ro, rn):
            A, B = _dense(a), _dense(b)
            np.testing.assert_allclose(B, A, rtol=1e-12, atol=1e-9 * max(1.0, np.abs(A).max()), err_msg=fname)
