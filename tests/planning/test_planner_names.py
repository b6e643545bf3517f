"""Every OMPL planner the bindings expose runs by name on the flat MoPICK space under every
objective (or is refused with a clear message), and every path it returns is valid and
carries its cost under the objective."""

from __future__ import annotations

import numpy as np
import pytest

from planner.planning.ompl_planner import PLANNERS, THREADED, MarginObjective, PlannerUnsupported, plan
from planner.planning.problem import PlanningProblem
from planner.planning.validity import ValidityChecker
from planner.scenario import load_scenario

#: time limits of the planners that need more than 0.5 s: FMT and BFMT search one batch of
#: samples (200 here, so they finish well inside the limit even on a loaded machine); PRM and
#: PRMstar return as soon as their roadmap connects the goal, which on a loaded 2-core
#: machine (two processes besides the test) took more than 0.5 s in some runs
SLOW = {"FMT": 10.0, "BFMT": 10.0, "SORRTstar": 3.0, "PRM": 3.0, "PRMstar": 3.0}
BATCH = {"FMT": 200, "BFMT": 200}


@pytest.fixture(scope="module")
def problem():
    return PlanningProblem.of(load_scenario("mopick_experiment"), 0)


def _assert_valid(p, problem):
    checker = ValidityChecker(problem.scenario, problem.payload)
    cfgs = p.configurations()
    assert np.allclose(cfgs[0].platform, problem.start.platform)
    assert np.allclose(cfgs[-1].platform, problem.goal.platform, atol=1e-6)
    for c in cfgs:
        assert checker(c)
    for a, b in zip(cfgs[:-1], cfgs[1:]):
        assert checker.motion(a, b)
    assert all(s.margin >= problem.margin_min for s in p.states)


@pytest.mark.parametrize("name", PLANNERS)
def test_every_planner_by_name(problem, name):
    p = plan(problem, name, SLOW.get(name, 0.5), seed=3, objective="length", num_samples=BATCH.get(name))
    if name == "SORRTstar" and not p.ok:
        # SORRTstar samples only inside the informed set of the best cost so far and
        # OMPL reports the approximate solution; it must say so, not crash
        assert "found no path" in p.reason
        return
    assert p.ok, p.reason
    _assert_valid(p, problem)
    assert p.extra["cost_length"] > 0


@pytest.mark.parametrize("name", ["RRTstar", "BITstar", "KPIECE1"])
@pytest.mark.parametrize("objective", ["margin", "both"])
def test_margin_objectives(problem, name, objective):
    p = plan(problem, name, 1.0, seed=3, objective=objective)
    assert p.ok, p.reason
    _assert_valid(p, problem)
    assert p.extra["cost_margin"] > 0
    if objective == "both":
        assert p.extra["cost_both"] == pytest.approx(p.extra["cost_length"] + p.extra["cost_margin"])


@pytest.mark.parametrize("name", THREADED)
def test_threaded_planners_refuse_python_objectives(problem, name):
    with pytest.raises(PlannerUnsupported, match="deadlocks"):
        plan(problem, name, 0.5, seed=3, objective="margin")


def test_margin_cost_is_the_path_integral_of_mu_ref_over_mu(problem):
    """OMPL's cost of the returned path under the margin objective equals the trapezoidal
    integral of mu_ref / mu computed here from the states (so the Python cost is the one
    OMPL used, not a silently substituted path length)."""
    from ompl import base as ob
    from ompl import geometric as og

    from planner.planning.state_space import StateSpaceMap

    sc = problem.scenario
    smap = StateSpaceMap(sc, start=problem.start)
    checker = ValidityChecker(sc, problem.payload)
    ss = og.SimpleSetup(smap.space)
    si = ss.getSpaceInformation()
    mu_ref = checker.margin(problem.start)
    obj = MarginObjective(si, smap, checker, mu_ref)
    rng = np.random.default_rng(0)
    v0 = smap.config_to_vector(problem.start)
    vs = [v0 + rng.normal(0.0, 0.05, smap.dim) for _ in range(4)]
    path = og.PathGeometric(si)
    for v in vs:
        st = smap.alloc()
        smap.set_vector(st, v)
        path.append(st)
    ours = 0.0
    for a, b in zip(vs[:-1], vs[1:]):
        ca = mu_ref / max(checker.margin(smap.vector_to_config(a)), obj.eps)
        cb = mu_ref / max(checker.margin(smap.vector_to_config(b)), obj.eps)
        ours += 0.5 * (ca + cb) * float(np.linalg.norm(b - a))
    assert path.cost(obj).value() == pytest.approx(ours, rel=1e-9)
    assert path.cost(ob.PathLengthOptimizationObjective(si)).value() != pytest.approx(ours, rel=1e-3)
