"""Collision: floor-plan geometry with shapely and 3-D checks with python-fcl."""

from planner.collision.world import CollisionWorld, Contact

__all__ = ["CollisionWorld", "Contact"]
