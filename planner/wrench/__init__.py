"""Wrench analysis (thesis chapter 4): tension spaces of the bases, the available wrench set
by vertices (Qhull) and by facets (generalised hyperplane shifting), and the capacity margin.
"""

from planner.wrench.capacity_margin import CapacityMargin, capacity_margin, required_wrench_set
from planner.wrench.fast_margin import MarginEvaluator, capacity_margin_fast, capacity_margins, evaluator

__all__ = ["CapacityMargin", "capacity_margin", "required_wrench_set", "MarginEvaluator",
           "capacity_margin_fast", "capacity_margins", "evaluator"]
