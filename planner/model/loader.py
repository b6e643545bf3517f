"""Load and validate robot files (TOML, format in ``docs/formats.md``).

Every problem is reported as :class:`planner.errors.InputError` naming the file, the field
(``bases[1].contacts``) and the problem, in one line.
"""

from __future__ import annotations

import json
import math
import re
import tomllib
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, Strict, ValidationError, field_validator, model_validator

from planner.errors import InputError
from planner.model.robot import MOBILITIES, PLATFORM_MODELS, Base, Cable, Platform, Robot
from planner.model.robot import frozen_array as _ro
from planner.shipped import ROBOTS_DIR, display_path

# Strict numbers: a TOML boolean or a quoted number where a number belongs is an error,
# not silently converted (integers are accepted as floats).
Number = Annotated[float, Strict()]
Finite = Annotated[float, Strict(), Field(allow_inf_nan=False)]
Vec2 = tuple[Finite, Finite]
Vec3 = tuple[Finite, Finite, Finite]
Pair = tuple[Number, Number]


#: collision shapes when a file gives none: a 5 cm sphere for the platform, 6 mm cables
DEFAULT_PLATFORM_RADIUS = 0.05
DEFAULT_CABLE_DIAMETER = 0.006


class _Spec(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=False)


#: a mass [kg]: > 0 and at most 1e12 (huge base masses model immovable bases; near 1e308
#: the statics overflow into NaN tensions)
Mass = Annotated[Finite, Field(gt=0, le=1e12)]


class PlatformSpec(_Spec):
    model: Literal["point2", "planar3", "point3", "spatial6"]
    mass: Mass
    com: Vec3 = (0.0, 0.0, 0.0)
    inertia: Any = None
    radius: Annotated[Finite, Field(gt=0)] | None = None
    size: tuple[Annotated[Finite, Field(gt=0)], Annotated[Finite, Field(gt=0)], Annotated[Finite, Field(gt=0)]] | None = None
    max_parts: Annotated[int, Strict(), Field(ge=1, le=10)] = 1
    max_payload: Mass | None = None

    @model_validator(mode="after")
    def _one_shape(self):
        if self.radius is not None and self.size is not None:
            raise ValueError("give at most one collision shape: 'radius' (sphere) or 'size' (box)")
        return self

    @field_validator("inertia")
    @classmethod
    def _inertia_shape(cls, v):
        """Three principal moments [Ixx, Iyy, Izz] or a 3 x 3 matrix, all finite numbers."""
        if v is None:
            return v
        def number(x, where):
            if isinstance(x, bool) or not isinstance(x, (int, float)):
                raise ValueError(f"{where} must be a number, got {x!r}")
            if not math.isfinite(x):
                raise ValueError(f"{where} must be finite, got {x!r}")
            return float(x)
        if not isinstance(v, list) or len(v) != 3:
            raise ValueError("expected [Ixx, Iyy, Izz] or a 3 x 3 matrix (kg m^2)")
        if all(isinstance(row, list) for row in v):
            if any(len(row) != 3 for row in v):
                raise ValueError("a 3 x 3 matrix needs three rows of three numbers")
            return [[number(x, f"inertia[{i}][{k}]") for k, x in enumerate(row)] for i, row in enumerate(v)]
        return [number(x, f"inertia[{i}]") for i, x in enumerate(v)]


