"""Immutable robot model: platform, wheeled mobile bases and cables.

Frames: the world frame has z up and gravity along -z. Each base frame sits on the floor
(z = 0) at the base pose [x, y, yaw]. The platform frame sits at the platform pose.
All arrays are read-only numpy arrays in SI units.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from functools import cached_property
from typing import NamedTuple

import numpy as np

WRENCH_COMPONENTS = ("fx", "fy", "fz", "mx", "my", "mz")


@dataclass(frozen=True)
class PlatformModel:
    """A platform model: which pose coordinates it has and which wrench rows it keeps.

    ``wrench_rows`` index the 6-D wrench ``[fx, fy, fz, mx, my, mz]`` (moments about the
    platform origin, world frame).
    """

    name: str
    code: int
    pose_coords: tuple[str, ...]
    wrench_rows: tuple[int, ...]

    @property
    def n(self) -> int:
        """Degrees of freedom (rows of the wrench matrix)."""
        return len(self.wrench_rows)

    @property
    def wrench_names(self) -> tuple[str, ...]:
        return tuple(WRENCH_COMPONENTS[i] for i in self.wrench_rows)


PLATFORM_MODELS: dict[str, PlatformModel] = {
    "point2": PlatformModel("point2", 0, ("x", "z"), (0, 2)),
    "planar3": PlatformModel("planar3", 1, ("x", "z", "theta_y"), (0, 2, 4)),
    "point3": PlatformModel("point3", 2, ("x", "y", "z"), (0, 1, 2)),
    "spatial6": PlatformModel("spatial6", 3, ("x", "y", "z", "roll", "pitch", "yaw"), (0, 1, 2, 3, 4, 5)),
}

MOBILITIES = ("holonomic", "diff-drive", "fixed", "x-only")


class ValueEquality:
    """Equality and hashing by value for frozen dataclasses holding numpy arrays (the
    generated ``__eq__`` would compare arrays element-wise and fail)."""

    def _value_key(self) -> tuple:
        out = []
        for f in fields(self):
            if not f.compare:
                continue
            out.append(_freeze(getattr(self, f.name)))
        return tuple(out)

    def __eq__(self, other) -> bool:
        return type(self) is type(other) and self._value_key() == other._value_key()

    def __hash__(self) -> int:
        return hash(self._value_key())

    def fingerprint(self) -> str:
        """A sha256 hex digest of the value (every compared field, floats exactly): equal
        values give equal digests in any process (unlike ``hash``, whose strings are salted)."""
        import hashlib

        return hashlib.sha256(repr(self._value_key()).encode()).hexdigest()


def _freeze(v):
    if isinstance(v, np.ndarray):
        return (v.shape, tuple(v.ravel().tolist()))
    if isinstance(v, ValueEquality):
        return v._value_key()
    if isinstance(v, (tuple, list)):
        return tuple(_freeze(x) for x in v)
    return v


def frozen_array(a) -> np.ndarray:
    """A read-only float copy of ``a``."""
    arr = np.array(a, dtype=float)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class Platform(ValueEquality):
    """The moving platform. ``com`` (3,) in the platform frame, ``inertia`` (3, 3) about the com;
    collision shape a sphere of ``radius`` or a box of full lengths ``size`` (3,), centred on
    the platform origin; ``max_parts`` and ``max_payload`` [kg] what a job's orders may load
    on it at once (the job may only lower them, and the stations' margins must hold it)."""

    model: PlatformModel
    mass: float
    com: np.ndarray
    inertia: np.ndarray
    radius: float | None = 0.05
    size: np.ndarray | None = None
    #: parts it may carry at once (a job's orders; 1: one part at a time)
    max_parts: int = 1
    #: the total mass [kg] of the parts it may carry at once (None: any one part's)
    max_payload: float | None = None


@dataclass(frozen=True, eq=False)
class Base(ValueEquality):
    """A wheeled mobile base.

    ``com`` (3,) and ``contacts`` (c, 2) are in the base frame; contacts are wheel-ground
    contact points, convex and counter-clockwise. ``footprint`` (k, 2) or ``radius`` give the
    collision shape, extruded to ``height``. ``speed`` [m/s] and ``yaw_rate`` [rad/s] limit
    its motion; ``friction`` is the Coulomb coefficient (``inf`` disables the sliding check).
    """

    name: str
    mass: float
    com: np.ndarray
    contacts: np.ndarray
    friction: float
    height: float
    mobility: str
    radius: float | None = None
    footprint: np.ndarray | None = None
    speed: float = 0.0
    yaw_rate: float = 0.0
    wheel_radius: float | None = None
    track: float | None = None


@dataclass(frozen=True, eq=False)
class Cable(ValueEquality):
    """A cable from the exit point ``exit`` (3,) on base ``base`` (index, base frame) to the
    anchor ``anchor`` (3,) on the platform (platform frame). ``tension`` = [min, max] in N,
    ``speed`` = max |dl/dt| in m/s, ``length`` = [min, max] in m, ``drum_radius`` [m] of
    the winch (optional, gives winch angles), ``diameter`` [m] for collision checks."""

    name: str
    base: int
    exit: np.ndarray
    anchor: np.ndarray
    tension: np.ndarray
    speed: float
    length: np.ndarray
    drum_radius: float | None = None
    diameter: float = 0.006


class RobotArrays(NamedTuple):
    """Flat arrays of a robot for compiled kernels (one row per cable or per base).

    Contacts are padded to the largest contact count; ``n_contacts`` gives the real count.
    """

    model_code: int
    wrench_rows: np.ndarray  # (n,) int64
    gravity: float
    cable_base: np.ndarray  # (m,) int64
    exit_local: np.ndarray  # (m, 3)
    anchor_local: np.ndarray  # (m, 3)
    t_min: np.ndarray  # (m,)
    t_max: np.ndarray  # (m,)
    base_mass: np.ndarray  # (p,)
    base_com: np.ndarray  # (p, 3)
    friction: np.ndarray  # (p,)
    contacts: np.ndarray  # (p, cmax, 2)
    n_contacts: np.ndarray  # (p,) int64
    base_has_cables: np.ndarray  # (p,) bool


@dataclass(frozen=True, eq=False)
class Robot(ValueEquality):
    """A mobile cable-driven parallel robot. Build it with :func:`planner.load_robot`."""

    name: str
    gravity: float
    platform: Platform
    bases: tuple[Base, ...]
    cables: tuple[Cable, ...]
    source: str = field(default="<memory>", compare=False)

    @property
    def n(self) -> int:
        return self.platform.model.n

    @property
    def m(self) -> int:
        return len(self.cables)

    @property
    def p(self) -> int:
        return len(self.bases)

    @property
    def r(self) -> int:
        """Degree of actuation redundancy m - n."""
        return self.m - self.n

    @cached_property
    def arrays(self) -> RobotArrays:
        cmax = max(len(b.contacts) for b in self.bases)
        contacts = np.zeros((self.p, cmax, 2))
        for j, b in enumerate(self.bases):
            contacts[j, : len(b.contacts)] = b.contacts
        cable_base = np.array([c.base for c in self.cables], dtype=np.int64)
        has = np.zeros(self.p, dtype=bool)
        has[cable_base] = True
        return RobotArrays(
            model_code=self.platform.model.code,
            wrench_rows=np.array(self.platform.model.wrench_rows, dtype=np.int64),
            gravity=float(self.gravity),
            cable_base=cable_base,
            exit_local=np.array([c.exit for c in self.cables]),
            anchor_local=np.array([c.anchor for c in self.cables]),
            t_min=np.array([c.tension[0] for c in self.cables]),
            t_max=np.array([c.tension[1] for c in self.cables]),
            base_mass=np.array([b.mass for b in self.bases]),
            base_com=np.array([b.com for b in self.bases]),
            friction=np.array([b.friction for b in self.bases]),
            contacts=contacts,
            n_contacts=np.array([len(b.contacts) for b in self.bases], dtype=np.int64),
            base_has_cables=has,
        )

    @cached_property
    def constraint_labels(self) -> tuple[str, ...]:
        """Names of the rows of the tension constraint system ``G t <= h``, in row order.

        Order: ``tension_min:<cable>`` for all cables, ``tension_max:<cable>`` for all
        cables, then per base that carries cables: ``tipping:<base>:edge<k>`` (edge from
        contact k to contact k+1, 1-based), ``sliding:<base>:+x|-x|+y|-y`` (friction pyramid
        faces in the base frame; omitted when friction is infinite) and ``lift_off:<base>``.
        """
        labels = [f"tension_min:{c.name}" for c in self.cables]
        labels += [f"tension_max:{c.name}" for c in self.cables]
        for j, b in enumerate(self.bases):
            if not self.arrays.base_has_cables[j]:
                continue
            labels += [f"tipping:{b.name}:edge{k + 1}" for k in range(len(b.contacts))]
            if np.isfinite(b.friction):
                labels += [f"sliding:{b.name}:{d}" for d in ("+x", "-x", "+y", "-y")]
            labels.append(f"lift_off:{b.name}")
        return tuple(labels)

    @cached_property
    def constraint_base(self) -> np.ndarray:
        """(R,) int64: base index of each constraint row, -1 for the cable-limit rows."""
        out = [-1] * (2 * self.m)
        for j, b in enumerate(self.bases):
            if not self.arrays.base_has_cables[j]:
                continue
            k = len(b.contacts) + (4 if np.isfinite(b.friction) else 0) + 1
            out += [j] * k
        return np.array(out, dtype=np.int64)

    def base_index(self, name: str) -> int:
        for j, b in enumerate(self.bases):
            if b.name == name:
                return j
        raise KeyError(name)
