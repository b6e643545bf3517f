"""Statics of an MCDPR (thesis chapter 3): cable geometry, wrench matrix, base tipping and
sliding as linear inequalities in the tensions, ZMP, and required wrenches.

The kernels are compiled with numba and take :class:`planner.model.robot.RobotArrays`; the
functions in :mod:`planner.statics.api` wrap them for a :class:`Robot` and a
:class:`Configuration`.
"""
