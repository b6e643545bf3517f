"""Variants of shipped robots for studies (another platform mass, other cable defaults)."""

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
