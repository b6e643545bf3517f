"""The compiled state check gives the composed checker's answer on random states of every
shipped scenario, and counts checks the same way."""

from __future__ import annotations

import numpy as np
import pytest

from planner.planning.compiled_check import CompiledCheck
from planner.planning.state_space import StateSpaceMap
from planner.planning.validity import ValidityChecker
from planner.scenario import load_scenario


def _composed(smap, checker, v):
    cfg = smap.vector_to_config(v)
    if not smap.in_bounds(v, cfg.bases):
        return False
    return checker.explain(cfg).valid  # the slow, explained path: FCL contacts, exact margin


@pytest.mark.parametrize("name,hold", [("mopick_test", True), ("mopick_iterative", False), ("warehouse", True),
                                       ("fastkit_shelf", True), ("planar_2base", True)])
def test_compiled_equals_composed(name, hold):
    sc = load_scenario(name)
    smap = StateSpaceMap(sc, hold_symmetric_yaw=hold)
    checker = ValidityChecker(sc, payload=sc.payloads()[-1])
    cc = CompiledCheck(smap, checker)
    rng = np.random.default_rng(3)
    sampler = smap.space.allocDefaultStateSampler()
    st = smap.alloc()
    v0 = smap.config_to_vector(sc.start)
    outcomes = []
    for i in range(300):
        if i % 2:
            sampler.sampleUniform(st)
            v = smap.vector(st)
        else:  # near the start, where most states are valid
            v = v0 + rng.normal(0.0, 0.25, smap.dim)
        a = cc.vector(v)
        assert a == _composed(smap, checker, v), (name, v)
        assert a == (smap.in_bounds(v) and checker(smap.vector_to_config(v)))
        outcomes.append(a)
    assert 10 < sum(outcomes) < 290  # both answers exercised


def test_checks_are_counted():
    sc = load_scenario("mopick_experiment")
    smap = StateSpaceMap(sc)
    checker = ValidityChecker(sc)
    cc = CompiledCheck(smap, checker)
    v = smap.config_to_vector(sc.start)
    assert cc.vector(v)
    assert checker.checks == 1
    far = v.copy()
    far[0] = smap.high[0] + 1.0  # out of bounds: not a full check
    assert not cc.vector(far)
    assert checker.checks == 1