class BaseSpec(_Spec):
    name: Annotated[str, Field(min_length=1)]
    mass: Mass
    com: Vec3
    contacts: list[Vec2]
    friction: Annotated[Number, Field(ge=0)]
    radius: Annotated[Finite, Field(gt=0)] | None = None
    footprint: list[Vec2] | None = None
    height: Annotated[Finite, Field(gt=0)]
    mobility: Literal["holonomic", "diff-drive", "fixed", "x-only"]
    speed: Annotated[Finite, Field(ge=0)] | None = None
    yaw_rate: Annotated[Finite, Field(ge=0)] | None = None
    wheel_radius: Annotated[Finite, Field(gt=0)] | None = None
    track: Annotated[Finite, Field(gt=0)] | None = None

    @field_validator("friction")
    @classmethod
    def _friction_not_nan(cls, v: float) -> float:
        if math.isnan(v):
            raise ValueError("must be a number >= 0 (inf disables the sliding check)")
        return v

    @field_validator("contacts")
    @classmethod
    def _contacts_convex_ccw(cls, v: list) -> list:
        _check_convex_ccw(v, "contacts")
        return v

    @field_validator("footprint")
    @classmethod
    def _footprint_convex_ccw(cls, v):
        if v is not None:
            _check_convex_ccw(v, "footprint")
        return v

    @model_validator(mode="after")
    def _shape_and_limits(self):
        if (self.radius is None) == (self.footprint is None):
            raise ValueError("give exactly one collision shape: 'radius' or 'footprint'")
        if self.mobility != "fixed":
            for f in ("speed", "yaw_rate"):
                if getattr(self, f) is None:
                    raise ValueError(f"'{f}' is required for a {self.mobility} base")
        if self.mobility == "diff-drive":
            for f in ("wheel_radius", "track"):
                if getattr(self, f) is None:
                    raise ValueError(f"'{f}' is required for a diff-drive base")
        if not _point_in_convex(self.contacts, self.com[:2]):
            raise ValueError(
                f"com {list(self.com[:2])} lies outside the contact polygon: the base tips over on its own")
        return self


class CableDefaults(_Spec):
    tension: Pair | None = None
    speed: Annotated[Finite, Field(gt=0)] | None = None
    length: Pair | None = None
    drum_radius: Annotated[Finite, Field(gt=0)] | None = None
    diameter: Annotated[Finite, Field(gt=0)] | None = None


class CableSpec(CableDefaults):
    name: Annotated[str, Field(min_length=1)] | None = None
    base: str
    exit: Vec3
    anchor: Vec3 = (0.0, 0.0, 0.0)


class Defaults(_Spec):
    cable: CableDefaults = CableDefaults()


class RobotSpec(_Spec):
    name: Annotated[str, Field(min_length=1)]
    gravity: Annotated[Finite, Field(gt=0, le=100)] = 9.81  # m/s^2
    platform: PlatformSpec
    bases: Annotated[list[BaseSpec], Field(min_length=1)]
    cables: Annotated[list[CableSpec], Field(min_length=1)]
    defaults: Defaults = Defaults()


def _check_convex_ccw(pts: list, what: str) -> None:
    if len(pts) < 3:
        raise ValueError(f"{what} needs at least three points, got {len(pts)}")
    P = np.asarray(pts, dtype=float)
    e = np.roll(P, -1, axis=0) - P
    turn = e[:, 0] * np.roll(e, -1, axis=0)[:, 1] - e[:, 1] * np.roll(e, -1, axis=0)[:, 0]
    scale = max(1e-12, float(np.max(np.linalg.norm(e, axis=1))) ** 2)
    if np.any(np.linalg.norm(e, axis=1) < 1e-9):
        raise ValueError(f"{what} has repeated points")
    if np.all(turn < -1e-9 * scale):
        raise ValueError(f"{what} are clockwise; list them counter-clockwise")
    if not np.all(turn > 1e-9 * scale):
        raise ValueError(f"{what} do not form a strictly convex polygon")
    # A star polygon turns left everywhere but winds more than once.
    angles = np.arctan2(e[:, 1], e[:, 0])
    wind = np.sum(np.mod(np.diff(np.append(angles, angles[0])), 2 * np.pi))
    if wind > 2 * np.pi + 1e-6:
        raise ValueError(f"{what} do not form a simple convex polygon (they wind more than once)")


def _point_in_convex(pts: list, q) -> bool:
    P = np.asarray(pts, dtype=float)
    e = np.roll(P, -1, axis=0) - P
    d = np.asarray(q, dtype=float) - P
    return bool(np.all(e[:, 0] * d[:, 1] - e[:, 1] * d[:, 0] > 0))


def _field_path(loc: tuple, raw: dict) -> str:
    """('bases', 0, 'contacts') -> "bases[0] 'M1'.contacts"."""
    out = ""
    node: Any = raw
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
            try:
                node = node[part]
                if isinstance(node, dict) and "name" in node:
                    out += f" ({node['name']!r})"
            except (IndexError, KeyError, TypeError):
                node = None
        else:
            if part in ("tuple[float, float, float]", "tuple[tuple[float, float, float], tuple[float, float, float], tuple[float, float, float]]"):
                continue
            out += ("." if out else "") + str(part)
            node = node.get(part) if isinstance(node, dict) else None
    return out


