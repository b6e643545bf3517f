"""mcdpr-planner: planning and analysis of Mobile Cable-Driven Parallel Robots.

Conventions everywhere: SI units, angles in radians, world frame z up, gravity along -z.

The public API (``docs/api.md``): :func:`load_robot`, :func:`load_scenario`, :func:`plan`,
:func:`time_path`, :func:`verify`, :func:`export`, :func:`tda`, :func:`margin`,
:func:`planners`, :func:`register_planner` (functions of :mod:`planner.api`, imported on
first use so that ``import planner`` stays light).
"""

from planner.model.robot import Robot, Base, Cable, Platform, PLATFORM_MODELS
from planner.model.config import Configuration
from planner.errors import InputError, RankDeficientError

_API = {"load_robot", "load_scenario", "plan", "time_path", "verify", "export", "tda", "margin", "planners",
        "ExportRefused"}
_REGISTRY = {"register_planner", "PlannerEntry", "PlanRequest"}
_RESULT = {"PlanResult", "Status"}

__all__ = [
    "Robot", "Base", "Cable", "Platform", "PLATFORM_MODELS", "Configuration", "InputError", "RankDeficientError",
    *sorted(_API | _REGISTRY | _RESULT),
]
__version__ = "0.1.0"


def __getattr__(name: str):
    if name in _API:
        from planner import api

        return getattr(api, name)
    if name in _REGISTRY:
        from planner.planning import registry

        return getattr(registry, name)
    if name in _RESULT:
        from planner.planning import result

        return getattr(result, name)
    raise AttributeError(f"module 'planner' has no attribute {name!r}")
