"""Shared inputs of the viz tests: the timing tests' cached MoPICK path and its toppra
export (tests/timing/timing_cases.py), and a headless Chromium page for the viewer."""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "timing"))
from timing_cases import cli, exported, path_file, rrt_path, scenario, tmp_root  # noqa: E402,F401

#: where Debian's chromium package puts the browser (the CI script installs it)
CHROMIUM_CANDIDATES = ("/usr/bin/chromium", "/usr/bin/chromium-browser", "/usr/bin/google-chrome")


def chromium() -> str | None:
    """The path of a Chromium binary, or None when none is installed."""
    for c in CHROMIUM_CANDIDATES:
        if Path(c).is_file():
            return c
    return shutil.which("chromium")


def trajectory_file() -> Path:
    rep = exported("toppra")
    assert rep.ok, rep.message
    return Path(rep.files["json"])