def first_error(err: ValidationError, raw: dict) -> tuple[str, str]:
    e = err.errors()[0]
    msg = e["msg"]
    if msg.startswith("Value error, "):
        msg = msg[len("Value error, "):]
    if e["type"] == "extra_forbidden":
        msg = "unknown field (check the spelling; see docs/formats.md)"
    elif e["type"] == "missing":
        msg = "missing required field"
    elif e["type"] == "literal_error":
        msg = f"{msg}, got {e.get('input')!r}"
    elif "input" in e and e["type"] not in ("value_error", "assertion_error"):
        msg = f"{msg}, got {e['input']!r}"
    return _field_path(tuple(e["loc"]), raw), msg


def robot_from_dict(raw: dict, source: str = "<memory>") -> Robot:
    """Validate a parsed robot file and build the :class:`Robot`."""
    try:
        spec = RobotSpec.model_validate(raw)
    except ValidationError as err:
        fld, msg = first_error(err, raw)
        raise InputError(source, fld, msg) from None

    base_names = [b.name for b in spec.bases]
    for j, b in enumerate(spec.bases):
        _check_name(b.name, f"bases[{j}].name", source)
    for i, c in enumerate(spec.cables):
        if c.name is not None:
            _check_name(c.name, f"cables[{i}].name", source)
    _unique(base_names, "bases", source, "base")
    names: list[str] = []
    cables: list[Cable] = []
    dflt = spec.defaults.cable
    for i, c in enumerate(spec.cables):
        where = f"cables[{i}]"
        name = c.name or f"c{i + 1}"
        names.append(name)
        if c.base not in base_names:
            raise InputError(source, f"{where}.base", f"unknown base {c.base!r} (bases are {', '.join(base_names)})")
        tension = c.tension or dflt.tension
        speed = c.speed or dflt.speed
        length = c.length or dflt.length or (0.0, math.inf)
        if tension is None:
            raise InputError(source, f"{where}.tension", "missing (set it here or in [defaults.cable])")
        if speed is None:
            raise InputError(source, f"{where}.speed", "missing (set it here or in [defaults.cable])")
        fld = f"{where}.tension" if c.tension else "defaults.cable.tension"
        if not (math.isfinite(tension[0]) and math.isfinite(tension[1])):
            raise InputError(source, fld, f"tensions must be finite, got {list(tension)}")
        if tension[0] < 0:
            raise InputError(source, fld, f"minimum tension {tension[0]} N is negative (cables cannot push)")
        if tension[0] > tension[1]:
            raise InputError(source, fld, f"minimum tension {tension[0]} N exceeds maximum {tension[1]} N")
        fld = f"{where}.length" if c.length else "defaults.cable.length"
        if length[0] < 0 or not length[0] < length[1] or math.isnan(length[1]):
            raise InputError(source, fld, f"need 0 <= min < max, got {list(length)}")
        cables.append(Cable(
            name=name, base=base_names.index(c.base), exit=_ro(c.exit), anchor=_ro(c.anchor),
            tension=_ro(tension), speed=float(speed), length=_ro(length),
            drum_radius=c.drum_radius or dflt.drum_radius,
            diameter=float(c.diameter or dflt.diameter or DEFAULT_CABLE_DIAMETER)))
    _unique(names, "cables", source, "cable")

    model = PLATFORM_MODELS[spec.platform.model]
    if len(cables) < model.n:
        raise InputError(source, "cables", f"{len(cables)} cables cannot hold a {model.name} platform ({model.n} DoF needs at least {model.n})")
    inertia = spec.platform.inertia
    if inertia is None:
        I = np.zeros((3, 3))
    else:
        I = np.diag(inertia) if np.ndim(inertia) == 1 else np.array(inertia, dtype=float)
        if not np.allclose(I, I.T) or np.any(np.linalg.eigvalsh(0.5 * (I + I.T)) < 0):
            raise InputError(source, "platform.inertia", "must be symmetric positive semi-definite")
    if spec.platform.max_parts > 1 and spec.platform.max_payload is None:
        raise InputError(source, "platform.max_payload", f"max_parts = {spec.platform.max_parts} needs the total "
                         "mass [kg] of the parts the platform may carry at once")
    shape = (float(spec.platform.radius or DEFAULT_PLATFORM_RADIUS) if spec.platform.size is None else None)
    platform = Platform(model=model, mass=float(spec.platform.mass), com=_ro(spec.platform.com), inertia=_ro(I),
                        radius=shape, size=None if spec.platform.size is None else _ro(spec.platform.size),
                        max_parts=int(spec.platform.max_parts),
                        max_payload=None if spec.platform.max_payload is None else float(spec.platform.max_payload))

    bases = tuple(Base(
        name=b.name, mass=float(b.mass), com=_ro(b.com), contacts=_ro(b.contacts), friction=float(b.friction),
        height=float(b.height), mobility=b.mobility, radius=b.radius,
        footprint=None if b.footprint is None else _ro(b.footprint),
        speed=float(b.speed or 0.0), yaw_rate=float(b.yaw_rate or 0.0),
        wheel_radius=b.wheel_radius, track=b.track) for b in spec.bases)
    assert all(b.mobility in MOBILITIES for b in bases)
    return Robot(name=spec.name, gravity=float(spec.gravity), platform=platform, bases=bases,
                 cables=tuple(cables), source=source)


