"""Checks of configurations against the real geometry and limits, below every package that
uses them (the timing's smoothing, the verifier):

* :mod:`.configs` - :class:`ConfigChecks`: cable lengths, capacity margin and collisions of
  many configurations at once, with the project's own kernels.
"""

from planner.checks.configs import ConfigChecks

__all__ = ["ConfigChecks"]
