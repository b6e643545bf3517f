"""Time parametrization of planned paths and their export to controllers.

Modules, one job each:

* :mod:`.limits` - joint limits (robot file velocities, documented acceleration/jerk defaults);
* :mod:`.joint_space` - configurations to actuators (cable lengths and derivatives, bases,
  wheels, winches);
* :mod:`.dynamics` - the wrench the cables supply to a moving platform;
* :mod:`.geometric` - the smooth, validated rest-to-rest pieces a method follows;
  :mod:`.headings` - blended base curves and diff-drive headings along them;
  :mod:`.base_shortcut` - partial shortcuts of single bases (fewer reversals);
* :mod:`.trajectory` - timed pieces and their evaluation; :mod:`.scaling` - uniform slow-down;
* :mod:`.cubic`, :mod:`.toppra_param`, :mod:`.ruckig_param` - the three parametrizations;
* :mod:`.report` - duration and the largest velocity/acceleration/jerk against the limits;
* :mod:`.samples` - samples at a rate with TDA tensions and margins; :mod:`.rates` - the
  export rates and durations accepted;
* :mod:`.parametrize` - :func:`time_path` (any of the three methods in one call).

Sampling, verification and export are composed above this package, in :mod:`planner.pipeline`.
"""

from planner.timing.limits import JointLimits, default_limits
from planner.timing.parametrize import METHODS, time_path

__all__ = ["JointLimits", "default_limits", "METHODS", "time_path"]
