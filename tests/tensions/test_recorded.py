"""The compiled TDA gives the answers recorded from the version before issue 18's rewrite
(tests/tensions/data/tda_recorded.json.gz, written by tests/tensions/record_tda.py at
849b4f2): the same rank decisions, feasibility, method, degeneracy and conflicts, and the
tensions to 1e-9 N, single calls and the batch."""

from __future__ import annotations

import gzip
import json
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest

from planner.errors import RankDeficientError
from planner.model.config import Configuration
from planner.tensions import tension_distribution
from planner.tensions.distribute import required_wrench
from planner.tensions.evaluator import tda_evaluator

DATA = Path(__file__).resolve().parent / "data" / "tda_recorded.json.gz"


@lru_cache(maxsize=1)
def recorded() -> list[dict]:
    return json.loads(gzip.decompress(DATA.read_bytes()))["cases"]


@lru_cache(maxsize=None)
def _robot(key):
    from conftest import make_case

    from planner.studies.tda_study import thesis_cases

    if key[0] == "thesis":
        return {c.key: c.robot for c in thesis_cases()}[key[1]]
    model, r, seed, friendly = key
    return make_case(model, r, seed, friendly=friendly).robot


def robot_of(case: dict):
    if "thesis" in case:
        return _robot(("thesis", case["thesis"]))
    return _robot((case["model"], case["r"], case["seed"], case["friendly"]))


def _inputs(row):
    ext = None if row["external"] is None else np.array(row["external"])
    cfg = Configuration(np.array(row["pose"]), np.array(row["bases"]))
    return robot_of(row["case"]), cfg, row["payload"], ext


def _groups():
    return [pytest.param(k, id=name) for k, name in ((0, "random"), (1, "thesis"))]


def _rows(group: int) -> list[dict]:
    return [r for r in recorded() if ("thesis" in r["case"]) == bool(group)]


def test_the_record_covers_every_kind_of_answer():
    answers = [r["answer"] for r in recorded()]
    assert {a["raised"] for a in answers} == {None, "RankDeficientError", "ZeroDivisionError"}
    assert any(not a["raised"] and a["feasible"] and a["degenerate"] for a in answers)
    methods = {a["method"] for a in answers if not a["raised"]}
    assert methods == {"exact", "interval", "polygon"}
    assert sum(1 for a in answers if not a["raised"] and not a["feasible"]) > 300
    assert sum(1 for a in answers if not a["raised"] and a["feasible"]) > 300


@pytest.mark.parametrize("group", _groups())
def test_single_calls_give_the_recorded_answers(group):
    for row in _rows(group):
        robot, cfg, payload, ext = _inputs(row)
        want = row["answer"]
        if want["raised"]:
            # recorded ZeroDivisionError: 849b4f2's kernel divided by an exact zero pivot of
            # a rank-deficient W there; the general path (and now the kernel) raise this
            with pytest.raises(RankDeficientError):
                tension_distribution(robot, cfg, payload, ext, row["base_conditions"])
            continue
        got = tension_distribution(robot, cfg, payload, ext, row["base_conditions"])
        assert (got.feasible, got.method, list(got.conflicts)) == (want["feasible"], want["method"], want["conflicts"]), row["case"]
        if want["feasible"]:
            assert got.degenerate == want["degenerate"], row["case"]
            d = float(np.max(np.abs(got.tensions - np.array(want["tensions"]))))
            assert d <= 1e-9, (row["case"], d)
        else:
            assert got.tensions is None


@pytest.mark.parametrize("group", _groups())
def test_the_batch_gives_the_recorded_tensions(group):
    by_robot: dict[int, list] = {}
    for row in _rows(group):
        robot, cfg, payload, ext = _inputs(row)
        if not row["base_conditions"]:
            continue
        by_robot.setdefault(id(robot), [robot, []])[1].append((cfg, required_wrench(robot, cfg, payload, ext), row["answer"]))
    for robot, items in by_robot.values():
        P = np.array([c.platform for c, _, _ in items])
        B = np.array([c.bases for c, _, _ in items])
        w = np.array([w for _, w, _ in items])
        T, ok = tda_evaluator(robot).batch(P, B, w)
        for k, (_, _, want) in enumerate(items):
            feasible = not want["raised"] and want["feasible"]
            assert ok[k] == feasible
            if feasible:
                np.testing.assert_allclose(T[k], want["tensions"], rtol=0, atol=1e-9)
            else:
                assert np.isnan(T[k]).all()
