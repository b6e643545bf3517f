"""Wrench-feasible workspace maps (planner/wrench/workspace.py, thesis 4.2): grid parsing,
the map's values against pointwise capacity margins, and the figure."""

from __future__ import annotations


import numpy as np
import pytest

import planner
from planner.errors import InputError
from planner.model.config import Configuration
from planner.wrench import capacity_margin, required_wrench_set
from planner.viz.workspace import plot_workspace
from planner.wrench.workspace import WorkspaceMap, parse_grid, reference_margins, workspace_map

MOPICK_BASES = [[1.5, 1.5, 0.0], [-1.5, 1.5, 0.0], [-1.5, -1.5, 0.0], [1.5, -1.5, 0.0]]
PLANAR2_BASES = [[0.0, 0.0, 0.0], [6.0, 0.0, np.pi]]
PLANAR4_BASES = [[0.0, 0.0, 0.0], [1.5, 0.0, 0.0], [4.5, 0.0, np.pi], [6.0, 0.0, np.pi]]
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def mopick():
    return planner.load_robot("mopick")


# ---------------------------------------------------------------------------------------
# parse_grid


@pytest.mark.parametrize("robot_name,text,axes", [
    ("mopick", "x=-1.5:1.5:4,y=-1:1:3", [("x", -1.5, 1.5, 4), ("y", -1.0, 1.0, 3)]),
    ("mopick", " z = 0.2:1.2:2 , x=0:1:2 ", [("z", 0.2, 1.2, 2), ("x", 0.0, 1.0, 2)]),
    ("planar_2base_4cable", "x=1:5:5,z=0.5:2.5:3", [("x", 1.0, 5.0, 5), ("z", 0.5, 2.5, 3)]),
    ("planar_4base_8cable", "theta_y=-0.5:0.5:3,x=2:4:2", [("theta_y", -0.5, 0.5, 3), ("x", 2.0, 4.0, 2)]),
    ("fastkit", "yaw=-0.2:0.2:2,roll=-0.1:0.1:2", [("yaw", -0.2, 0.2, 2), ("roll", -0.1, 0.1, 2)]),
])
def test_parse_grid(robot_name, text, axes):
    grid = parse_grid(planner.load_robot(robot_name), text)
    assert [g[0] for g in grid] == [a[0] for a in axes]
    for (_name, values), (_, lo, hi, k) in zip(grid, axes):
        np.testing.assert_array_equal(values, np.linspace(lo, hi, k))


@pytest.mark.parametrize("text,field,words", [
    ("q=0:1:3,y=0:1:3", "q", "not a coordinate of a point3 platform"),
    ("theta_y=0:1:3,y=0:1:3", "theta_y", "not a coordinate"),  # a planar3 name on point3
    ("x=1:0:3,y=0:1:3", "x", "STOP > START"),
    ("x=0:0:3,y=0:1:3", "x", "STOP > START"),
    ("x=0:1:1,y=0:1:3", "x", "COUNT >= 2"),
    ("x=0:1:-3,y=0:1:3", "x", "COUNT >= 2"),
    ("x=0:1,y=0:1:3", "x", "START:STOP:COUNT"),
    ("x=a:1:3,y=0:1:3", "x", "START:STOP:COUNT"),
    ("x=0:1:2.5,y=0:1:3", "x", "START:STOP:COUNT"),
    ("x=nan:1:3,y=0:1:3", "x", "finite"),
    ("y=0:1:3,x=", "x", "START:STOP:COUNT"),
    ("x0:1:3,y=0:1:3", "", "NAME=START:STOP:COUNT"),
    ("x=0:1:3", "", "exactly two"),
    ("x=0:1:3,y=0:1:3,z=0:1:3", "", "exactly two"),
    ("x=0:1:3,x=0:2:3", "", "exactly two different"),
    ("", "", "exactly two"),
])
def test_parse_grid_errors(mopick, text, field, words):
    with pytest.raises(InputError) as exc:
        parse_grid(mopick, text)
    assert exc.value.source == "grid"  # mcdpr names it --grid (cli.main.as_flags)
    assert exc.value.field == field
    assert words in exc.value.problem, exc.value.problem
    assert "\n" not in str(exc.value)


@pytest.mark.parametrize("text", ["x=0:inf:3,y=0:1:3", "x=-inf:0:3,y=0:1:3"])
def test_parse_grid_rejects_infinite_ranges(mopick, text):
    with pytest.raises(InputError) as exc:
        parse_grid(mopick, text)
    assert exc.value.source == "grid" and exc.value.field == "x"


def test_parse_grid_rejects_extra_range_fields(mopick):
    with pytest.raises(InputError) as exc:
        parse_grid(mopick, "x=0:1:5:7,y=0:1:3")
    assert exc.value.field == "x"


# ---------------------------------------------------------------------------------------
# workspace_map


CASES = {
    "mopick": ("mopick", MOPICK_BASES, [0.0, 0.0, 0.4], "x=-0.8:0.8:4,y=-0.6:0.6:3", 0.5,
               [1, 1, 1, 0, 0, 0]),
    "planar2": ("planar_2base_4cable", PLANAR2_BASES, [3.0, 1.5], "x=0.5:5.5:4,z=0.3:3.3:3", 0.0, None),
    "planar4-theta": ("planar_4base_8cable", PLANAR4_BASES, [3.0, 1.5, 0.0], "x=2.2:3.8:3,theta_y=-0.6:0.6:3",
                      1.0, [5, 0, 5, 0, 1, 0]),
}


def close(a: float, b: float) -> bool:
    """Equal to 1e-9 relative (the compiled evaluator against the reference HSM), or both
    infinite alike."""
    if np.isinf(a) or np.isinf(b):
        return a == b
    return abs(a - b) <= 1e-9 * max(1.0, abs(b))


