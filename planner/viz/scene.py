"""The scene of a planned path or an exported trajectory as plain numbers, for the viewer
(:mod:`planner.viz.viewer`) and the animation (:mod:`planner.viz.animate`): the floor,
obstacles, bases, cables and platform of the scenario, and the motion decimated to at most
``max_frames`` display frames (display only: the files are never changed).

Frames and units: world frame, z up, metres, radians, seconds, newtons. A trajectory's time
axis is its time [s]; a path.json has no time, so its axis is the path state index (states
0, 1, ..., linear interpolation between them, ``time_label`` says which).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np

from planner.exporters.reader import ExportedTrajectory
from planner.planning.path import Path
from planner.scenario.model import Box, Scenario
from planner.statics.frames import platform_frame
from planner.statics.snapshot import statics_kernel
from planner.timing.dynamics import static_wrench6
from planner.timing.samples import tensions_along

LOG = logging.getLogger("planner.viz")

#: display frames kept by default: enough for smooth play (the viewer interpolates between
#: them), small enough that a 600 s trajectory at 100 Hz opens in well under 3 s
MAX_FRAMES = 1500
#: points of the margin curve kept by default (min/max per bucket, so no dip is lost)
MAX_CURVE = 4000
#: straight-line steps drawn between two states of a path.json
PATH_SUBSTEPS = 12


@dataclass
class Motion:
    """The motion at K samples: ``t`` (K,) [s or state index], ``platform`` (K, n_pose),
    ``bases`` (K, p, 3) [x, y, yaw], ``tension`` (K, m) [N] (NaN where the TDA has no
    solution), ``margin`` (K,) [N], ``segment`` (K,) and ``payload`` (K,) [kg];
    ``binding`` (K,) names where the source records them (path.json), else None."""

    t: np.ndarray
    platform: np.ndarray
    bases: np.ndarray
    tension: np.ndarray | None
    margin: np.ndarray
    segment: np.ndarray
    payload: np.ndarray
    binding: list[str] | None = None
    time_label: str = "time [s]"
    extra: dict = field(default_factory=dict)


def motion_of_trajectory(scenario: Scenario, tr: ExportedTrajectory) -> Motion:
    """The :class:`Motion` of an exported trajectory (its samples, unchanged)."""
    payloads = scenario.payloads()
    seg = np.clip(tr.segment, 0, max(len(payloads) - 1, 0))
    payload = np.array([payloads[s] for s in seg]) if payloads else np.zeros(len(tr.t))
    return Motion(tr.t, tr.platform, tr.bases, tr.tension, tr.margin, tr.segment, payload)


def motion_of_path(scenario: Scenario, path: Path, substeps: int = PATH_SUBSTEPS) -> Motion:
    """The :class:`Motion` of a path.json: its states at t = 0, 1, ... (state index),
    ``substeps`` straight-line steps between two states (bases' yaws too), tensions from
    the TDA for the static weight and the segment's payload."""
    P = np.array([s.platform for s in path.states], dtype=float)
    B = np.array([s.bases for s in path.states], dtype=float)
    seg = np.array([s.segment for s in path.states], dtype=int)
    mu = np.array([s.margin for s in path.states], dtype=float)
    K = len(P)
    if K == 1:
        ts = np.zeros(1)
    else:
        ts = np.r_[np.repeat(np.arange(K - 1), substeps) + np.tile(np.arange(substeps) / substeps, K - 1), K - 1.0]
    i0 = np.minimum(np.floor(ts).astype(int), K - 1)
    i1 = np.minimum(i0 + 1, K - 1)
    a = (ts - i0)[:, None]
    Pd = (1 - a) * P[i0] + a * P[i1]
    Bd = (1 - a[:, :, None]) * B[i0] + a[:, :, None] * B[i1]
    segd = seg[i1]
    payloads = scenario.payloads()
    payload = np.array([payloads[min(s, len(payloads) - 1)] for s in segd]) if payloads else np.zeros(len(ts))
    T = tensions_static(scenario, Pd, Bd, payload)
    mud = np.interp(ts, np.arange(K), mu)
    m = Motion(ts, Pd, Bd, T, mud, segd, payload, time_label="path state")
    m.extra = {"state_t": np.arange(K, dtype=float), "state_margin": mu,
               "state_binding": [s.binding for s in path.states]}
    return m


def tensions_static(scenario: Scenario, P: np.ndarray, B: np.ndarray, payload: np.ndarray) -> np.ndarray:
    """TDA tensions (K, m) [N] holding the static weight of platform and ``payload`` (K,)
    [kg] at platform poses ``P`` (K, n_pose) and bases ``B`` (K, p, 3); NaN where none."""
    robot = scenario.robot
    X = np.concatenate([P, B.reshape(len(P), -1)], axis=1)
    w = static_wrench6(robot, X, payload)[:, robot.arrays.wrench_rows]
    T, ok = tensions_along(scenario, X, np.ascontiguousarray(w))
    T = np.array(T, dtype=float)
    T[~np.asarray(ok, dtype=bool)] = np.nan
    return T


def display_indices(K: int, max_frames: int) -> np.ndarray:
    """Indices of at most ``max_frames`` samples out of K, evenly spread, first and last kept."""
    if K <= max_frames:
        return np.arange(K)
    return np.unique(np.round(np.linspace(0, K - 1, max_frames)).astype(int))


def minmax_decimate(t: np.ndarray, y: np.ndarray, max_points: int) -> tuple[np.ndarray, np.ndarray]:
    """A curve of at most ``max_points`` points keeping, in each of ``max_points / 2``
    buckets, the samples of least and largest ``y`` (in time order): no dip is lost."""
    K = len(t)
    if K <= max_points:
        return t, y
    edges = np.linspace(0, K, max_points // 2 + 1).astype(int)
    keep = []
    yy = np.where(np.isfinite(y), y, np.inf)
    for a, b in zip(edges[:-1], edges[1:]):
        if b <= a:
            continue
        lo = a + int(np.argmin(yy[a:b]))
        hi = a + int(np.argmax(np.where(np.isfinite(y[a:b]), y[a:b], -np.inf)))
        keep += sorted({lo, hi})
    keep = np.unique(np.r_[0, keep, K - 1])
    return t[keep], y[keep]


def binding_along(scenario: Scenario, P: np.ndarray, B: np.ndarray, payload: np.ndarray) -> list[str]:
    """Names of the constraints binding the capacity margin at each configuration: the
    fast evaluator's binding facet normals in one batch, named (by
    :func:`planner.wrench.aws_hrep.face_info`) only where the normal changes."""
    import itertools

    from planner.model.config import Configuration
    from planner.statics.snapshot import statics_at
    from planner.wrench.aws_hrep import face_info
    from planner.wrench.fast_margin import evaluator
    from planner.wrench.tension_space import tension_spaces

    robot = scenario.robot
    X = np.concatenate([P, B.reshape(len(P), -1)], axis=1)
    w0 = static_wrench6(robot, X, payload)[:, robot.arrays.wrench_rows]
    hw = np.abs(np.asarray(scenario.planning.rws_box, dtype=float))[robot.arrays.wrench_rows]
    corners = np.array(list(itertools.product(*[(-v, v) if v > 0 else (0.0,) for v in hw])))
    rws = w0[:, None, :] + corners[None, :, :]
    fb = evaluator(robot).batch(np.ascontiguousarray(P), np.ascontiguousarray(B), rws, return_binding=True)
    names: list[str] = []
    last_e, last_name = None, ""
    for k in range(len(P)):
        e = fb.normal[k]
        if not np.all(np.isfinite(e)):
            names.append("AWS empty or flat")
            last_e = None
            continue
        if last_e is None or np.max(np.abs(e - last_e)) > 1e-6:
            s = statics_at(robot, Configuration(P[k], B[k]))
            last_name = ", ".join(face_info(s.W, tension_spaces(robot, s, True), e)[1]) or "-"
            last_e = e
        names.append(last_name)
    return names


def _hull(points: np.ndarray) -> list[list[float]]:
    from scipy.spatial import ConvexHull

    pts = np.asarray(points, dtype=float)
    if len(pts) < 3:
        return pts.tolist()
    try:
        return pts[ConvexHull(pts).vertices].tolist()
    except Exception:  # noqa: BLE001 - collinear contacts: draw them as given
        return pts.tolist()


def _r(a, nd: int = 4):
    """Rounded nested lists (JSON; 0.1 mm, 0.1 mrad, 0.1 mN at nd = 4), NaN as None."""
    arr = np.round(np.asarray(a, dtype=float), nd)
    out = arr.tolist()
    if np.isfinite(arr).all():
        return out

    def fix(v):
        if isinstance(v, list):
            return [fix(x) for x in v]
        return None if v != v or v in (float("inf"), float("-inf")) else v
    return fix(out)


def static_scene(scenario: Scenario) -> dict:
    """Floor, obstacles, bases, cables, platform and way-points of ``scenario`` (plain values)."""
    robot = scenario.robot
    obstacles = []
    for o in scenario.obstacles:
        if isinstance(o, Box):
            obstacles.append({"name": o.name, "shape": "box", "center": _r(o.center), "size": _r(o.size),
                              "yaw": float(o.yaw)})
        else:
            obstacles.append({"name": o.name, "shape": "cylinder", "center": _r(o.center[:2]),
                              "radius": float(o.radius), "height": float(o.height)})
    bases = []
    for b in robot.bases:
        contacts = np.asarray(b.contacts, dtype=float)[:, :2]
        r = b.radius if b.radius is not None else (None if b.footprint is not None
                                                   else float(np.max(np.linalg.norm(contacts, axis=1))))
        bases.append({"name": b.name, "radius": r, "height": float(b.height),
                      "footprint": None if b.footprint is None else _r(np.asarray(b.footprint)[:, :2]),
                      "contacts": _r(_hull(contacts)), "mobility": b.mobility})
    cables = [{"name": c.name, "base": int(c.base), "t_min": float(c.tension[0]), "t_max": float(c.tension[1])}
              for c in robot.cables]
    pl = robot.platform
    waypoints = []
    payloads = scenario.payloads()
    for k, wp in enumerate(scenario.waypoints):
        pos, _ = platform_frame(robot.arrays.model_code, np.ascontiguousarray(wp.platform, dtype=float))
        label = f"wp{k + 1}"
        if wp.action:
            label += f" {wp.action}"
        load = wp.payload if wp.payload is not None else (payloads[k] if k < len(payloads) else 0.0)
        if wp.payload is not None:
            label += f" {load:g} kg"
        waypoints.append({"label": label, "position": _r(pos), "action": wp.action or "", "payload": float(load)})
    return {"scenario": scenario.name, "robot": robot.name, "model": robot.platform.model.name,
            "floor": _r(scenario.floor), "obstacles": obstacles, "bases": bases, "cables": cables,
            "platform": {"radius": pl.radius, "size": None if pl.size is None else _r(pl.size)},
            "waypoints": waypoints, "margin_min": float(scenario.planning.margin_min)}


def _quat(R: np.ndarray) -> list[float]:
    from scipy.spatial.transform import Rotation

    return Rotation.from_matrix(R).as_quat().tolist()  # x, y, z, w


def build_scene(scenario: Scenario, motion: Motion, title: str, source: str, max_frames: int = MAX_FRAMES,
                max_curve: int = MAX_CURVE, with_binding: bool = True) -> dict:
    """The viewer's scene: :func:`static_scene` plus the motion at display frames (world
    positions of the platform, the bases' poses, cable exit and anchor points, tensions),
    the planned paths and the margin curve with the binding constraint's name."""
    robot = scenario.robot
    ra = robot.arrays
    K = len(motion.t)
    idx = display_indices(K, max_frames)
    pos = np.empty((len(idx), 3))
    quat = []
    exits = np.empty((len(idx), robot.m, 3))
    anchors = np.empty((len(idx), robot.m, 3))
    rotates = robot.platform.model.name in ("planar3", "spatial6")
    for f, k in enumerate(idx):
        pose = np.ascontiguousarray(motion.platform[k], dtype=float)
        a, b, _, _, _, _, _ = statics_kernel(ra, pose, np.ascontiguousarray(motion.bases[k], dtype=float), False)
        exits[f], anchors[f] = a, b
        p, R = platform_frame(ra.model_code, pose)
        pos[f] = p
        if rotates:
            quat.append(_quat(R))
    if motion.tension is not None:
        T = np.asarray(motion.tension, dtype=float)[idx]
    else:
        T = tensions_static(scenario, motion.platform[idx], motion.bases[idx], motion.payload[idx])
    # the planned paths (every sample, thinned to 5000 points: lines only)
    pidx = display_indices(K, 5000)
    ppos = np.array([platform_frame(ra.model_code, np.ascontiguousarray(motion.platform[k], dtype=float))[0]
                     for k in pidx])
    scene = static_scene(scenario)
    # the margin curve: a path's own states (with the names it records), else min/max thinned samples
    if "state_t" in motion.extra:
        ct, cmu = motion.extra["state_t"], motion.extra["state_margin"]
        cnames = list(motion.extra["state_binding"])
    else:
        ct, cmu = minmax_decimate(np.asarray(motion.t), np.asarray(motion.margin, dtype=float), max_curve)
        cnames = None
    frame_binding: list[str] = []
    if motion.binding is not None:
        frame_binding = [motion.binding[k] for k in idx]
    elif "state_binding" in motion.extra:
        states = motion.extra["state_binding"]
        frame_binding = [states[int(min(round(motion.t[k]), len(states) - 1))] for k in idx]
    elif with_binding:
        frame_binding = binding_along(scenario, motion.platform[idx], motion.bases[idx], motion.payload[idx])
    names = sorted(set(frame_binding) | set(cnames or []))
    lookup = {n: i for i, n in enumerate(names)}
    if cnames is None and frame_binding:  # each curve point takes its display frame's name
        ft = np.asarray(motion.t)[idx]
        near = np.clip(np.searchsorted(ft, ct, side="right") - 1, 0, len(ft) - 1)
        cnames = [frame_binding[j] for j in near]
    scene.update({
        "title": title, "source": source, "time_label": motion.time_label,
        "duration": float(motion.t[-1] - motion.t[0]), "t0": float(motion.t[0]),
        "samples": int(K), "n_frames": int(len(idx)),
        "frames": {"t": _r(np.asarray(motion.t)[idx], 5), "platform": _r(pos), "quat": _r(quat) if rotates else None,
                   "bases": _r(np.asarray(motion.bases)[idx]), "exits": _r(exits), "anchors": _r(anchors),
                   "tension": _r(T, 3), "margin": _r(np.asarray(motion.margin)[idx]),
                   "segment": np.asarray(motion.segment)[idx].astype(int).tolist(),
                   "binding": [lookup[n] for n in frame_binding] if frame_binding else None},
        "paths": {"platform": _r(ppos, 3), "bases": _r(np.asarray(motion.bases)[pidx][:, :, :2].transpose(1, 0, 2), 3)},
        "margin_curve": {"t": _r(ct, 5), "mu": _r(cmu), "binding": [lookup[n] for n in cnames] if cnames else None},
        "binding_names": names,
    })
    LOG.debug("scene of %s: %d samples, %d display frames", source, K, len(idx))
    return scene


def file_kind(file) -> str:
    """``"path"`` (a path.json, format ``mcdpr-path`` or none), ``"trajectory"`` (a
    trajectory.json or .csv); an :class:`~planner.errors.InputError` for anything else."""
    import json
    from pathlib import Path as FsPath

    from planner.errors import InputError
    from planner.formats import TRAJECTORY
    from planner.model.loader import read_text

    f = FsPath(file)
    if not f.is_file():
        raise InputError(str(f), "", "file not found" if not f.exists() else "not a file")
    if f.suffix.lower() == ".csv":
        return "trajectory"
    if f.suffix.lower() != ".json":
        raise InputError(str(f), "", "expected a path.json, trajectory.json or trajectory.csv")
    try:
        doc = json.loads(read_text(f))
    except ValueError as exc:
        raise InputError(str(f), "", f"not valid JSON ({exc})") from None
    if TRAJECTORY.matches(doc):
        return "trajectory"
    fmt = doc.get("format") if isinstance(doc, dict) else None
    if fmt in (None, "mcdpr-path"):
        return "path"
    raise InputError(str(f), "format", f"{fmt!r} is neither a path (mcdpr-path) nor a trajectory (mcdpr-trajectory)")


def scene_of_file(scenario: Scenario, file, max_frames: int = MAX_FRAMES) -> dict:
    """The scene of a path.json or an exported trajectory (.json / .csv) of ``scenario``."""
    from pathlib import Path as FsPath

    from planner.exporters.reader import load_trajectory
    from planner.planning.path import load_path

    name = FsPath(file).name
    if file_kind(file) == "path":
        path = load_path(file)
        title = f"{scenario.name}: {path.planner} path ({len(path.states)} states, {path.status})"
        return build_scene(scenario, motion_of_path(scenario, path), title, name, max_frames)
    tr = load_trajectory(file, scenario.robot)
    meta = tr.metadata or {}
    planner = (meta.get("planner") or {}).get("name", "") if isinstance(meta.get("planner"), dict) else ""
    method = (meta.get("parametrization") or {}).get("method", "") if isinstance(meta.get("parametrization"), dict) else ""
    what = " ".join(x for x in (planner, "path," if planner else "", method, "timing," if method else "") if x)
    title = f"{scenario.name}: {what} {tr.t[-1] - tr.t[0]:.1f} s trajectory".replace("  ", " ")
    return build_scene(scenario, motion_of_trajectory(scenario, tr), title, name, max_frames)
