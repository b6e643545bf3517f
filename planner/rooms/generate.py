"""Seeded rooms for a robot, and seeded perturbations of a scene, each certified
(:mod:`planner.rooms.certify`) and with its difficulty recorded
(:mod:`planner.rooms.difficulty`), written as ordinary scenario files.

In the spirit of MotionBenchMaker: room ``i`` of a request is drawn from the seed
``request.seed + i`` (attempt ``a`` of it from ``[seed, a]``), so a room is regenerated
exactly from its seed, and a request for more rooms keeps the first ones.

A room (spatial robots) is a rectangular floor with two station tables, shelves and pillars,
a start, and ``waypoints`` way-points: a pick of 0.2-0.6 kg (``pick_mass``) above the first
station, free via points, and a place above the second. Planar robots get a strip along x
with crates and posts. The ``[planning]`` settings and the start layout's shape (the bases'
offsets from the platform) come from a template scenario: by default the first shipped
scenario of the same robot file.
"""

from __future__ import annotations

import json
import os
import re
import tomllib
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np
import tomli_w

from planner.atomic import write_text_atomic
from planner.errors import InputError
from planner.formats import ROOMS
from planner.model.loader import load_robot, resolve_robot_path
from planner.model.robot import Robot
from planner.planning.validity import ValidityChecker
from planner.planning.waypoint_checks import check_waypoints
from planner.rooms.certify import Certificate, NotCertified, certify
from planner.rooms.difficulty import Difficulty, difficulty
from planner.rooms.request import DEFAULT_OBSTACLES, RoomRequest
from planner.rooms.sampling import (TooDense, check_kind, family, free_point, pose_vector, sample_floor,
                                    sample_obstacles, station_pose)
from planner.scenario.loader import load_scenario, scenario_from_dict
from planner.scenario.model import Box, Cylinder, Scenario
from planner.shipped import ROBOTS_DIR, SCENARIOS_DIR, display_path

#: a multi-line array holding only numbers (and arrays of them), as tomli_w writes them
_NUMBER_ARRAY = re.compile(r"\[[\s\d.,eE+\-\[\]]*\]")
#: decimals of the coordinates written (0.1 mm, 0.1 mrad)
DECIMALS = 4


class GenerationError(Exception):
    """A request the generator cannot serve; the message says why and what to try."""


@dataclass(frozen=True)
class GeneratedRoom:
    """A certified room: ``name``, ``seed`` and ``attempt`` it was drawn from, ``data`` the
    scenario file's contents (a dict for TOML, ``robot`` an absolute path), the loaded
    ``scenario``, its ``certificate`` and ``difficulty``."""

    name: str
    seed: int
    attempt: int
    data: dict
    scenario: Scenario
    certificate: Certificate
    difficulty: Difficulty


# -- templates ----------------------------------------------------------------------------

def template_for(robot_file: Path) -> Path | None:
    """The first shipped scenario (by file name) whose robot is ``robot_file``, or None."""
    target = robot_file.resolve()
    for f in sorted(SCENARIOS_DIR.glob("*.toml")):
        try:
            ref = tomllib.loads(f.read_text(encoding="utf-8")).get("robot", "")
            if resolve_robot_path(f.parent / ref if Path(ref).suffix else ref).resolve() == target:
                return f
        except (OSError, tomllib.TOMLDecodeError, InputError):
            continue
    return None


