"""Kinematics and twists of MCDPRs (thesis chapter 5): the first-order model
``A t = B q_dot`` with each base a virtual RPP chain whose joints follow its mobility, the
available twist set (exact, and the thesis' C(m, n) subsystem polytopes), the twist margin
nu, and wrench and twist capability along the axes.

Twists are ``[linear velocity, angular velocity]`` in the platform model's components
(``point2`` [vx, vz], ``planar3`` [vx, vz, wy], ``point3`` [vx, vy, vz], ``spatial6``
[vx, vy, vz, wx, wy, wz]), world frame, matching the rows of the wrench matrix.
"""

from planner.kinematics.capability import (AxisCapability, axis_capability, ray_extent,
                                           twist_capability, wrench_capability)
from planner.kinematics.first_order import FirstOrderModel, first_order_model
from planner.kinematics.twist_margin import TwistMargin, margin_of, required_twist_set, twist_margin
from planner.kinematics.twist_set import (ThesisTwistSets, TwistSet, available_twist_set,
                                          subsystem_twist_sets, twist_feasible_lp)

__all__ = [
    "AxisCapability", "FirstOrderModel", "ThesisTwistSets", "TwistMargin", "TwistSet",
    "available_twist_set", "axis_capability", "first_order_model", "margin_of", "ray_extent",
    "required_twist_set", "subsystem_twist_sets", "twist_capability", "twist_feasible_lp",
    "twist_margin", "wrench_capability",
]
