"""Variants of robots for studies (another platform mass, other cable defaults, other base
mobility)."""

from __future__ import annotations

from planner.model.loader import read_toml, resolve_robot_path, robot_from_dict
from planner.model.robot import Robot


def robot_variant(name: str, platform_mass: float | None = None, **cable_defaults) -> Robot:
    """A shipped robot with another platform mass and/or [defaults.cable] entries (the
    per-cable entries of those keys are dropped so the defaults apply to every cable)."""
    path = resolve_robot_path(name)
    raw = read_toml(path)
    if platform_mass is not None:
        raw["platform"]["mass"] = platform_mass
    for c in raw.get("cables", []):
        for k in cable_defaults:
            c.pop(k, None)
    raw.setdefault("defaults", {}).setdefault("cable", {}).update(cable_defaults)
    changes = ", ".join([f"platform {platform_mass} kg"] * (platform_mass is not None)
                        + [f"{k} = {v}" for k, v in cable_defaults.items()])
    return robot_from_dict(raw, source=f"{path} (variant: {changes})")


def mobility_variant(robot: Robot, mobility: str = "holonomic", of: str = "diff-drive") -> Robot:
    """``robot`` with every ``of`` base made ``mobility`` (one of
    :data:`planner.model.robot.MOBILITIES`; speeds, yaw rates, wheels and everything else
    kept), under the same name, so that paths and scenarios of the robot apply to it: the
    same robot with, say, holonomic bases for comparing how a planner's output is driven."""
    import dataclasses

    from planner.model.robot import MOBILITIES

    if mobility not in MOBILITIES:
        raise ValueError(f"unknown mobility {mobility!r} (one of {', '.join(MOBILITIES)})")
    bases = tuple(dataclasses.replace(b, mobility=mobility) if b.mobility == of else b for b in robot.bases)
    return dataclasses.replace(robot, bases=bases, source=f"{robot.source} (variant: {of} bases {mobility})")
