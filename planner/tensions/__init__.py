"""Tension distribution (thesis 3.2-3.3): the feasible cable tension domain in lambda-space
and its centroid, for any degree of redundancy r = m - n.

* r = 1: the exact interval (:mod:`planner.tensions.interval`), centroid = midpoint;
* r = 2: the exact polygon by half-plane clipping (:mod:`planner.tensions.polygon`), area centroid;
* r >= 3: the exact polytope by vertex enumeration (:mod:`planner.tensions.polytope`), volume
  centroid.

From a configuration with r <= 2 the whole TDA is one compiled call
(:mod:`planner.tensions.fused`, :class:`planner.tensions.evaluator.TdaEvaluator`, also batched), which
:func:`tension_distribution` uses; :func:`distribute_tensions` takes prebuilt matrices.
"""

from planner.tensions.result import TensionDistribution
from planner.tensions.distribute import distribute_tensions, tension_distribution
from planner.tensions.evaluator import TdaEvaluator, tda_evaluator

__all__ = ["TensionDistribution", "TdaEvaluator", "distribute_tensions", "tda_evaluator", "tension_distribution"]
