"""binding_names (fast evaluator's facet named by face_info) against capacity_margin's
HSM naming, on perturbed configurations of the shipped robots."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planner.model.config import Configuration
from planner.scenario import load_scenario
from planner.wrench.capacity_margin import binding_names, capacity_margin, required_wrench_set

SCENARIOS = {name: load_scenario(name) for name in ("mopick_test", "fastkit_shelf", "planar_2base")}


@pytest.mark.parametrize("name", sorted(SCENARIOS))
@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_binding_names_match_the_reference(name, seed):
    sc = SCENARIOS[name]
    rng = np.random.default_rng(seed)
    b = np.array(sc.start.bases, dtype=float)
    p = np.array(sc.start.platform, dtype=float)
    b[:, :2] += rng.normal(0, 0.15, b[:, :2].shape)
    if name != "planar_2base":
        b[:, 2] += rng.normal(0, 0.5, len(b))
    else:
        b[:, 1] = 0.0
    p += rng.normal(0, 0.05, p.shape)
    cfg = Configuration(p, b)
    rws = required_wrench_set(sc.robot, cfg, float(rng.uniform(0, 0.5)), np.asarray(sc.planning.rws_box))
    ref = capacity_margin(sc.robot, cfg, rws)
    mu, names = binding_names(sc.robot, cfg, rws)
    assert mu == pytest.approx(ref.margin, abs=1e-7)
    if ref.margin > -np.inf:
        assert set(names) == set(ref.binding)
