"""``mcdpr plan --set KEY=VALUE``, ``--margin-min`` and ``--seed-planner``: values parsed
as TOML, routed to the planner that takes them, validated like scenario files; bad input
is one line on stderr with exit status 2; a planned path honours the options."""

from __future__ import annotations

import json

import numpy as np
import pytest

from planner.cli.main import main
from planner.cli.planner_options import apply, parse_set
from planner.errors import InputError
from planner.scenario import load_scenario


def test_parse_set_reads_toml_values():
    got = parse_set(["k4=60", "dt = 0.5", "waypoint_steps=[8, 32, 47]", "platform_z=[-0.5, 1]",
                     "lattice=false", 'smoothing=[0.05, "raw"]'])
    assert got == {"k4": 60, "dt": 0.5, "waypoint_steps": [8, 32, 47], "platform_z": [-0.5, 1],
                   "lattice": False, "smoothing": [0.05, "raw"]}
    assert parse_set(None) == {}


@pytest.mark.parametrize("item, words", [("k4", ["KEY=VALUE"]), ("=3", ["KEY=VALUE"]), ("k4=abc", ["k4", "not a value"]),
                                         ("k4=", ["k4", "not a value"])])
def test_parse_set_errors(item, words):
    with pytest.raises(InputError) as exc:
        parse_set([item])
    for w in words:
        assert w in str(exc.value)


def test_transcription_fields_go_to_the_table_and_solver_options_to_kwargs():
    sc = load_scenario("mopick_test")
    out, kw = apply(sc, "transcription", {"k4": 60, "dt": 0.5, "tol": 1e-7, "margin_repairs": 0})
    assert out.transcription.k4 == 60.0 and out.transcription.dt == 0.5
    assert out.transcription.waypoint_steps == sc.transcription.waypoint_steps  # untouched fields kept
    assert kw.keywords() == {"tol": 1e-7, "margin_repairs": 0}
    assert sc.transcription.k4 == 0.6  # the loaded scenario is not changed
    out, kw = apply(sc, "hybrid", {"k3": 0.0})
    assert out.transcription.k3 == 0.0 and kw.keywords() == {}
    out, kw = apply(sc, "transcription", {"guess": "routed", "accept_iterate": 0})
    assert out.transcription.guess == "routed" and kw.keywords() == {"accept_iterate": 0}


@pytest.mark.parametrize("opts, words", [
    ({"k4": -1}, ["transcription.k4", "greater than or equal to 0"]),
    ({"steps": 4.5}, ["transcription.steps", "integer"]),
    ({"waypoint_steps": [8, 32]}, ["transcription.waypoint_steps", "one step per way-point"]),
    ({"kk": 1}, ["kk", "unknown option", "k4", "margin_repairs"]),
    ({"max_iter": 0}, ["max_iter", "integer from 1 to"]),
    ({"max_iter": 2 ** 31}, ["max_iter", "integer from 1 to 2147483647"]),
    ({"tol": -1e-6}, ["tol", "number in (0, 1]"]),
    ({"margin_repairs": 1.5}, ["margin_repairs", "integer from 0 to 100"]),
    ({"accept_iterate": 2}, ["accept_iterate", "integer from 0 to 1"]),
    ({"guess": "curved"}, ["transcription.guess", "'straight'", "'routed'", "'best'"]),
])
def test_transcription_option_errors(opts, words):
    with pytest.raises(InputError) as exc:
        apply(load_scenario("mopick_test"), "transcription", opts)
    for w in words:
        assert w in str(exc.value), str(exc.value)


def test_iterative_options_are_typed():
    sc = load_scenario("mopick_experiment")
    _, kw = apply(sc, "iterative", {"step": 0.2, "max_iterations": 50, "lattice": False, "smoothing": [0.05, "raw"],
                                    "platform_step": 1})
    got = {k: getattr(kw, k) for k in ("step", "max_iterations", "lattice", "smoothing", "platform_step")}
    assert got == {"step": 0.2, "max_iterations": 50, "lattice": False, "smoothing": (0.05, None), "platform_step": 1.0}
    for opts, words in [({"max_iterations": 1.5}, ["max_iterations", "an integer"]),
                        ({"lattice": 1}, ["lattice", "true or false"]),
                        ({"step": "x"}, ["step", "a number"]),
                        ({"smoothing": 0.1}, ["smoothing", "list of numbers"]),
                        ({"nope": 1}, ["nope", "unknown option", "max_iterations"])]:
        with pytest.raises(InputError) as exc:
            apply(sc, "iterative", opts)
        for w in words:
            assert w in str(exc.value), str(exc.value)


def test_ompl_planners_take_no_set_options():
    with pytest.raises(InputError, match="takes no --set options"):
        apply(load_scenario("mopick_experiment"), "RRTConnect", {"range": 1.0})


def _one_line_error(capsys, argv, *words):
    rc = main(argv)
    out, err = capsys.readouterr()
    assert rc == 2 and out == "", (rc, out, err)
    assert len(err.splitlines()) == 1 and err.startswith("mcdpr plan: error: "), err
    for w in words:
        assert w in err, err


def test_plan_cli_errors_are_one_line(capsys, tmp_path):
    base = ["plan", "mopick_experiment", "--out", str(tmp_path), "--no-figures"]
    _one_line_error(capsys, base + ["--planner", "transcription", "--set", "k4=-1"], "--set", "transcription.k4")
    _one_line_error(capsys, base + ["--set", "range=1"], "--set", "RRTConnect")
    _one_line_error(capsys, base + ["--seed-planner", "iterative"], "--seed-planner", "only with --planner hybrid")
    _one_line_error(capsys, base + ["--planner", "hybrid", "--seed-planner", "Nope"], "--seed-planner", "unknown planner")
    _one_line_error(capsys, base + ["--planner", "transcription", "--margin-min", "nan"], "--margin-min",
                    "planning.margin_min")
    assert not (tmp_path / "path.json").exists()


def test_plan_cli_honours_margin_min_and_weights(capsys, tmp_path):
    rc = main(["plan", "mopick_experiment", "--planner", "transcription", "--margin-min", "2.0", "--set", "k4=60",
               "--out", str(tmp_path), "--no-figures"])
    out, err = capsys.readouterr()
    assert rc == 0, (out, err)
    doc = json.loads((tmp_path / "path.json").read_text())
    mu = np.array([s["margin"] for s in doc["states"]])
    assert mu[1:].min() >= 2.0 and mu[1:].min() < 2.05  # the floor binds with base motion weighted
    assert doc["extra"]["k4"] == 60.0
    assert "(>= 2)" in out


@pytest.mark.parametrize("planner", ["hybrid", "transcription"])
def test_plan_cli_runs_the_scenario_level_planners_with_progress(capsys, tmp_path, planner):
    """The CLI hands the transcription's own keywords (progress) to hybrid and transcription
    alike; the hybrid's settings resolution must not take them for settings."""
    rc = main(["plan", "mopick_experiment", "--planner", planner, "--seed", "1", "--no-figures",
               "--out", str(tmp_path)])
    out, err = capsys.readouterr()
    assert rc == 0, (out, err)
    assert json.loads((tmp_path / "path.json").read_text())["planner"] == planner
