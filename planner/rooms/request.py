"""What a user asks the room generator for: a plain, immutable record, validated once."""

from __future__ import annotations

from dataclasses import dataclass

from planner.errors import InputError

#: obstacle kinds the generator places, with their default shares of the obstacles that
#: are not stations (tables the platform picks from and places on)
KINDS = ("table", "shelf", "pillar")
#: obstacles per room by family when the request gives none (planar strips hold fewer)
DEFAULT_OBSTACLES = {"spatial": (3, 7), "planar": (2, 3)}


@dataclass(frozen=True)
class RoomRequest:
    """A request for seeded random rooms.

    ``robot``: a robot file or a shipped robot name. ``template``: a scenario file (or shipped
    name) whose ``[planning]`` settings and start layout (base poses relative to the
    platform) the rooms take; None: a shipped scenario of the same robot, else generic
    defaults. ``floor``: (lx, ly) [m] of the floor (None: drawn per room; the planar robots'
    floor is a strip along x). ``obstacles``: (least, most) obstacles per room, the two
    station tables included (None: :data:`DEFAULT_OBSTACLES` of the robot's family). ``waypoints``: way-points per room (>= 2: a pick at the first,
    a place at the last, free via points between). ``pick_mass``: (least, most) payload [kg]
    picked (None: 0.2-0.6 times the platform's mass; MoPICK: 0.2-0.6 kg). ``gap``: least free space [m] between obstacle footprints (and to the floor's
    edge). ``attempts``: rooms drawn per requested room before giving up.
    """

    robot: str
    count: int = 1
    seed: int = 0
    template: str | None = None
    floor: tuple[float, float] | None = None
    obstacles: tuple[int, int] | None = None
    waypoints: int = 3
    pick_mass: tuple[float, float] | None = None
    gap: float = 0.7
    attempts: int = 40

    def __post_init__(self) -> None:
        src = "room request"
        if not isinstance(self.count, int) or self.count < 1:
            raise InputError(src, "count", f"must be a whole number >= 1, got {self.count!r}")
        lo, hi = self.obstacles if self.obstacles is not None else (2, 2)
        if not (isinstance(lo, int) and isinstance(hi, int)) or lo < 2 or hi < lo:
            raise InputError(src, "obstacles", f"must be a range LO-HI of whole numbers with 2 <= LO <= HI "
                             f"(the two station tables count), got {lo}-{hi}")
        if not isinstance(self.waypoints, int) or self.waypoints < 2:
            raise InputError(src, "waypoints", f"must be >= 2 (a pick and a place), got {self.waypoints!r}")
        m0, m1 = self.pick_mass if self.pick_mass is not None else (0.0, 0.0)
        if not (0.0 <= m0 <= m1) or m1 != m1:
            raise InputError(src, "pick_mass", f"must be a range LO-HI with 0 <= LO <= HI [kg], got {m0}-{m1}")
        if self.floor is not None and not all(v > 0 and v == v and v < 1e4 for v in self.floor):
            raise InputError(src, "floor", f"must be two lengths > 0 [m], got {self.floor}")
        if not 0.0 <= self.gap < 1e3:
            raise InputError(src, "gap", f"must be >= 0 [m], got {self.gap}")
        if not isinstance(self.attempts, int) or self.attempts < 1:
            raise InputError(src, "attempts", f"must be >= 1, got {self.attempts!r}")