def _layout_and_planning(robot: Robot, template: Scenario | None) -> tuple[np.ndarray, dict]:
    """Base offsets (p, 3) from the platform (x, y, and the yaw itself) and the
    ``[planning]`` table: the template's, or a ring of bases facing the platform and
    generic settings."""
    coords = robot.platform.model.pose_coords
    if template is not None:
        pl = dict(zip(coords, np.asarray(template.start.platform, dtype=float)))
        off = np.array(template.start.bases, dtype=float)
        off[:, 0] -= pl.get("x", 0.0)
        off[:, 1] -= pl.get("y", 0.0)
        p = template.planning
        planning = {"margin_min": p.margin_min, "rws_box": [float(v) for v in p.rws_box], "d_min": p.d_min,
                    "clearance": p.clearance, "time": p.time}
        return off, planning
    reach = min(float(c.length[1]) for c in robot.cables)
    r = min(1.1, 0.4 * reach)
    off = np.zeros((robot.p, 3))
    for j in range(robot.p):
        if family(coords) == "planar":
            side = -1.0 if j % 2 == 0 else 1.0
            off[j] = [side * r * (1 + 0.5 * (j // 2)), 0.0, 0.0 if side < 0 else np.pi]
        else:
            th = 2 * np.pi * j / robot.p + np.pi / robot.p
            off[j] = [r * np.cos(th), r * np.sin(th), np.arctan2(-np.sin(th), -np.cos(th))]
    bodies = [b.radius if b.radius is not None else float(np.max(np.linalg.norm(b.footprint, axis=1)))
              for b in robot.bases]
    planning = {"margin_min": 0.0, "rws_box": [0.0] * 6, "d_min": round(2 * max(bodies) + 0.1, 3),
                "clearance": 0.05, "time": 10.0}
    return off, planning


def _round(v) -> list:
    return [round(float(x), DECIMALS) + 0.0 for x in np.asarray(v, dtype=float).reshape(-1)]


def _obstacle_dict(o) -> dict:
    if isinstance(o, Box):
        d = {"name": o.name, "shape": "box", "center": _round(o.center), "size": _round(o.size)}
        if o.yaw:
            d["yaw"] = round(float(o.yaw), DECIMALS)
        return d
    assert isinstance(o, Cylinder)
    return {"name": o.name, "shape": "cylinder", "center": _round(o.center), "radius": round(o.radius, DECIMALS),
            "height": round(o.height, DECIMALS)}


# -- one room -----------------------------------------------------------------------------

class _Draw:
    """What every room of a request shares: the robot, its template and sizes."""

    def __init__(self, request: RoomRequest):
        self.request = request
        try:
            self.robot_file = resolve_robot_path(request.robot).resolve()
            self.robot = load_robot(self.robot_file)
        except InputError:
            raise
        coords = self.robot.platform.model.pose_coords
        check_kind(coords, display_path(self.robot_file))
        self.coords = coords
        self.kind = family(coords)
        if request.template is not None:
            tpl_path = Path(request.template) if Path(request.template).suffix else SCENARIOS_DIR / f"{request.template}.toml"
            template = load_scenario(tpl_path)
            if template.robot.p != self.robot.p or template.robot.platform.model != self.robot.platform.model:
                raise InputError(str(request.template), "robot", f"the template's robot ({template.robot.name}) does not "
                                 f"have the bases and platform model of {self.robot.name}")
        else:
            found = template_for(self.robot_file)
            template = load_scenario(found) if found else None
        self.template = template
        self.offsets, self.planning = _layout_and_planning(self.robot, template)
        self.z_exit = float(np.max(self.robot.arrays.exit_local[:, 2]))

    def start_layout(self, floor: np.ndarray, x: float, y: float) -> np.ndarray:
        """Start base poses (p, 3) for a platform at (x, y): the template's offsets, kept on
        the floor (by each base's body); planar strips: the bases at the ends (those left of
        the platform in the template at the left end, spaced by d_min), since x-only bases
        cannot pass the obstacles in the middle."""
        bases = self.offsets.copy()
        if self.kind == "planar":
            step = max(float(self.planning["d_min"]), 0.5) + 0.1
            sides = np.where(bases[:, 0] > 0, 1.0, -1.0)
            order = np.argsort(np.abs(bases[:, 0]))
            for side, edge in ((-1.0, floor[0, 0]), (1.0, floor[1, 0])):
                idx = [j for j in order if sides[j] == side]
                for k, j in enumerate(idx):
                    bases[j, 0] = edge - side * (0.6 + k * step)
            return bases
        bases[:, 0] += x
        bases[:, 1] += y
        for j, b in enumerate(self.robot.bases):
            body = b.radius if b.radius is not None else float(np.max(np.linalg.norm(b.footprint, axis=1)))
            bases[j, :2] = np.clip(bases[j, :2], floor[0] + body, floor[1] - body)
        return bases

    def sample(self, rng: np.random.Generator, name: str) -> dict:
        """A room's scenario data (uncertified). Raises :class:`TooDense`, or
        :class:`NotCertified` when no free start or via point is found."""
        req = self.request
        floor = sample_floor(rng, self.kind, req.floor)
        lo, hi = req.obstacles or DEFAULT_OBSTACLES[self.kind]
        n = int(rng.integers(lo, hi + 1))
        obstacles = sample_obstacles(rng, self.kind, floor, n, req.gap, self.z_exit)
        keep = 0.3 + self.planning["clearance"]
        z_lo, z_hi = 0.35 * self.z_exit, 0.5 * self.z_exit

        def free(what: str) -> list[float]:
            pt = free_point(rng, floor, obstacles, keep)
            if pt is None:
                raise NotCertified(f"no free floor point for the {what}")
            return pose_vector(self.coords, pt[0], pt[1], float(rng.uniform(z_lo, z_hi)))

        start = free("start")
        pl = dict(zip(self.coords, start))
        bases = self.start_layout(floor, pl.get("x", 0.0), pl.get("y", 0.0))
        m0, m1 = req.pick_mass or (0.2 * self.robot.platform.mass, 0.6 * self.robot.platform.mass)
        mass = round(float(rng.uniform(m0, m1)), 2)
        waypoints = [{"platform": _round(pose_vector(self.coords, *station_pose(rng, obstacles[0], self.z_exit))),
                      "payload": mass, "action": "pick"}]
        for _ in range(req.waypoints - 2):
            waypoints.append({"platform": _round(free("via point"))})
        waypoints.append({"platform": _round(pose_vector(self.coords, *station_pose(rng, obstacles[1], self.z_exit))),
                          "payload": 0.0, "action": "place"})
        return {"name": name, "robot": str(self.robot_file),
                "floor": {"bounds": [_round(floor[0]), _round(floor[1])]},
                "obstacles": [_obstacle_dict(o) for o in obstacles],
                "start": {"platform": _round(start), "bases": [_round(b) for b in bases]},
                "waypoints": waypoints, "planning": dict(self.planning)}


def _finish(data: dict, name: str, seed: int, attempt: int) -> GeneratedRoom:
    """Load, refuse, certify and measure one room's data; raises :class:`NotCertified` (or
    :class:`InputError` for a way-point no layout can serve)."""
    sc = scenario_from_dict(data, source=name)
    check_waypoints(sc)
    sc, cert = certify(sc, seed)
    bases = [_round(b) for b in cert.start_bases]
    rounded = np.array(bases)
    from planner.model.config import Configuration

    if ValidityChecker(sc, sc.initial_payload)(Configuration(sc.start.platform, rounded)):
        cert_bases = bases
    else:  # rounding moved it off a limit: keep every digit
        cert_bases = [[float(x) for x in b] for b in cert.start_bases]
    data = {**data, "start": {**data["start"], "bases": cert_bases}}
    sc = scenario_from_dict(data, source=name)
    return GeneratedRoom(name, seed, attempt, data, sc, cert, difficulty(sc, cert))


def _room(draw_one: Callable[[np.random.Generator, str], dict], seed: int, attempts: int, name: str,
          what: str) -> GeneratedRoom:
    reasons: Counter = Counter()
    dense = 0
    for a in range(attempts):
        rng = np.random.default_rng([seed, a])
        try:
            return _finish(draw_one(rng, name), name, seed, a)
        except TooDense as exc:
            dense += 1
            reasons[f"too dense: {exc}"] += 1
        except NotCertified as exc:
            reasons[str(exc).split(":")[0] + ": " + ":".join(str(exc).split(":")[1:])[:160]] += 1
        except InputError as exc:
            reasons[f"refused: {exc.problem}"] += 1
    if dense == attempts:
        raise GenerationError(f"{what}: the obstacles do not fit in any of {attempts} tries ({reasons.most_common(1)[0][0]}); "
                              "try fewer obstacles (--obstacles), a smaller --gap or a larger --floor")
    common = "; ".join(f"{r} ({n}x)" for r, n in reasons.most_common(2))
    raise GenerationError(f"{what}: none of {attempts} rooms drawn could be certified ({common}); try a lower "
                          "margin_min (a --template with a lower one), a lighter --pick-mass, fewer obstacles or more --attempts")


def generate_rooms(request: RoomRequest, progress: Callable[[int, int, GeneratedRoom], None] | None = None
                   ) -> list[GeneratedRoom]:
    """``request.count`` certified rooms (see the module docstring); ``progress(i, count,
    room)`` after each. Raises :class:`GenerationError` for a request it cannot serve."""
    draw = _Draw(request)
    rooms = []
    for i in range(request.count):
        seed = request.seed + i
        room = _room(draw.sample, seed, request.attempts, f"room-{seed:04d}", f"room seed {seed}")
        rooms.append(room)
        if progress:
            progress(i + 1, request.count, room)
    return rooms


def perturb_rooms(template: str | Path, count: int, seed: int = 0, jitter: float = 0.3, attempts: int = 40,
                  progress: Callable[[int, int, GeneratedRoom], None] | None = None) -> list[GeneratedRoom]:
    """``count`` certified perturbations of the scenario ``template`` (file or shipped
    name): every obstacle moved by a normal offset of ``jitter`` [m] (x, y; boxes also
    turned by 0.1 rad and resized by up to 10 %), every way-point's x, y by ``jitter / 2``;
    the start re-certified. Obstacles that would leave the floor are kept on it."""
    path = Path(template) if Path(template).suffix else SCENARIOS_DIR / f"{template}.toml"
    base = load_scenario(path)
    raw = tomllib.loads(path.read_text(encoding="utf-8"))
    ref = raw["robot"]
    raw["robot"] = str(resolve_robot_path(path.parent / ref if Path(ref).suffix else ref).resolve())
    raw.pop("transcription", None)  # its step counts belong to the original way-points
    coords = base.robot.platform.model.pose_coords
    floor = np.asarray(base.floor, dtype=float)
    stem = path.stem

    def draw(rng: np.random.Generator, name: str) -> dict:
        data = json.loads(json.dumps(raw))
        data["name"] = name
        for o in data.get("obstacles", []):
            c = np.asarray(o["center"], dtype=float)
            c[:2] = np.clip(c[:2] + rng.normal(0.0, jitter, 2), floor[0], floor[1])
            if family(coords) == "planar" and len(c) == 3:
                c[1] = np.asarray(o["center"], dtype=float)[1]
            o["center"] = _round(c)
            if o.get("shape") == "box":
                o["yaw"] = round(float(o.get("yaw", 0.0) + rng.normal(0.0, 0.1)), DECIMALS) if family(coords) == "spatial" \
                    else o.get("yaw", 0.0)
                s = np.asarray(o["size"], dtype=float)
                s[:2] *= rng.uniform(0.9, 1.1, 2)
                o["size"] = _round(s)
        for w in data["waypoints"]:
            v = np.asarray(w["platform"], dtype=float)
            for i, cname in enumerate(coords):
                if cname in ("x", "y"):
                    v[i] += rng.normal(0.0, jitter / 2)
            w["platform"] = _round(v)
        return data

    rooms = []
    for i in range(count):
        s = seed + i
        room = _room(draw, s, attempts, f"{stem}-perturbed-{s:04d}", f"perturbation seed {s} of {display_path(path)}")
        rooms.append(room)
        if progress:
            progress(i + 1, count, room)
    return rooms


# -- files --------------------------------------------------------------------------------

def robot_reference(robot_file: Path, out_dir: Path) -> str:
    """How a written room names its robot: a shipped robot by its name, any other file by
    its path relative to the room's folder (absolute when on another drive)."""
    robot_file = robot_file.resolve()
    if robot_file.parent == ROBOTS_DIR.resolve():
        return robot_file.stem
    try:
        return os.path.relpath(robot_file, out_dir.resolve())
    except ValueError:
        return str(robot_file)


def room_text(room: GeneratedRoom, robot_ref: str, how: str) -> str:
    """The scenario file of ``room`` (TOML), opening with a comment that says how it was
    made and its difficulty."""
    d = room.difficulty
    head = [f"# {room.name}: generated by {how} (seed {room.seed}, attempt {room.attempt}).",
            f"# Difficulty: {d.obstacles} obstacles, free floor {100 * d.free_area:.0f} %, least certified capacity "
            f"margin {d.least_margin:.3g} N (margin_min {d.margin_min:g} N),",
            f"# {d.blocked_segments} segment(s) whose straight line an obstacle blocks, straight path {d.path_length:.2f} m.",
            "# Certified: the start layout and, for every way-point, a base layout valid with the payload carried in",
            "# and out, reachable from the start by every base without crossing an obstacle.", ""]
    data = {**room.data, "robot": robot_ref}
    text = _NUMBER_ARRAY.sub(lambda m: re.sub(r",\s*]", "]", re.sub(r"\s+", " ", m.group(0)).replace("[ ", "[")),
                             tomli_w.dumps(data))
    if tomllib.loads(text) != data:  # the one-line arrays must say what tomli_w wrote
        text = tomli_w.dumps(data)
    return "\n".join(head) + text


def write_rooms(rooms: list[GeneratedRoom], out_dir: str | Path, how: str, overwrite: bool = False,
                extra: dict | None = None) -> list[Path]:
    """Write each room to ``out_dir/<name>.toml`` and an index ``rooms.json`` (format
    ``mcdpr-rooms``: file, seed, difficulty, certified margins; ``extra`` the request; fields
    in docs/formats.md, "Generated rooms"), atomically. Refuses, before
    writing anything, to replace an existing file unless ``overwrite``."""
    out = Path(out_dir)
    targets = [out / f"{r.name}.toml" for r in rooms] + [out / "rooms.json"]
    if not overwrite:
        for t in targets:
            if t.exists():
                raise InputError(str(t), "", "already exists; pass --overwrite to replace it, or choose another --out")
    written = []
    index = []
    for room, t in zip(rooms, targets):
        ref = robot_reference(Path(room.data["robot"]), out)
        written.append(write_text_atomic(t, room_text(room, ref, how)))
        index.append({"file": t.name, "name": room.name, "seed": room.seed, "attempt": room.attempt,
                      "difficulty": room.difficulty.as_dict(),
                      "certified": {"start_margin": round(room.certificate.start_margin, 4),
                                    "waypoint_margins": [round(m, 4) for m in room.certificate.margins]}})
    written.append(write_text_atomic(targets[-1], json.dumps({**ROOMS.stamp(), "generator": how, "request": extra or {},
                                                               "rooms": index}, indent=1) + "\n"))
    return written
