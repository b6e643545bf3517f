"""``mcdpr view``: writes one self-contained page beside the input (or at --out), finds the
scenario the file records, and refuses bad input in one line (exit 2)."""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "timing"))
from timing_cases import cli, exported, path_file, tmp_root  # noqa: E402

from planner.cli import view_cmd  # noqa: E402


def test_view_of_a_path_and_of_a_trajectory(tmp_path):
    p = tmp_path / "path.json"
    shutil.copy(path_file(), p)
    rc, out, err = cli(view_cmd, ["view", str(p)])
    assert rc == 0, err
    page = tmp_path / "path.html"
    assert f"wrote {page}" in out and "display frames" in out
    html = page.read_text()
    assert html.startswith("<!DOCTYPE html>") and "var THREE=" in html and '"time_label":"path state"' in html
    assert "<script src" not in html and "<link" not in html  # every script and style inlined
    traj = Path(exported("toppra").files["json"])
    target = tmp_path / "sub" / "t.html"
    rc, out, err = cli(view_cmd, ["view", str(traj), "--out", str(target)])
    assert rc == 0, err
    assert '"time_label":"time [s]"' in target.read_text()


def test_bad_input_is_one_line(tmp_path):
    rc, _, err = cli(view_cmd, ["view", str(tmp_path / "nope.json")])
    assert rc == 2 and "file not found" in err and len(err.strip().splitlines()) == 1
    rc, _, err = cli(view_cmd, ["view", str(path_file()), "--out", str(tmp_path / "x.png")])
    assert rc == 2 and "--out" in err and ".html" in err
    csv = Path(exported("toppra").files["csv"])
    rc, _, err = cli(view_cmd, ["view", str(csv), "--out", str(tmp_path / "c.html")])
    assert rc == 2 and "--scenario" in err, err  # a CSV records no scenario
    rc, out, err = cli(view_cmd, ["view", str(csv), "--scenario", "mopick_test", "--out", str(tmp_path / "c.html")])
    assert rc == 0, err
    assert tmp_root().exists()
