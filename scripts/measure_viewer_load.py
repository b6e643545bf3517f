"""Measure how fast a long trajectory's viewer page opens and plays in headless Chromium
(issue 16's goal: a 600 s trajectory at 100 Hz opens and plays within 3 s).

Without --trajectory it makes one: `mcdpr plan mopick_test --planner RRTConnect --seed 1`
and `mcdpr time PATH --method cubic --duration 600 --rate 100` (60,001 samples) in a
temporary directory. Then `mcdpr view` writes the page (timed: that is Python reading the
file and thinning it for display), and each repeat opens it in a fresh browser: "open" is
from navigation to the viewer's ready flag (three.js and the scene parsed, first frame
drawn), "playing" until 10 more frames have been drawn after play; the browser's own clock
(from the navigation's start) gives when the first frame was drawn and when the first
frame that moved was drawn. Writes
results/viewer_load/summary.md and summary.json.

    python scripts/measure_viewer_load.py [--trajectory FILE] [--repeats 5] [--out results/viewer_load]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from planner.viz.scene import MAX_FRAMES

ROOT = Path(__file__).resolve().parents[1]
ARGS = ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--disable-gpu-sandbox"]


def mcdpr(*argv: str) -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "planner", *argv], check=True, cwd=ROOT,
                   env={**os.environ, "PYTHONPATH": str(ROOT)})
    return time.perf_counter() - t0


def open_and_play(html: Path, browser: str) -> dict:
    from playwright.sync_api import sync_playwright

    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=browser, args=ARGS)
        page = b.new_page(viewport={"width": 1280, "height": 800})
        errors: list[str] = []
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
        t0 = time.perf_counter()
        page.goto(html.resolve().as_uri())
        page.wait_for_function("window.mcdprViewer && window.mcdprViewer.ready", timeout=60000, polling=10)
        t_open = time.perf_counter() - t0
        n0 = page.evaluate("window.mcdprViewer.drawn")
        page.evaluate("window.mcdprViewer.play()")  # as the play button does, without the driver's click
        page.wait_for_function(f"window.mcdprViewer.drawn >= {n0 + 2}", timeout=60000, polling=10)
        first_played_ms = page.evaluate("window.mcdprViewer.drawnAt")  # the first frame that moved
        page.wait_for_function(f"window.mcdprViewer.drawn >= {n0 + 10}", timeout=60000, polling=10)
        t_play = time.perf_counter() - t0
        page.wait_for_timeout(2000)
        n1 = page.evaluate("window.mcdprViewer.drawn")
        fps = (n1 - n0 - 10) / 2.0
        info = page.evaluate("({samples: window.mcdprViewer.samples, frames: window.mcdprViewer.frames, "
                             "t: window.mcdprViewer.time(), marks: window.mcdprViewer.marks})")
        b.close()
    return {"open_s": t_open, "playing_s": t_play, "fps": fps, "errors": errors, "first_played_ms": first_played_ms,
            **info}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--trajectory", type=Path, default=None)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--browser", default="/usr/bin/chromium")
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "viewer_load")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="mcdpr-viewer-load-") as tmp:
        tmp = Path(tmp)
        traj = a.trajectory
        made = traj is None
        if made:
            mcdpr("plan", "mopick_test", "--planner", "RRTConnect", "--seed", "1", "--no-figures", "--out", str(tmp))
            mcdpr("time", str(tmp / "path.json"), "--method", "cubic", "--duration", "600", "--rate", "100",
                  "--out", str(tmp))
            traj = tmp / "trajectory.json"
        html = tmp / "viewer.html"
        t_write = mcdpr("view", str(traj), "--out", str(html))
        runs = [open_and_play(html, a.browser) for _ in range(a.repeats)]
        size_mb = html.stat().st_size / 1e6
        traj_mb = traj.stat().st_size / 1e6
    load = os.getloadavg()[0]
    res = {"trajectory": "mopick_test RRTConnect seed 1, cubic 600 s at 100 Hz" if made else traj.name,
           "samples": runs[0]["samples"], "display_frames": runs[0]["frames"], "trajectory_mb": round(traj_mb, 1),
           "page_mb": round(size_mb, 2), "mcdpr_view_s": round(t_write, 2),
           "open_s": [round(r["open_s"], 3) for r in runs], "playing_s": [round(r["playing_s"], 3) for r in runs],
           "fps": [r["fps"] for r in runs],
           "marks_ms": {k: [round(r["marks"][k]) for r in runs] for k in ("script", "parsed", "built", "drawn")},
           "first_played_ms": [round(r["first_played_ms"]) for r in runs],
           "errors": sum(len(r["errors"]) for r in runs),
           "machine": f"{platform.machine()}, {os.cpu_count()} cores, load {load:.1f}", "browser": a.browser,
           "webgl": "SwiftShader (software)"}
    med = statistics.median
    md = f"""# Viewer load time (`python scripts/measure_viewer_load.py --repeats {a.repeats}`)

Trajectory: {res['trajectory']}: {res['samples']} samples ({res['trajectory_mb']} MB of JSON), shown as
{res['display_frames']} display frames (the cap: {MAX_FRAMES}). Page: {res['page_mb']} MB, written by `mcdpr view` in
{res['mcdpr_view_s']} s. Headless Chromium ({res['browser']}), WebGL by {res['webgl']}; {res['machine']}.

| measure | median | runs |
|---|---|---|
| browser clock (from the navigation's start): first frame drawn [s] | {med(res['marks_ms']['drawn']) / 1000:.2f} | {', '.join(f'{v / 1000:.2f}' for v in res['marks_ms']['drawn'])} |
| browser clock: first frame played (play pressed as soon as the page was ready) [s] | {med(res['first_played_ms']) / 1000:.2f} | {', '.join(f'{v / 1000:.2f}' for v in res['first_played_ms'])} |
| driver clock (from the goto call, the tab's start included): open, first frame drawn [s] | {med(res['open_s']):.2f} | {', '.join(f'{v:.2f}' for v in res['open_s'])} |
| driver clock: open + 10 frames played [s] | {med(res['playing_s']):.2f} | {', '.join(f'{v:.2f}' for v in res['playing_s'])} |
| frames drawn per second while playing | {med(res['fps']):.1f} | {', '.join(f'{v:.1f}' for v in res['fps'])} |

Where the opening time goes (ms after navigation started, medians): the viewer's script starts (three.js
and the page parsed) at {med(res['marks_ms']['script']):.0f}; the scene's numbers parsed at
{med(res['marks_ms']['parsed']):.0f}; the 3-D scene built (most of it: creating the WebGL context) at
{med(res['marks_ms']['built']):.0f}; the first frame drawn (its shaders compiled) at {med(res['marks_ms']['drawn']):.0f}.

Console or page errors: {res['errors']}.
"""
    a.out.mkdir(parents=True, exist_ok=True)
    (a.out / "summary.json").write_text(json.dumps(res, indent=1) + "\n")
    (a.out / "summary.md").write_text(md)
    print(md)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
