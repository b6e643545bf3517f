"""Names that would break a format if written raw (a comma, ' #', a quote, ': ', a line
break) survive every writer: the CSV header through the csv module, the YAML joint names
as quoted strings, the bag's joint names. The robot files refuse such names
(tests/model/test_loader.py); here the Robot is built directly."""

from __future__ import annotations

import csv
import dataclasses
import io
import sys
from pathlib import Path

import yaml

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "timing"))
from timing_cases import rrt_path, scenario  # noqa: E402

from planner.exporters import load_trajectory  # noqa: E402
from planner.exporters.bag import read_bag  # noqa: E402
from planner.exporters.ros import ros_joint_names  # noqa: E402
from planner.exporters.table import columns  # noqa: E402
from planner.exporters.writers import write_all  # noqa: E402
from planner.timing import time_path  # noqa: E402
from planner.timing.samples import sample_trajectory  # noqa: E402

AWKWARD_BASES = ["M1, left", "M2 #2", "it's M3", "M4: \"east\""]
AWKWARD_CABLES = ["c1,x", "c2 # y", "c'3", "c4: z\nnext"]


def awkward_robot(robot):
    bases = tuple(dataclasses.replace(b, name=n) for b, n in zip(robot.bases, AWKWARD_BASES))
    cables = tuple(dataclasses.replace(c, name=n) for c, n in zip(robot.cables, AWKWARD_CABLES))
    return dataclasses.replace(robot, name="robot: 'odd' #1\nline", bases=bases, cables=cables)


def test_awkward_names_survive_csv_yaml_json_and_bag(tmp_path):
    sc = scenario()
    traj, _, _ = time_path(sc, rrt_path(), "ruckig")
    s = sample_trajectory(sc, traj, 5.0)
    robot = awkward_robot(sc.robot)
    f = write_all(robot, s, {}, tmp_path)
    with open(f["csv"], newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == columns(robot)
    assert all(len(r) == len(rows[0]) for r in rows[1:])
    assert "cable.c4: z\nnext.tension" in rows[0]
    back = load_trajectory(f["csv"], robot)  # the project's reader too
    assert back.tension.shape == (len(s.t), 4)
    msg = yaml.safe_load(Path(f["yaml"]).read_text())
    assert msg["joint_names"] == ros_joint_names(robot)
    assert msg["joint_names"][0] == "cable_c1,x" and msg["joint_names"][4] == "M1, left_x"
    assert len(msg["points"]) == len(s.t) and msg["header"]["frame_id"] == "world"
    assert load_trajectory(f["json"], robot).margin.shape == (len(s.t),)
    bag = read_bag(f["bag"])
    (_, t1), = bag["/mcdpr/" + AWKWARD_BASES[0] + "/joint_trajectory"]
    assert t1.joint_names == ["cable_c1,x", "M1, left_x", "M1, left_y", "M1, left_yaw"]
    assert io.StringIO(Path(f["yaml"]).read_text()).readline().startswith("# trajectory_msgs")
