"""Scenarios: a robot in a floor plan with obstacles, a start, way-points and planning
defaults."""

from planner.scenario.loader import load_scenario, scenario_from_dict
from planner.scenario.model import Box, Cylinder, PlanningSettings, Scenario, Waypoint

__all__ = ["load_scenario", "scenario_from_dict", "Box", "Cylinder", "PlanningSettings", "Scenario", "Waypoint"]
