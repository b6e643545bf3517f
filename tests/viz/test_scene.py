"""The viewer's scene (planner/viz/scene.py): display decimation keeps the file's extremes,
the scene of a path and of a trajectory carries what the viewer draws, in the units the
docs give."""

from __future__ import annotations

import json

import numpy as np
import pytest

from viz_cases import path_file, scenario, trajectory_file

from planner.exporters.reader import load_trajectory
from planner.viz.scene import (build_scene, display_indices, file_kind, minmax_decimate, motion_of_path,
                               motion_of_trajectory, scene_of_file)


def test_display_indices_keep_first_and_last_and_the_bound():
    assert display_indices(10, 100).tolist() == list(range(10))
    idx = display_indices(60001, 1500)
    assert idx[0] == 0 and idx[-1] == 60000 and len(idx) <= 1500
    assert np.all(np.diff(idx) > 0)


def test_minmax_decimation_never_loses_a_dip():
    t = np.linspace(0.0, 600.0, 60001)
    y = np.sin(t) + 3.0
    y[31234] = -5.0  # one sample's dip
    tt, yy = minmax_decimate(t, y, 1000)
    assert len(tt) <= 1002
    assert yy.min() == -5.0 and tt[np.argmin(yy)] == t[31234]
    assert yy.max() == pytest.approx(y.max())
    assert np.all(np.diff(tt) > 0)


def test_trajectory_scene_matches_the_file():
    sc = scenario()
    tf = trajectory_file()
    tr = load_trajectory(tf, sc.robot)
    s = build_scene(sc, motion_of_trajectory(sc, tr), "title", tf.name, max_frames=200)
    F = s["frames"]
    assert s["samples"] == len(tr.t) and s["n_frames"] == len(F["t"]) <= 200
    assert F["t"][0] == 0.0 and F["t"][-1] == pytest.approx(tr.t[-1], abs=1e-5)
    assert s["time_label"] == "time [s]"
    # the platform of a point3 robot is its pose; the bases as in the file at the kept samples
    k = len(F["t"]) // 2
    i = int(np.argmin(np.abs(tr.t - F["t"][k])))
    np.testing.assert_allclose(F["platform"][k], tr.platform[i], atol=1e-4)
    np.testing.assert_allclose(F["bases"][k], tr.bases[i], atol=1e-4)
    np.testing.assert_allclose(F["tension"][k], tr.tension[i], atol=1e-3)
    # cables end at the platform (a point platform: the anchors are its position)
    np.testing.assert_allclose(np.array(F["anchors"][k]), np.repeat([tr.platform[i]], 4, axis=0), atol=1e-4)
    # exits ride 1.2 m above their base (MoPICK's exit points)
    np.testing.assert_allclose(np.array(F["exits"][k])[:, 2], 1.2, atol=1e-4)
    # the margin curve keeps the file's least margin; every curve point has a binding name
    assert min(s["margin_curve"]["mu"]) == pytest.approx(float(np.min(tr.margin)), abs=1e-4)
    assert len(s["margin_curve"]["binding"]) == len(s["margin_curve"]["t"])
    assert all(0 <= b < len(s["binding_names"]) for b in F["binding"])
    assert all(":" in n for n in s["binding_names"])  # e.g. tension_min:c2, tipping:M3:edge1
    json.dumps(s, allow_nan=False)  # plain JSON


def test_path_scene_uses_state_index_and_recorded_binding():
    sc = scenario()
    from planner.planning.path import load_path

    pf = path_file()
    path = load_path(pf)
    s = build_scene(sc, motion_of_path(sc, path), "title", pf.name)
    assert s["time_label"] == "path state"
    assert s["duration"] == len(path.states) - 1
    assert s["margin_curve"]["t"] == list(range(len(path.states)))
    names = [s["binding_names"][b] for b in s["margin_curve"]["binding"]]
    assert names == [st.binding for st in path.states]
    assert len(s["waypoints"]) == len(sc.waypoints)
    assert s["waypoints"][-1]["action"] == "place" and "place" in s["waypoints"][-1]["label"]
    shapes = sorted(o["shape"] for o in s["obstacles"])
    assert shapes == ["box", "box", "cylinder", "cylinder"]


def test_file_kind_and_errors(tmp_path):
    from planner.errors import InputError

    assert file_kind(path_file()) == "path"
    assert file_kind(trajectory_file()) == "trajectory"
    bad = tmp_path / "report.json"
    bad.write_text(json.dumps({"format": "mcdpr-job-report", "version": 1}))
    with pytest.raises(InputError, match="neither a path"):
        file_kind(bad)
    with pytest.raises(InputError, match="file not found"):
        scene_of_file(scenario(), tmp_path / "missing.json")
