"""mcdpr-planner: planning and analysis of Mobile Cable-Driven Parallel Robots.

Conventions everywhere: SI units, angles in radians, world frame z up, gravity along -z.
"""

from planner.model.robot import Robot, Base, Cable, Platform, PLATFORM_MODELS
from planner.model.config import Configuration
from planner.model.loader import load_robot
from planner.errors import InputError, RankDeficientError

__all__ = [
    "Robot", "Base", "Cable", "Platform", "PLATFORM_MODELS", "Configuration",
    "load_robot", "InputError", "RankDeficientError",
]
__version__ = "0.1.0"
