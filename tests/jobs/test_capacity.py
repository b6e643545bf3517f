"""What a shift may carry at once (issue 19 D1: one part at a time unless the robot file and
the margins allow more): the robot file's platform.max_parts and .max_payload (validated,
errors naming file and field), a job may only lower them, and more than one part needs a base
layout holding the combined payload at every station, else one part at a time."""

from __future__ import annotations

import numpy as np
import pytest

from planner.errors import InputError
from planner.jobs.loader import job_from_dict
from planner.jobs.shift import check_orders, plan_shift
from planner.model.loader import robot_from_dict
from planner.scenario.loader import SCENARIOS_DIR
from planner.shipped import ROBOTS_DIR

SCEN = str(SCENARIOS_DIR / "mopick_experiment.toml")
STATIONS = [{"name": "A", "platform": [1.6, 0.2, 0.5]}, {"name": "B", "platform": [0.4, -0.3, 0.5]},
            {"name": "C", "platform": [1.0, -0.2, 0.5]}]
# two parts picked at A and placed at B: carrying both at once saves a round trip
ORDERS = [{"part": "p1", "mass": 0.2, "pick": "A", "place": "B"}, {"part": "p2", "mass": 0.1, "pick": "A", "place": "B"}]


def _robot(tmp_path, extra: str) -> str:
    text = (ROBOTS_DIR / "mopick.toml").read_text()
    assert "[platform]\nmodel = \"point3\"\nmass = 1.0\n" in text
    f = tmp_path / "robot.toml"
    f.write_text(text.replace("mass = 1.0\n", "mass = 1.0\n" + extra, 1))
    return str(f)


def _job(robot=None, **over):
    raw = {"name": "cap", "scenario": SCEN, "stations": STATIONS, "orders": ORDERS,
           "planner": {"name": "RRTConnect", "time": 5.0, "seed": 3}, "timing": {"method": "toppra"}}
    if robot is not None:
        raw["robot"] = robot
    raw.update(over)
    return job_from_dict(raw, source="job.toml")


@pytest.mark.parametrize("extra,field,words", [
    ("max_parts = 2\n", "platform.max_payload", "needs the total mass"),
    ("max_parts = 0\n", "platform.max_parts", ""),
    ("max_parts = 11\n", "platform.max_parts", ""),
    ("max_parts = true\n", "platform.max_parts", ""),
    ("max_parts = 2\nmax_payload = -1.0\n", "platform.max_payload", ""),
])
def test_bad_capacity_in_a_robot_file_names_file_and_field(tmp_path, extra, field, words):
    import tomllib

    f = _robot(tmp_path, extra)
    with pytest.raises(InputError) as err:
        robot_from_dict(tomllib.loads(open(f).read()), source=f)
    assert (err.value.source, err.value.field) == (f, field) and words in err.value.problem


def test_the_capacity_comes_from_the_robot_file_and_a_job_may_only_lower_it(tmp_path):
    assert _job().sequencing.max_parts == 1 and _job().sequencing.max_payload is None  # default: one at a time
    robot = _robot(tmp_path, "max_parts = 2\nmax_payload = 0.5\n")
    q = _job(robot).sequencing
    assert (q.max_parts, q.max_payload) == (2, 0.5) and "robot file" in q.capacity
    q = _job(robot, sequencing={"max_parts": 1, "max_payload": 0.4}).sequencing
    assert (q.max_parts, q.max_payload) == (1, 0.4) and "lowered by sequencing.max_parts" in q.capacity
    for seq, field in (({"max_parts": 3}, "sequencing.max_parts"), ({"max_payload": 0.8}, "sequencing.max_payload")):
        with pytest.raises(InputError) as err:
            _job(robot, sequencing=seq)
        assert (err.value.source, err.value.field) == ("job.toml", field) and "only lower" in err.value.problem
    with pytest.raises(InputError) as err:  # a job alone cannot carry two parts
        _job(sequencing={"max_parts": 2, "max_payload": 0.5})
    assert err.value.field == "sequencing.max_parts" and "platform.max_parts = 1" in err.value.problem
    with pytest.raises(InputError) as err:
        _job(_robot(tmp_path, "max_parts = 2\nmax_payload = 0.15\n"))
    assert err.value.field == "orders[0].mass" and "0.15 kg" in err.value.problem


def test_two_parts_at_once_when_every_station_holds_them(tmp_path):
    job = check_orders(_job(_robot(tmp_path, "max_parts = 2\nmax_payload = 0.3\n")))
    assert job.sequencing.max_parts == 2 and "every station holds 0.3 kg" in job.sequencing.capacity
    shift = plan_shift(job).shift
    assert shift.max_parts == 2 and shift.max_payload == 0.3
    assert shift.nodes[:2] in ((1, 2), (2, 1))  # both picked at A, then both placed at B
    one = plan_shift(check_orders(_job())).shift
    assert one.max_parts == 1 and shift.estimate < one.estimate - 1.0


def test_one_part_at_a_time_when_a_station_cannot_hold_the_combined_payload(tmp_path):
    # 2 kg on the 1 kg platform: the mopick cables (15 N each) hold the parts one by one, not 2 kg at A or B
    robot = _robot(tmp_path, "max_parts = 2\nmax_payload = 2.0\n")
    job = check_orders(_job(robot))
    q = job.sequencing
    assert q.max_parts == 1 and q.margins_checked
    assert "one part at a time" in q.capacity and "no base layout that holds 2 kg" in q.capacity
    shift = plan_shift(job).shift
    assert shift.max_parts == 1 and "one part at a time" in shift.capacity
    n = len(ORDERS)
    assert all(shift.nodes[2 * k] + n == shift.nodes[2 * k + 1] for k in range(n))  # each pick then its place
    # plan_shift checks the margins itself when check_orders was not called
    assert plan_shift(_job(robot)).shift.max_parts == 1
    assert np.isfinite(shift.estimate)
