"""The verifier: every exported trajectory passes; injected faults (a shortened duration,
a moved obstacle, corrupted columns, tipping tensions, a sideways diff-drive motion, a
stricter margin, wheel rims too fast, x-only bases off their axis) are caught with their
time and kind; its kernels are checked against
scipy and the project's own."""

from __future__ import annotations

import dataclasses
import json
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "timing"))
from timing_cases import cli, exported, path_file, rrt_path, scenario  # noqa: E402

from conftest import ccw_polygon, examples  # noqa: E402
from documented import documented_fields  # noqa: E402
from planner.cli import time_cmd, verify_cmd  # noqa: E402
from planner.exporters import load_trajectory  # noqa: E402
from planner.exporters.writers import write_all  # noqa: E402
from planner.model.variants import mobility_variant  # noqa: E402
from planner.statics.base_stability import normalized_zmp as project_normalized_zmp  # noqa: E402
from planner.timing.geometric import build_geometric_path  # noqa: E402
from planner.timing.limits import default_limits  # noqa: E402
from planner.timing.samples import sample_trajectory  # noqa: E402
from planner.timing.toppra_param import toppra_trajectory  # noqa: E402
from planner.verification import VerifyOptions, verify_file, verify_trajectory  # noqa: E402
from planner.verification.interpolate import quintic_hermite  # noqa: E402
from planner.verification.stability import normalized_zmp  # noqa: E402


def _json(method="toppra") -> Path:
    rep = exported(method)
    assert rep.ok, rep.message + "\n" + "\n".join(rep.verification.lines(10))
    return Path(rep.files["json"])


def _kinds(rep) -> set[str]:
    return {v.kind for v in rep.violations}


@pytest.mark.parametrize("method", ["toppra", "cubic", "ruckig"])
def test_every_exported_trajectory_passes(method):
    f = _json(method)
    for g in (f, f.with_suffix(".csv")):
        rep = verify_file(g, scenario())
        assert rep.ok, "\n".join(rep.lines(10))
        assert rep.checked == 4 * (len(load_trajectory(f, scenario().robot)) - 1) + 1


def _write(doc, path: Path) -> Path:
    path.write_text(json.dumps(doc))
    return path


def test_shortened_duration_is_caught(tmp_path):
    doc = json.loads(_json().read_text())
    k = 0.6  # the same motion in 60 % of the time
    d, a = doc["data"], doc["accelerations"]
    for c in list(d):
        last = c.split(".")[-1]
        if c == "t":
            d[c] = [k * v for v in d[c]]
        elif last in ("vx", "vy", "vz", "speed") or last.endswith("_rate"):
            d[c] = [v / k for v in d[c]]
    for c in a:
        a[c] = [v / k ** 2 for v in a[c]]
    f = _write(doc, tmp_path / "fast.json")
    rep = verify_file(f, scenario())
    assert {"velocity", "acceleration"} <= _kinds(rep)
    v = next(x for x in rep.violations if x.kind == "velocity")
    assert v.value > v.limit and 0 <= v.t_start <= v.t_worst <= v.t_end <= d["t"][-1]
    rc, out, _ = cli(verify_cmd, ["verify", str(f), "--scenario", "mopick_test"])
    assert rc == 1 and "velocity" in out and "t = " in out


def test_too_short_cubic_is_not_exported(tmp_path):
    from planner.pipeline import time_and_export

    full = exported("cubic").timing.duration
    rep = time_and_export(scenario(), rrt_path(), "cubic", tmp_path / "short", duration=0.5 * full)
    assert not rep.ok and rep.files == {} and not (tmp_path / "short").exists()
    assert {"velocity", "acceleration"} <= _kinds(rep.verification)


def test_moved_obstacle_is_caught():
    f = _json()
    traj = load_trajectory(f, scenario().robot)
    k = len(traj.t) // 2
    xy = traj.platform[k, :2]
    sc = scenario()
    moved = dataclasses.replace(sc.obstacles[2], center=np.array(xy))  # pillar-1 under the platform
    sc2 = dataclasses.replace(sc, obstacles=sc.obstacles[:2] + (moved,) + sc.obstacles[3:])
    rep = verify_trajectory(sc2, traj, VerifyOptions(wrench=False))
    col = [v for v in rep.violations if v.kind == "collision"]
    assert col and any(v.t_start <= traj.t[k] <= v.t_end for v in col)
    assert all("pillar-1" in v.item for v in col)


