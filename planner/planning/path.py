"""The path every planner returns, and path.json.

path.json keys: ``robot``, ``scenario``, ``planner``, ``seed``, ``planning_time`` [s],
``status`` (``exact`` or ``failed``), ``reason`` (empty on success), ``failure`` (the kind
of failure, :class:`planner.planning.failure.Failure`; empty on success), ``objective``,
``states``: a list of ``{platform, bases, margin, binding, segment}`` (``binding`` the
names of the binding capacity-margin constraints joined by ", "; ``segment`` the 0-based
way-point index the state's segment leads to), plus ``extra`` (planner statistics).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path as FsPath

import numpy as np

from planner.atomic import write_text_atomic
from planner.errors import InputError
from planner.formats import PATH
from planner.model.loader import read_json
from planner.model.config import Configuration
from planner.planning.failure import Failure, legacy_failure


@dataclass
class PathState:
    platform: np.ndarray
    bases: np.ndarray
    margin: float
    binding: str
    segment: int

    @property
    def config(self) -> Configuration:
        return Configuration(np.asarray(self.platform, dtype=float), np.asarray(self.bases, dtype=float))


@dataclass
class Path:
    robot: str
    scenario: str
    planner: str
    seed: int | None
    planning_time: float
    status: str = "exact"
    reason: str = ""
    objective: str = "length"
    states: list[PathState] = field(default_factory=list)
    extra: dict = field(default_factory=dict)
    #: the kind of failure (a :class:`planner.planning.failure.Failure` value) of a failed
    #: path, set by the planner where it failed; empty for an exact path
    failure: str = ""

    def __post_init__(self) -> None:
        if self.status == "failed":
            # a planner that names no kind reports "other"; the reason text is never parsed
            self.failure = Failure(self.failure or Failure.OTHER).value
        elif self.failure:
            raise ValueError(f"a {self.status} path has no failure, got {self.failure!r}")

    @property
    def ok(self) -> bool:
        return self.status == "exact"

    def configurations(self) -> list[Configuration]:
        return [s.config for s in self.states]

    @property
    def margins(self) -> np.ndarray:
        return np.array([s.margin for s in self.states])

    def to_dict(self) -> dict:
        return {
            **PATH.stamp(),
            "robot": self.robot, "scenario": self.scenario, "planner": self.planner, "seed": self.seed,
            "planning_time": self.planning_time, "status": self.status, "reason": self.reason,
            "failure": self.failure, "objective": self.objective,
            "states": [{"platform": np.asarray(s.platform, dtype=float).tolist(),
                        "bases": np.asarray(s.bases, dtype=float).tolist(),
                        "margin": float(s.margin), "binding": s.binding, "segment": int(s.segment)}
                       for s in self.states],
            "extra": self.extra,
        }

    def to_json(self, path) -> FsPath:
        """Write path.json atomically (:func:`planner.atomic.write_text_atomic`)."""
        return write_text_atomic(path, json.dumps(self.to_dict(), indent=1))

    @staticmethod
    def from_dict(d: dict, source: str = "path.json") -> "Path":
        try:
            states = [PathState(np.array(s["platform"], dtype=float), np.array(s["bases"], dtype=float),
                                float(s["margin"]), str(s.get("binding", "")), int(s["segment"]))
                      for s in d["states"]]
            status, reason = d.get("status", "exact"), d.get("reason", "")
            failure = d.get("failure")
            if failure is None:  # written before paths recorded their kind of failure
                failure = legacy_failure(reason).value if status == "failed" else ""
            return Path(robot=d["robot"], scenario=d["scenario"], planner=d["planner"], seed=d.get("seed"),
                        planning_time=float(d["planning_time"]), status=status, reason=reason,
                        objective=d.get("objective", "length"), states=states, extra=d.get("extra", {}),
                        failure=failure)
        except (KeyError, TypeError, ValueError) as exc:
            raise InputError(source, "", f"not a path file: {exc!r}") from None


#: pose coordinates measured in metres (the others are angles)
LINEAR = ("x", "y", "z")
#: path.json's format name and version (fields: docs/formats.md, "path.json")
PATH_FORMAT, PATH_VERSION = PATH.name, PATH.version


@dataclass(frozen=True)
class Lengths:
    """``platform`` [m] length of the platform's position polyline; ``platform_rotation``
    [rad] summed absolute change of its angular coordinates (None for point platforms);
    ``bases`` [m] summed length of every base's x-y polyline, ``per_base`` (p,) each."""

    platform: float
    platform_rotation: float | None
    bases: float
    per_base: tuple[float, ...] = ()


def path_lengths(path: Path, pose_coords: tuple[str, ...]) -> Lengths:
    """Polyline lengths of ``path`` whose platform poses have coordinates ``pose_coords``
    (the robot's ``platform.model.pose_coords``)."""
    lin = [k for k, c in enumerate(pose_coords) if c in LINEAR]
    ang = [k for k, c in enumerate(pose_coords) if c not in LINEAR]
    if len(path.states) < 2:
        p = len(path.states[0].bases) if path.states else 0
        return Lengths(0.0, 0.0 if ang else None, 0.0, (0.0,) * p)
    P = np.array([np.asarray(s.platform, dtype=float) for s in path.states])
    B = np.array([np.asarray(s.bases, dtype=float) for s in path.states])
    dP = np.diff(P, axis=0)
    plat = float(np.linalg.norm(dP[:, lin], axis=1).sum())
    rot = float(np.abs(dP[:, ang]).sum()) if ang else None
    per_base = np.linalg.norm(np.diff(B[:, :, :2], axis=0), axis=2).sum(axis=0)
    return Lengths(plat, rot, float(per_base.sum()), tuple(float(x) for x in per_base))


def load_path(path) -> Path:
    """Read path.json (format ``mcdpr-path``; a file of another format or a newer version is
    refused in one line, one without a format field, as older versions wrote, is read)."""
    path = FsPath(path)
    doc = read_json(path)
    PATH.check(doc, str(path), legacy=True)
    return Path.from_dict(doc, str(path))


def concatenate(parts: list[Path]) -> list[PathState]:
    """States of consecutive segment paths, dropping each segment's first state when it
    repeats the previous segment's last."""
    out: list[PathState] = []
    for p in parts:
        for i, s in enumerate(p.states):
            if i == 0 and out and np.allclose(out[-1].platform, s.platform) and np.allclose(out[-1].bases, s.bases):
                continue
            out.append(s)
    return out
