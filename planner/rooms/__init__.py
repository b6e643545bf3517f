"""Generated rooms: seeded random floor plans and seeded perturbations of a scene for a
robot, each way-point certified and each room's difficulty recorded (``mcdpr scenario
generate``, ``scripts/bench_robustness.py``)."""

from planner.rooms.certify import Certificate, NotCertified, certify
from planner.rooms.difficulty import Difficulty, difficulty
from planner.rooms.generate import GeneratedRoom, GenerationError, generate_rooms, perturb_rooms, write_rooms
from planner.rooms.request import RoomRequest

__all__ = ["Certificate", "Difficulty", "GeneratedRoom", "GenerationError", "NotCertified", "RoomRequest", "certify",
           "difficulty", "generate_rooms", "perturb_rooms", "write_rooms"]
