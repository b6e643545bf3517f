"""Animations (planner/viz/animate.py, mcdpr animate): the frame count follows fps, speed
and duration, frames have the size asked for, and they change as the robot moves."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image, ImageSequence

from viz_cases import cli, path_file, scenario, trajectory_file

from planner.cli import animate_cmd
from planner.viz.animate import default_speed, frame_times, render_animation
from planner.viz.scene import scene_of_file


def mp4_frames(path) -> tuple[tuple[int, int], list[np.ndarray]]:
    import imageio_ffmpeg

    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    w, h = meta["size"]
    return (w, h), [np.frombuffer(f, np.uint8).reshape(h, w, 3) for f in reader]


def test_frame_times():
    t = frame_times(0.0, 31.0, 10.0, 2.0)
    assert len(t) == 156 and t[1] == pytest.approx(0.2) and t[-1] <= 31.0
    assert len(frame_times(0.0, 1.0, 4.0, 1.0)) == 5  # 0, .25, .5, .75, 1
    assert default_speed(10.0) == 1.0 and default_speed(600.0) == pytest.approx(30.0)


def test_mp4_frame_count_size_and_motion(tmp_path):
    scene = scene_of_file(scenario(), trajectory_file(), max_frames=300)
    out = tmp_path / "a.mp4"
    seen = []
    info = render_animation(scene, out, fps=4.0, view="iso", speed=scene["duration"] / 3.0, size=(320, 240),
                            progress=lambda d, n: seen.append((d, n)))
    assert info.frames == 13 and (info.width, info.height) == (320, 240)
    assert seen[-1] == (13, 13) and len(seen) == 13
    (w, h), frames = mp4_frames(out)
    assert (w, h) == (320, 240) and len(frames) == 13
    diffs = [np.abs(frames[k + 1].astype(int) - frames[k]).mean() for k in range(len(frames) - 1)]
    assert min(diffs) > 0.05, diffs  # the robot (and the clock) move in every step
    assert np.abs(frames[-1].astype(int) - frames[0]).mean() > 1.0  # start and end differ clearly
    assert not list(tmp_path.glob(".*tmp*"))  # written atomically


def test_gif_of_a_path_from_the_cli_with_progress(tmp_path):
    out = tmp_path / "p.gif"
    rc, stdout, err = cli(animate_cmd, ["animate", str(path_file()), "--out", str(out), "--fps", "2", "--speed", "2",
                                        "--view", "top", "--size", "256x192"])
    # the CLI harness has no --quiet flag: the bar is on
    assert rc == 0, err
    im = Image.open(out)
    frames = [np.asarray(f.convert("RGB")) for f in ImageSequence.Iterator(im)]
    n_states = len(__import__("json").loads(path_file().read_text())["states"])
    assert len(frames) == (n_states - 1) + 1  # 2 fps at 2 states per second: one frame per state
    assert frames[0].shape == (192, 256, 3)
    assert any(np.any(frames[k] != frames[0]) for k in range(1, len(frames)))
    assert f"{len(frames)}/{len(frames)} frames" in err and "wrote" in stdout


def test_bad_input(tmp_path):
    rc, _, err = cli(animate_cmd, ["animate", str(path_file()), "--out", str(tmp_path / "a.avi")])
    assert rc == 2 and ".mp4 or .gif" in err
    rc, _, err = cli(animate_cmd, ["animate", str(path_file()), "--out", str(tmp_path / "a.gif"), "--size", "big"])
    assert rc == 2 and "--size" in err
    rc, _, err = cli(animate_cmd, ["animate", str(path_file()), "--out", str(tmp_path / "a.gif"), "--fps", "0"])
    assert rc == 2 and "--fps" in err


def test_quiet_turns_the_progress_bar_off(tmp_path, capsys):
    from planner.cli.main import main

    out = tmp_path / "q.gif"
    assert main(["--quiet", "animate", str(path_file()), "--out", str(out), "--fps", "1", "--size", "128x96"]) == 0
    cap = capsys.readouterr()
    assert "frames" in cap.out and "frames," not in cap.err and "[#" not in cap.err
    assert out.is_file()
