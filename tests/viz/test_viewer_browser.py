"""The viewer page in a real headless Chromium (Debian's chromium package, driven by
playwright's Python package with the system browser: no browser download): it loads from
a file with no network request and no console error, draws with WebGL, plays, and its
screenshots at two times differ where the robot moved and match where nothing moved.

Skipped only where no chromium binary is installed (the CI script installs it)."""

from __future__ import annotations

import io
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from viz_cases import chromium, path_file, scenario, tmp_root, trajectory_file

from planner.viz.scene import scene_of_file
from planner.viz.viewer import write_viewer

BROWSER = chromium()
pytestmark = pytest.mark.skipif(BROWSER is None, reason="no chromium binary (apt-get install chromium; .ci/run does)")

#: headless Chromium as root needs --no-sandbox; WebGL there is SwiftShader's software GL
ARGS = ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--disable-gpu-sandbox"]


class Page:
    """One viewer page open in headless Chromium; records console errors, page errors and
    every request that is not a file: / data: / blob: URL (those are refused)."""

    def __init__(self, pw, html: Path, viewport=(1200, 800)):
        self.browser = pw.chromium.launch(executable_path=BROWSER, args=ARGS)
        self.page = self.browser.new_page(viewport={"width": viewport[0], "height": viewport[1]})
        self.errors: list[str] = []
        self.remote: list[str] = []
        self.page.on("console", lambda m: self.errors.append(f"console.{m.type}: {m.text}") if m.type == "error" else None)
        self.page.on("pageerror", lambda e: self.errors.append(f"pageerror: {e}"))

        def route(r):
            url = r.request.url
            if url.startswith(("file:", "data:", "blob:")):
                r.continue_()
            else:
                self.remote.append(url)
                r.abort()
        self.page.route("**/*", route)
        t0 = time.perf_counter()
        self.page.goto(html.resolve().as_uri())
        self.page.wait_for_function("window.mcdprViewer && window.mcdprViewer.ready", timeout=30000)
        self.load_time = time.perf_counter() - t0

    def set_time(self, t: float) -> float:
        return self.page.evaluate(f"window.mcdprViewer.setTime({t})")

    def view_shot(self) -> np.ndarray:
        png = self.page.locator("#view canvas").screenshot()
        return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)

    def close(self):
        self.browser.close()


@pytest.fixture(scope="module")
def pw():
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        yield p


@pytest.fixture(scope="module")
def traj_page(pw):
    sc = scenario()
    html = write_viewer(scene_of_file(sc, trajectory_file()), tmp_root() / "viewer" / "trajectory.html")
    page = Page(pw, html)
    yield page
    page.close()


def test_page_loads_offline_without_errors(traj_page):
    assert traj_page.errors == []
    assert traj_page.remote == []
    assert traj_page.page.evaluate("window.mcdprViewer.webgl") is True
    assert traj_page.load_time < 15.0  # generous: scripts/measure_viewer_load.py measures the 3 s goal
    html = Path(traj_page.page.url.removeprefix("file://")).read_text()
    assert "http://" not in html.split('id="scene-data"')[0].split("<script")[0]  # no linked style or script
    assert "<script src" not in html and "<link" not in html


def test_screenshots_differ_where_the_robot_moved_and_match_elsewhere(traj_page):
    d = traj_page.page.evaluate("window.mcdprViewer.duration")
    assert traj_page.set_time(0.1 * d) == pytest.approx(0.1 * d)
    a = traj_page.view_shot()
    traj_page.set_time(0.6 * d)
    b = traj_page.view_shot()
    traj_page.set_time(0.1 * d)
    a2 = traj_page.view_shot()
    assert a.shape == b.shape and a.shape[0] > 300
    moved = np.any(a != b, axis=2)
    assert moved.sum() > 500, "the robot moved between the two times: the frames must differ"
    # nothing moves in the band above the scene (background and the far floor), so it matches
    band = slice(0, a.shape[0] // 12)
    assert not moved[band].any(), f"{moved[band].sum()} pixels changed where nothing moves"
    # and back at the first time the frame is the same again, pixel for pixel
    assert np.array_equal(a, a2)
    assert traj_page.errors == []


def test_controls_play_pause_and_slider(traj_page):
    pg = traj_page.page
    traj_page.set_time(0.0)
    pg.click("#play")
    pg.wait_for_timeout(700)
    assert pg.evaluate("window.mcdprViewer.isPlaying()") is True
    pg.click("#play")
    t = pg.evaluate("window.mcdprViewer.time()")
    assert t > 0.2  # 1x speed for a 31 s trajectory
    assert pg.evaluate("window.mcdprViewer.isPlaying()") is False
    pg.fill("#slider", "500")
    pg.dispatch_event("#slider", "input")
    d = pg.evaluate("window.mcdprViewer.duration")
    assert pg.evaluate("window.mcdprViewer.time()") == pytest.approx(0.5 * d, rel=1e-3)
    assert "binding" in pg.inner_text("#status") and " N" in pg.inner_text("#status")
    assert pg.evaluate("window.mcdprViewer.binding()") != ""
    assert traj_page.errors == []


def test_path_page_loads(pw):
    sc = scenario()
    html = write_viewer(scene_of_file(sc, path_file()), tmp_root() / "viewer" / "path.html")
    page = Page(pw, html)
    try:
        assert page.errors == [] and page.remote == []
        assert page.page.evaluate("window.mcdprViewer.duration") == len(
            __import__("planner.planning.path", fromlist=["load_path"]).load_path(path_file()).states) - 1
        assert "path state" in page.page.inner_text("#clock")
    finally:
        page.close()
