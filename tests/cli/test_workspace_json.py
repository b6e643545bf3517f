"""The JSON beside a ``mcdpr workspace`` figure: format mcdpr-workspace version 1, its
fields are the ones docs/formats.md documents (both ways), with the request recorded."""

from __future__ import annotations

import json

import numpy as np

from documented import documented_fields
from planner.cli.main import main

BASES = "1.5,1.5,0;-1.5,1.5,0;-1.5,-1.5,0;1.5,-1.5,0"


def test_workspace_json_fields_are_documented(tmp_path, capsys):
    out = tmp_path / "ws.png"
    argv = ["workspace", "mopick", "--bases", BASES, "--grid", "x=-1:1:4,y=-0.9:0.9:3", "--platform", "0,0,0.4",
            "--payload", "0.5", "--rws-box", "1,1,1,0,0,0", "--out", str(out)]
    assert main(argv) == 0
    capsys.readouterr()
    doc = json.loads(out.with_suffix(".json").read_text())
    assert (doc["format"], doc["version"]) == ("mcdpr-workspace", 1)
    assert set(doc) == documented_fields("Fields (format `mcdpr-workspace`, version 1)")
    assert doc["platform_model"] == "point3" and doc["payload"] == 0.5 and doc["rws_box"] == [1, 1, 1, 0, 0, 0]
    assert doc["template"] == [0, 0, 0.4] and np.array(doc["bases"]).shape == (4, 3)
    # margin[i][j] is at axes[0] = values[0][j], axes[1] = values[1][i]
    assert np.array(doc["margin"]).shape == np.array(doc["margin_cdpr"]).shape == (3, 4)
