"""Tension distribution (thesis 3.2-3.3): the feasible cable tension domain in lambda-space
and its centroid, for any degree of redundancy r = m - n.

* r = 1: the exact interval (:mod:`planner.tda.interval`), centroid = midpoint;
* r = 2: the exact polygon by half-plane clipping (:mod:`planner.tda.polygon`), area centroid;
* r >= 3: the exact polytope by vertex enumeration (:mod:`planner.tda.polytope`), volume
  centroid.
"""

from planner.tda.result import TensionDistribution
from planner.tda.distribute import distribute_tensions, tension_distribution

__all__ = ["TensionDistribution", "distribute_tensions", "tension_distribution"]
