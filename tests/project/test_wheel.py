"""The wheel works on its own: built from the checkout, installed into a fresh virtual
environment outside it (with the lock file), and run from a directory outside the checkout,
it finds its shipped robots and scenarios (package data), runs ``mcdpr tda`` and a short
``mcdpr plan``, announces its first-run compilation and does not compile again next time."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
BASES = "1.5,1.5,0;-1.5,1.5,0;-1.5,-1.5,0;1.5,-1.5,0"


def run(cmd, cwd, env=None, timeout=900):
    r = subprocess.run([str(c) for c in cmd], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert r.returncode == 0, f"{cmd}: exit {r.returncode}\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}"
    return r


def test_wheel_installs_and_runs_outside_the_checkout(tmp_path):
    whl_dir = tmp_path / "wheel"
    run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w", whl_dir, ROOT], cwd=tmp_path)
    (wheel,) = whl_dir.glob("mcdpr_planner-*.whl")
    venv = tmp_path / "venv"
    run([sys.executable, "-m", "venv", venv], cwd=tmp_path)
    run([venv / "bin" / "python", "-m", "pip", "install", "-q", "-c", ROOT / "constraints.txt", wheel], cwd=tmp_path)

    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PYTHON", "VIRTUAL_ENV", "MCDPR_"))}
    env["NUMBA_CACHE_DIR"] = str(tmp_path / "numba-cache")  # a cold first run, whatever this machine cached
    mcdpr = venv / "bin" / "mcdpr"

    # the package imported is the installed one, with its data inside it
    where = run([venv / "bin" / "python", "-c", "import planner, planner.shipped as s; "
                 "print(planner.__file__); print(s.ENVIRONMENTS_DIR)"], cwd=elsewhere, env=env).stdout.split()
    assert all(str(venv) in w for w in where) and not any(str(ROOT) in w for w in where), where

    version = run([mcdpr, "--version"], cwd=elsewhere, env=env).stdout
    assert version.strip().startswith("mcdpr ") and version.split()[1][0].isdigit(), version

    tda = [mcdpr, "tda", "mopick", "--platform", "0.4,0.4,0.4", "--bases", BASES, "--json"]
    first = run(tda, cwd=elsewhere, env=env)
    assert json.loads(first.stdout)["feasible"] is True
    assert "compiling numba kernels, first run on this machine only" in first.stderr, first.stderr
    second = run(tda, cwd=elsewhere, env=env)
    assert "compiling" not in second.stderr, second.stderr  # loaded from the cache
    assert second.stdout == first.stdout

    out = elsewhere / "plan"
    plan = run([mcdpr, "plan", "mopick_experiment", "--time", "5", "--seed", "1", "--out", out], cwd=elsewhere, env=env)
    # cold for the planning kernels: the margin kernel compiled by the helper process, loaded here
    # and its second stage, the edge checks' kernel
    assert "in a second process" in plan.stderr and "zono_single" not in plan.stderr, plan.stderr
    assert "classify_configs" not in plan.stderr and "classify_vector" in plan.stderr, plan.stderr
    path = json.loads((out / "path.json").read_text())
    assert path["status"] == "exact", path.get("reason")
    assert path["extra"]["scenario_file"] == "environments/scenarios/mopick_experiment.toml"

    # the viewer's assets (vendored three.js, page template, script, style) are package data
    page = out / "path.html"
    view = run([mcdpr, "view", out / "path.json", "--out", page], cwd=elsewhere, env=env)
    assert "display frames" in view.stdout, view.stdout
    html = page.read_text()
    assert "var THREE=" in html and "mcdprViewer" in html and "{{" not in html
