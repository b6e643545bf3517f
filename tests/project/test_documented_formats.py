"""docs/formats.md documents the fields the writers write: the tables of path.json and
trajectory.json list exactly the top-level fields of a written file."""

from __future__ import annotations

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "timing"))
from timing_cases import exported, rrt_path  # noqa: E402

from documented import documented_fields  # noqa: E402


def test_path_json_fields_are_documented(tmp_path):
    p = rrt_path()
    p.to_json(tmp_path / "path.json")
    doc = json.loads((tmp_path / "path.json").read_text())
    assert doc["format"] == "mcdpr-path" and doc["version"] == 1
    assert set(doc) == documented_fields("`mcdpr plan` (and jobs, per task) write the planned path")


def test_trajectory_json_fields_are_documented():
    rep = exported("toppra")
    doc = json.loads(Path(rep.files["json"]).read_text())
    assert set(doc) == documented_fields("Fields of `trajectory.json`")
    assert {"file", "margin_min"} <= set(doc["metadata"]["scenario"])