@pytest.mark.parametrize("margins", [None, reference_margins], ids=["default", "reference"])
@pytest.mark.parametrize("key", list(CASES))
def test_map_values_are_the_pointwise_margins(key, margins):
    """Each grid value is capacity_margin at that pose (with the map's payload and RWS
    box; exactly with ``reference_margins``, to 1e-9 relative with the default compiled
    evaluator), laid out as (len(second axis), len(first axis)); the other pose
    coordinates come from the template."""
    name, bases, template, text, payload, hw = CASES[key]
    robot = planner.load_robot(name)
    grid = parse_grid(robot, text)
    hw = None if hw is None else np.array(hw, dtype=float)
    kw = {} if margins is None else {"margins": margins}
    ws = workspace_map(robot, bases, template, grid, payload, hw, **kw)
    same = (lambda a, b: a == b) if margins is not None else close
    (n0, v0), (n1, v1) = grid
    assert isinstance(ws, WorkspaceMap) and ws.axes == (n0, n1)
    assert ws.margin.shape == ws.margin_cdpr.shape == (len(v1), len(v0))
    np.testing.assert_array_equal(ws.template, template)
    np.testing.assert_array_equal(ws.bases, bases)
    coords = robot.platform.model.pose_coords
    for i1, b in enumerate(v1):
        for i0, a in enumerate(v0):
            pose = np.array(template, dtype=float)
            pose[coords.index(n0)], pose[coords.index(n1)] = a, b
            cfg = Configuration.of(robot, pose, bases)
            ref = capacity_margin(robot, cfg, required_wrench_set(robot, cfg, payload, hw))
            assert same(ws.margin[i1, i0], ref.margin), (a, b, ws.margin[i1, i0], ref.margin)
            assert same(ws.margin_cdpr[i1, i0], ref.margin_cdpr), (a, b, ws.margin_cdpr[i1, i0], ref.margin_cdpr)
    np.testing.assert_array_equal(ws.feasible, ws.margin >= 0)
    np.testing.assert_array_equal(ws.lost_to_bases, (ws.margin_cdpr >= 0) & (ws.margin < 0))


def test_map_has_feasible_and_lost_points():
    """planar_4base_8cable at theta_y = 0 over x, z: the classical CDPR is wrench-feasible
    at more poses than the MCDPR (the margin is never larger with the base rows inside):
    of the 25 poses, 20 are feasible and 5 lost to base tipping or sliding."""
    robot = planner.load_robot("planar_4base_8cable")
    ws = workspace_map(robot, PLANAR4_BASES, [3.0, 1.5, 0.0], parse_grid(robot, "x=2:4:5,z=0.6:2.6:5"))
    assert int(ws.feasible.sum()) == 20 and int(ws.lost_to_bases.sum()) == 5
    inside = ws.margin >= 0
    assert np.all(ws.margin_cdpr[inside] >= ws.margin[inside] - 1e-9)
    assert np.all(ws.feasible <= (ws.margin_cdpr >= 0))


def test_map_uses_the_given_margin_function(mopick):
    """``margins`` receives all grid poses at once (template coordinates kept), the base
    poses, the payload and the box; its values are reshaped onto the grid."""
    seen = {}

    def fake(robot, poses, bases, payload, half_widths):
        seen.update(poses=poses.copy(), bases=np.array(bases), payload=payload, hw=half_widths)
        return poses[:, 0] + 10 * poses[:, 1], -np.ones(len(poses))

    grid = parse_grid(mopick, "y=0:1:2,x=-1:1:3")
    ws = workspace_map(mopick, MOPICK_BASES, [0.1, 0.2, 0.7], grid, 2.0, np.ones(6), margins=fake)
    P = seen["poses"]
    assert P.shape == (6, 3) and np.all(P[:, 2] == 0.7)
    np.testing.assert_array_equal(seen["bases"], MOPICK_BASES)
    assert seen["payload"] == 2.0 and np.all(seen["hw"] == 1.0)
    Y, X = np.meshgrid([0.0, 1.0], [-1.0, 0.0, 1.0])  # axes: first y (columns), then x (rows)
    np.testing.assert_allclose(ws.margin, X + 10 * Y)
    assert not ws.lost_to_bases.any() and not (ws.margin_cdpr >= 0).any()


def test_map_rejects_bad_template(mopick):
    with pytest.raises(InputError):
        workspace_map(mopick, MOPICK_BASES, [0.0, 0.4], parse_grid(mopick, "x=0:1:2,y=0:1:2"))
    with pytest.raises(InputError):
        workspace_map(mopick, MOPICK_BASES[:3], [0.0, 0.0, 0.4], parse_grid(mopick, "x=0:1:2,y=0:1:2"))


# ---------------------------------------------------------------------------------------
# plot_workspace


@pytest.mark.parametrize("key", ["mopick", "planar2"])
def test_plot_writes_the_png_atomically(key, tmp_path):
    """The PNG appears (parent directories created), is a PNG, and no temporary file is
    left beside it; an existing file is replaced."""
    name, bases, template, text, payload, hw = CASES[key]
    robot = planner.load_robot(name)
    ws = workspace_map(robot, bases, template, parse_grid(robot, text), payload,
                       None if hw is None else np.array(hw, dtype=float))
    out = tmp_path / "deep" / "dir" / "ws.png"
    plot_workspace(ws, out)
    assert out.read_bytes()[:8] == PNG_MAGIC
    first = out.stat().st_size
    plot_workspace(ws, str(out), title="again")
    assert out.read_bytes()[:8] == PNG_MAGIC and out.stat().st_size > 0
    assert sorted(p.name for p in out.parent.iterdir()) == ["ws.png"], list(out.parent.iterdir())
    assert first > 0
