"""``mcdpr redundancy``: a small run writes every output; bad input is an InputError."""

from __future__ import annotations

import argparse
import json

import pytest

from documented import documented_fields
from planner.cli import redundancy_cmd
from planner.errors import InputError


def parse(argv):
    p = argparse.ArgumentParser()
    sub = p.add_subparsers()
    redundancy_cmd.register(sub)
    return p.parse_args(["redundancy", *argv])


def test_small_run_writes_everything(tmp_path, capsys):
    out = tmp_path / "red"
    args = parse(["fastkit_shelf", "--out", str(out), "--points", "6", "--t-step", "2.5",
                  "--rho-step", "0.05", "--map-step", "0.1", "--count", "2"])
    assert redundancy_cmd.run(args) == 0
    text = capsys.readouterr().out
    assert "Pareto front" in text and "all constraints verified: yes" in text
    for name in ("fig6_3a_time_sets.png", "fig6_3b_pareto_front.png", "fig6_4_efficiency_P1.png",
                 "fig6_5_efficiency_P2.png", "pareto_front.json", "pareto_front.csv", "time_sets.json",
                 "summary.json", "summary.md"):
        assert (out / name).stat().st_size > 0, name
    s = json.loads((out / "summary.json").read_text())
    assert (s["format"], s["version"]) == ("mcdpr-redundancy", 1)
    assert set(s) == documented_fields("`mcdpr redundancy` writes `summary.json`")
    front = json.loads((out / "pareto_front.json").read_text())
    assert s["pareto_size"] == len(front) >= 1 and s["all_pareto_constraints_ok"]
    assert all(len(p["beta"]) == 12 for p in front)
    assert s["task"]["masses_kg"] == [1.0, 2.5]
    assert not list(out.glob("*.tmp*"))


@pytest.mark.parametrize("argv,match", [
    (["--t-step", "-1"], "--t-step"),
    (["--t-step", "3"], "multiple"),
    (["--masses", "1"], "--masses"),
    (["--masses", "1,-2"], "--masses"),
    (["--rho-range", "4,1.1"], "--rho-range"),
    (["--points", "1"], "--points"),
    (["--rws-box", "1,2"], "--rws-box"),
])
def test_bad_input(tmp_path, argv, match):
    with pytest.raises(InputError, match=match):
        redundancy_cmd.run(parse(["fastkit_shelf", "--out", str(tmp_path), *argv]))


def test_scenario_without_x_only_base(tmp_path):
    with pytest.raises(InputError, match="x-only"):
        redundancy_cmd.run(parse(["mopick_test", "--out", str(tmp_path)]))


def test_no_feasible_pair_is_reported_not_faked(tmp_path, capsys):
    args = parse(["fastkit_shelf", "--out", str(tmp_path), "--points", "6", "--t-max", "2", "--t-step", "1"])
    assert redundancy_cmd.run(args) == 0
    assert "Pareto front: empty" in capsys.readouterr().out
    assert json.loads((tmp_path / "summary.json").read_text())["feasible_pairs"] == 0
