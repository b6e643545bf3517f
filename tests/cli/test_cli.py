"""The ``mcdpr`` command line (planner/cli), called in-process through
``planner.cli.main.main([...])`` on the shipped robots at their nominal configurations
(environments/robots/*.toml headers; MoPICK's and the planar 2-base robot's from README).

Every answer is checked against the library call it stands for (tension_distribution,
capacity_margin, workspace_map); bad input must give exit status 2 and exactly one line on
stderr naming what was wrong, infeasible configurations exit 0.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import planner
from documented import documented_fields
from planner.cli.main import main
from planner.model.config import Configuration
from planner.statics.snapshot import statics_at
from planner.tensions import tension_distribution
from planner.wrench import capacity_margin, required_wrench_set
from planner.wrench.workspace import parse_grid, workspace_map

PI = math.pi
NOMINAL = {
    "mopick": ([0.4, 0.4, 0.4], [[1.5, 1.5, 0.0], [-1.5, 1.5, 0.0], [-1.5, -1.5, 0.0], [1.5, -1.5, 0.0]]),
    "planar_2base_4cable": ([3.0, 1.5], [[0.0, 0.0, 0.0], [6.0, 0.0, PI]]),
    "planar_4base_8cable": ([3.0, 1.5, 0.0], [[0.0, 0.0, 0.0], [1.5, 0.0, 0.0], [4.5, 0.0, PI], [6.0, 0.0, PI]]),
    "fastkit": ([1.7, 0.0, 1.2, 0.0, 0.0, 0.0], [[0.0, 0.0, 0.0], [3.4, 0.0, PI]]),
    "spatial_4base_8cable": ([2.0, 1.5, 1.2, 0.0, 0.0, 0.0],
                             [[0.0, 0.0, 0.6435011087932844], [4.0, 0.0, 2.498091544796509],
                              [4.0, 3.0, -2.498091544796509], [0.0, 3.0, -0.6435011087932844]]),
}


def fmt_pose(v) -> str:
    return ",".join(repr(float(x)) for x in v)


def fmt_bases(B) -> str:
    return ";".join(fmt_pose(b) for b in B)


def conf_args(name: str) -> list[str]:
    pose, bases = NOMINAL[name]
    return [name, "--platform", fmt_pose(pose), "--bases", fmt_bases(bases)]


def run(capsys, argv: list[str]):
    """(exit status, stdout, stderr) of ``mcdpr argv``."""
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def run_json(capsys, argv: list[str]) -> dict:
    rc, out, err = run(capsys, argv + ["--json"])
    assert rc == 0 and err == "", err
    return json.loads(out)


def assert_input_error(rc: int, out: str, err: str, command: str, *words: str) -> None:
    assert rc == 2, (rc, out, err)
    assert out == ""
    lines = err.splitlines()
    assert len(lines) == 1, f"expected one line on stderr, got {err!r}"
    assert lines[0].startswith(f"mcdpr {command}: error: "), lines[0]
    for w in words:
        assert w in lines[0], (w, lines[0])


# ---------------------------------------------------------------------------------------
# mcdpr tda


@pytest.mark.parametrize("cdpr", [False, True], ids=["mcdpr", "cdpr"])
@pytest.mark.parametrize("name", list(NOMINAL))
def test_tda_json_matches_the_library(capsys, name, cdpr):
    """--json keys feasible, tensions (cable file order), zmp_normalized (per base name),
    conflicts: the values of tension_distribution at the same configuration."""
    argv = ["tda", *conf_args(name)] + (["--cdpr"] if cdpr else [])
    d = run_json(capsys, argv)
    robot = planner.load_robot(name)
    cfg = Configuration.of(robot, *NOMINAL[name])
    td = tension_distribution(robot, cfg, base_conditions=not cdpr)
    assert (d["format"], d["version"]) == ("mcdpr-tda", 1)
    assert set(d) == documented_fields("`mcdpr tda --json` prints")
    assert d["feasible"] is td.feasible and d["base_conditions"] is (not cdpr)
    assert d["cables"] == [c.name for c in robot.cables]
    assert d["conflicts"] == list(td.conflicts)
    if td.feasible:
        np.testing.assert_allclose(d["tensions"], td.tensions, rtol=0, atol=1e-12)
        zn = statics_at(robot, cfg).zmp_normalized(td.tensions)
        assert list(d["zmp_normalized"]) == [b.name for b in robot.bases]
        for j, b in enumerate(robot.bases):
            np.testing.assert_allclose(d["zmp_normalized"][b.name], zn[j])
        assert d["conflicts"] == []
        # the slack to every constraint (with --cdpr the base rows too, which may be violated)
        s = statics_at(robot, cfg)
        assert list(d["slack"]) == list(robot.constraint_labels)
        np.testing.assert_allclose(list(d["slack"].values()), s.slack(td.tensions), atol=1e-9)
        held = [v for k, v in d["slack"].items() if not cdpr or k.startswith("tension_")]
        assert min(held) >= -1e-9 * max(1.0, float(robot.arrays.t_max.max()))
    else:
        assert d["tensions"] is None and d["zmp_normalized"] is None and d["conflicts"]


def test_nominal_configurations_are_feasible(capsys):
    """The MCDPR distribution holds every shipped robot at its nominal configuration."""
    for name in NOMINAL:
        assert run_json(capsys, ["tda", *conf_args(name)])["feasible"] is True, name


def test_tda_human_output(capsys):
    rc, out, err = run(capsys, ["tda", *conf_args("mopick")])
    assert rc == 0 and err == ""
    robot = planner.load_robot("mopick")
    td = tension_distribution(robot, Configuration.of(robot, *NOMINAL["mopick"]))
    assert out.startswith("MoPICK: MCDPR (cable limits, tipping, sliding), payload 0 kg")
    assert "feasible (interval)" in out and "tensions [N]:" in out and "normalised ZMP" in out
    for c, t in zip(robot.cables, td.tensions):
        assert f"  {c.name:<10} {t:10.4f}" in out
    for label in robot.constraint_labels:
        assert label in out
    rc, out, err = run(capsys, ["tda", *conf_args("mopick"), "--cdpr"])
    assert rc == 0 and "classical CDPR (cable limits only)" in out


def test_tda_infeasible_exits_zero(capsys):
    """A 100 kg payload tips MoPICK's bases: exit 0, the conflicting constraints listed
    (human) and in 'conflicts' (JSON), no tensions."""
    argv = ["tda", *conf_args("mopick"), "--payload", "100"]
    rc, out, err = run(capsys, argv)
    assert rc == 0 and err == ""
    assert "infeasible: these constraints cannot hold together:" in out
    d = run_json(capsys, argv)
    robot = planner.load_robot("mopick")
    td = tension_distribution(robot, Configuration.of(robot, *NOMINAL["mopick"]), 100.0)
    assert not td.feasible and d["feasible"] is False
    assert d["tensions"] is None and d["zmp_normalized"] is None and d["slack"] is None
    assert d["conflicts"] == list(td.conflicts) and set(d["conflicts"]) <= set(robot.constraint_labels)
    assert d["payload"] == 100.0
    for c in d["conflicts"]:
        assert f"  {c}" in out


MOPICK_BASES = fmt_bases(NOMINAL["mopick"][1])


@pytest.mark.parametrize("argv,words", [
    (["tda", "mopick", "--platform", "0.4,abc,0.4", "--bases", MOPICK_BASES], ["--platform", "'abc' is not a number"]),
    (["tda", "mopick", "--platform", "0.4,0.4,0.4", "--bases", "1.5,1.5,0;-1.5,1.5,0;-1.5,-1.5,0"],
     ["bases", "4 bases", "got 3"]),
    (["tda", "mopick", "--platform", "0.4,0.4,0.4", "--bases", "1.5,1.5;-1.5,1.5,0;-1.5,-1.5,0;1.5,-1.5,0"],
     ["--bases (base 1)", "expected 3 numbers"]),
    (["tda", "mopick", "--platform", "0.4,0.4,0.4", "--bases", "1.5,1.5,x;-1.5,1.5,0;-1.5,-1.5,0;1.5,-1.5,0"],
     ["--bases (base 1)", "'x' is not a number"]),
    (["tda", "mopick", "--platform", "0.4,0.4", "--bases", MOPICK_BASES], ["platform", "3 numbers", "got 2"]),
    (["tda", "mopick", "--bases", MOPICK_BASES], ["platform", "missing"]),
    (["tda", "mopick", "--platform", "0.4,0.4,0.4"], ["bases", "missing"]),
    (["tda", "no_such_robot", "--platform", "0.4,0.4,0.4", "--bases", MOPICK_BASES],
     ["no_such_robot", "file not found", "mopick"]),
    (["tda", "mopick", "--platform", "0.4,0.4,0.4", "--bases", MOPICK_BASES, "--payload", "-1"],
     ["payload", ">= 0"]),
    (["tda", "mopick", "--platform", "0.4,0.4,0.4", "--bases", MOPICK_BASES, "--payload", "heavy"],
     ["--payload", "not a number"]),
    (["tda", "mopick", "--platform", "0.4,0.4,0.4", "--bases", MOPICK_BASES, "--wrench", "1,2,3"],
     ["--wrench", "expected 6 numbers"]),
    (["tda", "mopick", "--platform", "0.4,nan,0.4", "--bases", MOPICK_BASES], ["finite"]),
    (["tda", "mopick", "--platform", "0.4,0.4,0.4", "--bases", MOPICK_BASES, "--config", "/no/such/file.toml"],
     ["/no/such/file.toml", "file not found"]),
])
def test_tda_bad_input_exits_two_with_one_line(capsys, argv, words):
    assert_input_error(*run(capsys, argv), "tda", *words)


def test_negative_coordinates_as_typed(capsys):
    """``--platform -1.2,2.4`` (a value starting with '-') is a value, not a flag: the
    same answer as ``--platform=-1.2,2.4`` and as the library at x = -1.2; bases with
    negative first coordinates too."""
    bases = "0,0,0;6,0,3.141592653589793"
    a = run(capsys, ["tda", "planar_2base_4cable", "--platform", "-1.2,2.4", "--bases", bases, "--json"])
    b = run(capsys, ["tda", "planar_2base_4cable", "--platform=-1.2,2.4", "--bases", bases, "--json"])
    assert a[0] == b[0] == 0 and a[1] == b[1]
    robot = planner.load_robot("planar_2base_4cable")
    td = tension_distribution(robot, Configuration.of(robot, [-1.2, 2.4], [[0, 0, 0], [6, 0, PI]]))
    assert json.loads(a[1])["conflicts"] == list(td.conflicts)
    # MoPICK mirrored through the origin: bases typed with leading minus signs
    pose, B = NOMINAL["mopick"]
    mirrored = [[-x, -y, yaw] for x, y, yaw in B]
    d = run_json(capsys, ["tda", "mopick", "--platform", "-0.4,-0.4,0.4", "--bases", fmt_bases(mirrored)])
    robot = planner.load_robot("mopick")
    td = tension_distribution(robot, Configuration.of(robot, [-0.4, -0.4, 0.4], mirrored))
    assert d["feasible"] and td.feasible
    np.testing.assert_allclose(d["tensions"], td.tensions, atol=1e-12)
    # a negative payload typed as a value is refused as a payload, not as an unknown flag
    assert_input_error(*run(capsys, ["tda", *conf_args("mopick"), "--payload", "-2"]), "tda", "payload")


@pytest.mark.parametrize("fmt", ["toml", "json"])
def test_config_file(capsys, tmp_path, fmt):
    """--config FILE (TOML or JSON) with platform, bases, payload and wrench gives the
    same answer as the same values on the command line; command-line values override."""
    pose, bases = NOMINAL["fastkit"]
    wrench = [1.0, -2.0, 3.0, 0.1, -0.2, 0.3]
    path = tmp_path / f"cfg.{fmt}"
    if fmt == "json":
        path.write_text(json.dumps({"platform": pose, "bases": bases, "payload": 2.5, "wrench": wrench}))
    else:
        rows = ", ".join("[" + ", ".join(repr(v) for v in b) + "]" for b in bases)
        path.write_text(f"platform = {pose!r}\nbases = [{rows}]\npayload = 2.5\nwrench = {wrench!r}\n")
    from_file = run_json(capsys, ["tda", "fastkit", "--config", str(path)])
    typed = run_json(capsys, ["tda", "fastkit", "--platform", fmt_pose(pose), "--bases", fmt_bases(bases),
                              "--payload", "2.5", "--wrench", fmt_pose(wrench)])
    assert from_file == typed
    robot = planner.load_robot("fastkit")
    td = tension_distribution(robot, Configuration.of(robot, pose, bases), 2.5, np.array(wrench))
    assert from_file["feasible"] is td.feasible and from_file["payload"] == 2.5
    if td.feasible:
        np.testing.assert_allclose(from_file["tensions"], td.tensions, atol=1e-12)
    over = run_json(capsys, ["tda", "fastkit", "--config", str(path), "--payload", "0", "--wrench", "0,0,0,0,0,0"])
    assert over == run_json(capsys, ["tda", *conf_args("fastkit")])
    # margin reads the same file
    m = run_json(capsys, ["margin", "fastkit", "--config", str(path)])
    ref = capacity_margin(robot, Configuration.of(robot, pose, bases),
                          required_wrench_set(robot, Configuration.of(robot, pose, bases), 2.5, None, np.array(wrench)))
    assert abs(m["margin"] - ref.margin) <= 1e-12 * max(1.0, abs(ref.margin))


@pytest.mark.parametrize("fmt,text,words", [
    ("toml", "platform = [0.4, 0.4, 0.4]\nbases = []\ncolour = 'red'\n", ["colour", "unknown field"]),
    ("toml", "platform = [0.4, 0.4, 0.4]\n", ["bases", "missing"]),
    ("toml", "platform = [0.4, 0.4\n", ["invalid TOML"]),
    ("json", '{"platform": [0.4, 0.4, 0.4], "bases": [[1, 1, 0]]}', ["bases", "4 bases"]),
    ("json", '{"platform": [0.4, "a", 0.4], "bases": [[1, 1, 0], [1, 1, 0], [1, 1, 0], [1, 1, 0]]}',
     ["platform", "3 numbers"]),
    ("json", '{"platform": [0.4, 0.4, 0.4], "bases": [[1, 1, 0], [1, 1, 0], [1, 1, 0], [1, 1, 0]], '
             '"payload": "heavy"}', ["payload", ">= 0"]),
    ("json", '{"platform": [0.4, 0.4, 0.4], "bases": [[1, 1, 0], [1, 1, 0], [1, 1, 0], [1, 1, 0]], '
             '"wrench": [1, 2]}', ["wrench", "six numbers"]),
    ("json", '{"platform": [0.4, 0.4, 0.4], ', ["invalid JSON"]),
    ("json", "[1, 2, 3]", ["expected an object"]),
])
def test_config_file_errors(capsys, tmp_path, fmt, text, words):
    path = tmp_path / f"bad.{fmt}"
    path.write_text(text)
    assert_input_error(*run(capsys, ["tda", "mopick", "--config", str(path)]), "tda", str(path), *words)


# ---------------------------------------------------------------------------------------
# mcdpr margin


@pytest.mark.parametrize("method", ["hsm", "hull"])
@pytest.mark.parametrize("name", ["mopick", "planar_2base_4cable", "planar_4base_8cable", "fastkit"])
def test_margin_json_matches_the_library(capsys, name, method):
    d = run_json(capsys, ["margin", *conf_args(name), "--method", method])
    assert (d["format"], d["version"]) == ("mcdpr-margin", 1)
    assert set(d) == documented_fields("`mcdpr margin --json` prints")
    robot = planner.load_robot(name)
    cfg = Configuration.of(robot, *NOMINAL[name])
    ref = capacity_margin(robot, cfg, method=method)
    assert {"margin", "margin_cdpr", "binding"} <= set(d)
    assert d["margin"] == ref.margin and d["margin_cdpr"] == ref.margin_cdpr
    assert d["binding"] == ", ".join(ref.binding)
    assert d["binding_constraints"] == list(ref.binding) and d["binding_cdpr"] == list(ref.binding_cdpr)
    assert d["wrench_components"] == list(robot.platform.model.wrench_names)
    np.testing.assert_allclose(d["rws_vertices"], required_wrench_set(robot, cfg))
    assert d["method"] == method and d["margin"] > 0


def test_margin_rws_box(capsys):
    """--rws-box: the box of half-widths around the weight (2^k vertices, k the non-zero
    widths among the model's components); its margin is the library's, and no larger
    than the point margin."""
    box = "2,2,2,0,0,0"
    d = run_json(capsys, ["margin", *conf_args("mopick"), "--rws-box", box])
    robot = planner.load_robot("mopick")
    cfg = Configuration.of(robot, *NOMINAL["mopick"])
    rws = required_wrench_set(robot, cfg, 0.0, np.array([2, 2, 2, 0, 0, 0.0]))
    assert len(d["rws_vertices"]) == 8
    np.testing.assert_allclose(d["rws_vertices"], rws)
    ref = capacity_margin(robot, cfg, rws)
    assert d["margin"] == ref.margin and d["margin_cdpr"] == ref.margin_cdpr
    point = run_json(capsys, ["margin", *conf_args("mopick")])
    assert d["margin"] <= point["margin"] and d["margin_cdpr"] <= point["margin_cdpr"]
    # planar: only fx and fz count (4 vertices); half-widths are >= 0, as in scenario files
    d2 = run_json(capsys, ["margin", *conf_args("planar_2base_4cable"), "--rws-box", "5,7,5,1,1,1"])
    assert len(d2["rws_vertices"]) == 4
    assert_input_error(*run(capsys, ["margin", *conf_args("mopick"), "--rws-box", "-5,7,5,1,1,1"]), "margin",
                       "--rws-box", ">= 0")
    assert_input_error(*run(capsys, ["margin", *conf_args("mopick"), "--rws-box", "nan,1,1,0,0,0"]), "margin",
                       "--rws-box", "finite")
    assert_input_error(*run(capsys, ["margin", *conf_args("mopick"), "--rws-box", "1,2"]), "margin",
                       "--rws-box", "6 numbers")


def test_margin_human_output(capsys):
    rc, out, err = run(capsys, ["margin", *conf_args("mopick")])
    assert rc == 0 and err == ""
    robot = planner.load_robot("mopick")
    ref = capacity_margin(robot, Configuration.of(robot, *NOMINAL["mopick"]))
    assert "is inside the available wrench set" in out
    assert f"{ref.margin:12.6f}" in out and f"{ref.margin_cdpr:12.6f}" in out
    assert ", ".join(ref.binding) in out
    # 100 kg: not inside, still exit 0
    rc, out, err = run(capsys, ["margin", *conf_args("mopick"), "--payload", "100"])
    assert rc == 0 and "is NOT inside" in out


# ---------------------------------------------------------------------------------------
# mcdpr workspace


def test_workspace_writes_png_and_json(capsys, tmp_path):
    out = tmp_path / "maps" / "mopick.png"
    argv = ["workspace", "mopick", "--bases", MOPICK_BASES, "--grid", "x=-1:1:4,y=-0.9:0.9:3",
            "--platform", "0,0,0.4", "--payload", "0.5", "--rws-box", "1,1,1,0,0,0", "--out", str(out)]
    rc, stdout, err = run(capsys, argv)
    assert rc == 0 and err == ""
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    side = out.with_suffix(".json")
    data = json.loads(side.read_text())
    assert sorted(p.name for p in out.parent.iterdir()) == ["mopick.json", "mopick.png"]
    robot = planner.load_robot("mopick")
    ws = workspace_map(robot, NOMINAL["mopick"][1], [0, 0, 0.4], parse_grid(robot, "x=-1:1:4,y=-0.9:0.9:3"),
                       0.5, np.array([1, 1, 1, 0, 0, 0.0]))
    assert data["axes"] == ["x", "y"] and data["robot"] == "MoPICK"
    np.testing.assert_allclose(data["values"][0], np.linspace(-1, 1, 4))
    np.testing.assert_allclose(data["values"][1], np.linspace(-0.9, 0.9, 3))
    assert np.array(data["margin"]).shape == (3, 4)
    np.testing.assert_array_equal(data["margin"], ws.margin)
    np.testing.assert_array_equal(data["margin_cdpr"], ws.margin_cdpr)
    assert f"{ws.margin.size} poses" in stdout and str(out) in stdout


@pytest.mark.parametrize("extra,words", [
    (["--grid", "q=0:1:2,y=0:1:2"], ["--grid", "q", "not a coordinate"]),
    (["--grid", "x=1:0:2,y=0:1:2"], ["--grid", "x", "STOP > START"]),
    (["--grid", "x=0:1:2"], ["--grid", "exactly two"]),
    (["--grid", "x=0:1:2,y=0:1:2", "--platform", "0,0"], ["--platform", "expected 3 numbers"]),
])
def test_workspace_bad_input(capsys, tmp_path, extra, words):
    out = tmp_path / "ws.png"
    rc, o, e = run(capsys, ["workspace", "mopick", "--bases", MOPICK_BASES, "--out", str(out), *extra])
    assert_input_error(rc, o, e, "workspace", *words)
    assert not tmp_path.exists() or list(tmp_path.iterdir()) == []


def test_workspace_refuses_other_formats(capsys, tmp_path):
    rc, o, e = run(capsys, ["workspace", "mopick", "--bases", MOPICK_BASES, "--grid", "x=0:1:2,y=0:1:2",
                            "--out", str(tmp_path / "ws.jpg")])
    assert_input_error(rc, o, e, "workspace", "--out", ".png")


def test_workspace_infinite_grid_is_a_grid_error(capsys, tmp_path):
    rc, o, e = run(capsys, ["workspace", "mopick", "--bases", MOPICK_BASES, "--grid", "x=0:inf:3,y=0:1:2",
                            "--platform", "0,0,0.4", "--out", str(tmp_path / "ws.png")])
    assert_input_error(rc, o, e, "workspace", "--grid", "x")


# ---------------------------------------------------------------------------------------
# mcdpr study, mcdpr without a command


def test_study_tda_writes_figures_and_summaries(capsys, tmp_path):
    out = tmp_path / "study"
    rc, stdout, err = run(capsys, ["study", "tda", "--samples", "5", "--out", str(out)])
    assert rc == 0 and err == ""
    names = sorted(p.name for p in out.iterdir())
    assert names == ["fastkit_pick_place.png", "mopick_circle.png", "planar_rectangle.png",
                     "summary.json", "summary.md"], names
    for png in out.glob("*.png"):
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    doc = json.loads((out / "summary.json").read_text())
    assert (doc["format"], doc["version"], doc["samples"]) == ("mcdpr-tda-study", 1, 5)
    assert set(doc) == documented_fields("`mcdpr study tda` writes `summary.json`")
    summary = doc["cases"]
    assert set(summary) == {"planar_rectangle", "fastkit_pick_place", "mopick_circle"}
    for key, s in summary.items():
        assert s["samples"] == 5
        for kind in ("cdpr", "mcdpr"):
            assert 0.0 <= s[kind]["feasible_fraction"] <= 1.0
            assert f"{key:<20} {kind:<6}" in stdout
    md = (out / "summary.md").read_text()
    assert md.startswith("# TDA study") and all(k in md for k in summary)
    assert f"written to {out}/" in stdout


def test_study_needs_two_samples(capsys, tmp_path):
    rc, o, e = run(capsys, ["study", "tda", "--samples", "1", "--out", str(tmp_path / "s")])
    assert_input_error(rc, o, e, "study", "--samples")


def test_no_command_prints_help(capsys):
    rc, out, err = run(capsys, [])
    assert rc == 2 and "usage: mcdpr" in out
    for cmd in ("tda", "margin", "workspace", "study"):
        assert cmd in out


@pytest.mark.parametrize("argv,words", [
    (["tda"], "required: robot"),
    (["study", "tda", "--samples", "abc"], "invalid int value: 'abc'"),
    (["tda", "mopick", "--platfrom", "1,2,3"], "unrecognized arguments: --platfrom"),
    (["margin", *conf_args("mopick"), "--method", "simplex"], "invalid choice: 'simplex'"),
])
def test_argument_errors_exit_two(capsys, argv, words):
    """Errors argparse itself finds (missing or unknown arguments, wrong types) exit with
    status 2 and the error on stderr's last line (argparse prints the usage above it)."""
    with pytest.raises(SystemExit) as exc:
        main(argv)
    out, err = capsys.readouterr()
    assert exc.value.code == 2 and out == ""
    assert words in err.splitlines()[-1] and err.splitlines()[-1].startswith("mcdpr")