def test_moved_obstacle_through_the_cli(tmp_path):
    f = _json()
    traj = load_trajectory(f, scenario().robot)
    xy = traj.platform[len(traj.t) // 3, :2]
    src = Path(scenario().source)
    text = src.read_text().replace('robot = "../robots/mopick.toml"',
                                   f'robot = "{(src.parent / "../robots/mopick.toml").resolve()}"')
    text = text.replace("center = [3.4, 0.9]", f"center = [{xy[0]:.4f}, {xy[1]:.4f}]")
    sfile = tmp_path / "moved.toml"
    sfile.write_text(text)
    rc, out, _ = cli(verify_cmd, ["verify", str(f), "--scenario", str(sfile)])
    assert rc == 1 and "collision" in out and "pillar-1" in out


def test_corrupted_columns_are_caught(tmp_path):
    doc = json.loads(_json().read_text())
    doc["data"]["cable.c2.length"][100] += 0.01
    rep = verify_file(_write(doc, tmp_path / "len.json"), scenario(), VerifyOptions(wrench=False, collisions=False))
    assert [v.item for v in rep.violations if v.kind == "consistency"] == ["cable c2 length"]
    doc = json.loads(_json().read_text())
    doc["data"]["cable.c1.tension"][200] = 16.0  # above t_max = 15 N
    doc["data"]["cable.c3.tension"][300] = None  # no tension
    rep = verify_file(_write(doc, tmp_path / "ten.json"), scenario(), VerifyOptions(wrench=False, collisions=False))
    ten = [v for v in rep.violations if v.kind == "tension"]
    assert {v.item for v in ten} == {"cable c1", "cable c3"}
    assert "equilibrium" in _kinds(rep)


def test_tipping_tensions_are_caught(tmp_path):
    # 15 N (within the cable limit) pulling a 5 kg Turtlebot at 1.2 m tips it
    doc = json.loads(_json().read_text())
    for k in range(400, 410):
        doc["data"]["cable.c1.tension"][k] = 15.0
    rep = verify_file(_write(doc, tmp_path / "tip.json"), scenario(), VerifyOptions(wrench=False, collisions=False))
    zmp = [v for v in rep.violations if v.kind == "zmp"]
    assert [v.item for v in zmp] == ["base M1"]
    t = doc["data"]["t"]
    assert zmp[0].t_start == pytest.approx(t[400]) and zmp[0].t_end == pytest.approx(t[409])


def test_stricter_margin_is_caught():
    traj = load_trajectory(_json(), scenario().robot)
    sc = scenario()
    mu = float(np.min(traj.margin))
    sc2 = dataclasses.replace(sc, planning=dataclasses.replace(sc.planning, margin_min=mu + 0.5))
    rep = verify_trajectory(sc2, traj, VerifyOptions(wrench=False, collisions=False))
    assert "margin" in _kinds(rep)


def test_sideways_diff_drive_motion_is_caught(tmp_path):
    sc = scenario()
    geo = build_geometric_path(sc, rrt_path(), align_heading=False)  # yaw held: bases slide sideways
    traj, _ = toppra_trajectory(geo, default_limits(sc.robot), sc.payloads())
    f = write_all(sc.robot, sample_trajectory(sc, traj, 50.0), {}, tmp_path)
    rep = verify_file(f["json"], sc, VerifyOptions(wrench=False, collisions=False))
    assert "nonholonomic" in _kinds(rep)
    xo = mobility_variant(sc.robot, "x-only")  # the same motion by x-only bases: off their x axis
    rep = verify_file(f["json"], dataclasses.replace(sc, robot=xo), VerifyOptions(wrench=False, collisions=False))
    assert any(v.kind == "x_only" and not v.item.endswith("yaw rate") for v in rep.violations)


def test_wheel_rims_and_x_only_bases_are_checked():
    """The smooth toppra export turns the diff-drive bases while they drive: it passes with
    MoPICK's wheels, fails with a track so wide that a turning wheel's rim outruns the base
    speed, and fails for x-only bases (they turn and leave their x axis); holonomic bases
    have neither check."""
    sc = scenario()
    f = _json()
    quick = VerifyOptions(wrench=False, collisions=False)
    wide = dataclasses.replace(sc.robot, bases=tuple(dataclasses.replace(b, track=2.0) for b in sc.robot.bases))
    rep = verify_trajectory(dataclasses.replace(sc, robot=wide), load_trajectory(f, wide), quick)
    rims = [v for v in rep.violations if v.kind == "velocity" and "wheel rim" in v.item]
    assert rims and all(v.value > v.limit for v in rims)
    ok = verify_trajectory(sc, load_trajectory(f, sc.robot), quick)
    assert ok.ok and ok.worst["lateral"] < 0.01 * 0.3
    for mob, caught in (("x-only", True), ("holonomic", False)):
        r = mobility_variant(sc.robot, mob)
        rep = verify_trajectory(dataclasses.replace(sc, robot=r), load_trajectory(f, r), quick)
        assert ("x_only" in _kinds(rep)) == caught and "nonholonomic" not in _kinds(rep)
        if caught:  # they turn (the sideways case: test_sideways_diff_drive_motion_is_caught)
            assert any(v.item.endswith("yaw rate") for v in rep.violations if v.kind == "x_only")


def test_cli_verify_ok_and_bad_input(tmp_path):
    rc, out, err = cli(verify_cmd, ["verify", str(_json("ruckig")), "--scenario", "mopick_test"])
    assert rc == 0 and "OK" in out
    rc, out, err = cli(verify_cmd, ["verify", str(_json("ruckig")), "--json"])
    doc = json.loads(out)
    assert rc == 0 and (doc["format"], doc["version"], doc["passed"]) == ("mcdpr-verification", 1, True)
    assert set(doc) == documented_fields("`mcdpr verify --json` prints")
    rc, out, err = cli(verify_cmd, ["verify", str(tmp_path / "none.json"), "--scenario", "mopick_test"])
    assert rc == 2 and err.count("\n") == 1 and "file not found" in err
    rc, out, err = cli(verify_cmd, ["verify", str(_json()), "--scenario", "fastkit_shelf"])
    assert rc == 2 and "robot 'MoPICK'" in err


def test_cli_verify_uses_the_recorded_scenario(tmp_path):
    """Without --scenario the scenario the file records (with its margin_min); given
    another one, a one-line note on stderr; a CSV records none."""
    f = _json("ruckig")
    rc, out, err = cli(verify_cmd, ["verify", str(f)])
    assert rc == 0 and "OK" in out and err == ""
    rc, out, err = cli(verify_cmd, ["verify", str(f), "--scenario", "mopick_test"])
    assert rc == 0 and err == ""  # the recorded one: no note
    rc, out, err = cli(verify_cmd, ["verify", str(f), "--scenario", "mopick_experiment"])
    note = err.splitlines()[0]  # one line, then whatever checking the other scenario finds
    assert note.startswith("mcdpr verify: note: ") and f"made for scenario {scenario().name!r}" in note, err
    assert "checking it against 'mopick-experiment-6.4.5'" in note
    # a recorded margin_min (a path planned with --margin-min) is the one checked
    doc = json.loads(f.read_text())
    doc["metadata"]["scenario"]["margin_min"] = 1e6
    rc, out, err = cli(verify_cmd, ["verify", str(_write(doc, tmp_path / "m.json"))])
    assert rc == 1 and "margin" in out
    rc, out, err = cli(verify_cmd, ["verify", str(f.with_suffix(".csv"))])
    assert rc == 2 and err.count("\n") == 1 and "give --scenario FILE" in err


def test_cli_time_writes_or_refuses(tmp_path):
    rc, out, err = cli(time_cmd, ["time", str(path_file()), "--method", "ruckig", "--rate", "50", "--out", str(tmp_path / "r")])
    assert rc == 0, out + err
    assert sorted(p.name for p in (tmp_path / "r").iterdir()) == ["trajectory.csv", "trajectory.json", "trajectory.yaml",
                                                                  "trajectory_bag"]
    assert verify_file(tmp_path / "r" / "trajectory.json", scenario()).ok
    rc, out, err = cli(time_cmd, ["time", str(path_file()), "--method", "cubic", "--duration", "5", "--out", str(tmp_path / "c")])
    assert rc == 1 and "VERIFICATION FAILED" in out and not (tmp_path / "c" / "trajectory.json").exists()
    rc, out, err = cli(time_cmd, ["time", str(path_file()), "--method", "toppra", "--rate", "0", "--out", str(tmp_path / "x")])
    assert rc == 2 and "--rate" in err and err.count("\n") == 1
    rc, out, err = cli(time_cmd, ["time", str(path_file()), "--method", "spline", "--out", str(tmp_path / "x")])
    assert rc == 2 and "invalid choice" in err


@examples(25)
@given(seed=st.integers(0, 10_000))
def test_normalized_zmp_matches_the_project(seed):
    from planner.scenario import load_scenario

    rng = np.random.default_rng(seed)
    P = ccw_polygon(rng)
    r = load_scenario("mopick_test").robot
    base = dataclasses.replace(r.bases[0], contacts=P)
    robot = dataclasses.replace(r, bases=(base,) + r.bases[1:])
    pose = np.array([rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-np.pi, np.pi)])
    pts = rng.uniform(-0.8, 0.8, (20, 2))
    B = np.broadcast_to(np.r_[pose], (20, robot.p, 3)).copy()
    c, s = np.cos(pose[2]), np.sin(pose[2])
    world = pose[:2] + pts @ np.array([[c, s], [-s, c]])
    Z = np.broadcast_to(world[:, None, :], (20, robot.p, 2)).copy()
    mine = normalized_zmp(robot, B, Z)[:, 0]
    ref = np.array([project_normalized_zmp(P, q) for q in pts])
    np.testing.assert_allclose(mine, ref, atol=1e-9)


def test_quintic_hermite_matches_scipy():
    from scipy.interpolate import BPoly

    rng = np.random.default_rng(0)
    t = np.cumsum(rng.uniform(0.05, 0.2, 8))
    p, v, a = rng.normal(size=(3, 8))
    tq = np.linspace(t[0], t[-1], 301)
    ref = BPoly.from_derivatives(t, np.stack([p, v, a], axis=1))
    val, d1, d2 = quintic_hermite(t, p[:, None], v[:, None], a[:, None], tq)
    np.testing.assert_allclose(val[:, 0], ref(tq), atol=1e-12)
    np.testing.assert_allclose(d1[:, 0], ref(tq, 1), atol=1e-10)
    np.testing.assert_allclose(d2[:, 0], ref(tq, 2), atol=1e-8)