#: what a base or cable name may hold: it becomes part of ROS joint names and CSV headers
NAME_PATTERN = re.compile(r"[A-Za-z0-9_]+")


def _check_name(name: str, fld: str, source: str) -> None:
    if not NAME_PATTERN.fullmatch(name):
        bad = sorted({ch for ch in name if not NAME_PATTERN.fullmatch(ch)})
        raise InputError(source, fld, f"name {name!r} holds {', '.join(repr(ch) for ch in bad)}: use only letters, "
                         "digits and '_' (names become ROS joint names and CSV column names)")


def _unique(names: list[str], fld: str, source: str, what: str) -> None:
    seen: set[str] = set()
    for i, n in enumerate(names):
        if n in seen:
            raise InputError(source, f"{fld}[{i}].name", f"duplicate {what} name {n!r}")
        seen.add(n)


def read_text(path: str | Path) -> str:
    """The UTF-8 text of a file a user named; a missing, unreadable or non-text file
    becomes :class:`InputError`."""
    path = Path(path)
    try:
        return path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(str(path), "", "file not found") from None
    except IsADirectoryError:
        raise InputError(str(path), "", "is a directory, not a file") from None
    except UnicodeDecodeError as exc:
        raise InputError(str(path), "", f"not UTF-8 text (byte {exc.start}): is it the right file?") from None
    except OSError as exc:
        raise InputError(str(path), "", f"cannot read: {exc.strerror}") from None


def read_toml(path: str | Path) -> dict:
    """Parse a TOML file; syntax errors become :class:`InputError` with the line."""
    path = Path(path)
    text = read_text(path)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(str(path), "", f"invalid TOML: {exc}") from None


def read_json(path: str | Path):
    """Parse a JSON file; a missing file or bad syntax becomes :class:`InputError`."""
    path = Path(path)
    text = read_text(path)
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(str(path), "", f"invalid JSON: {exc}") from None


def load_robot(path: str | Path) -> Robot:
    """Load a robot file (TOML). Shipped robots can be named without a path: ``mopick``."""
    p = shipped_file(path, ROBOTS_DIR, "robots")
    return robot_from_dict(read_toml(p), source=display_path(p))


def shipped_file(path: str | Path, directory: Path, kind: str) -> Path:
    """``path`` if it is a file, else ``directory/<name>.toml`` for a bare name (no suffix)
    that is shipped there (also when a local directory has that name); otherwise an
    InputError listing the shipped ``kind``."""
    p = Path(path)
    if not p.is_file() and not p.suffix and (directory / f"{p.name}.toml").exists():
        p = directory / f"{p.name}.toml"
    if not p.exists():
        shipped = ", ".join(sorted(f.stem for f in directory.glob("*.toml")))
        raise InputError(str(path), "", f"file not found (shipped {kind}: {shipped or 'none'})")
    return p


def resolve_robot_path(path: str | Path) -> Path:
    """The robot file ``path`` names (see :func:`shipped_file`)."""
    return shipped_file(path, ROBOTS_DIR, "robots")
