"""Plan -> time -> verify -> export, composed above :mod:`planner.timing`,
:mod:`planner.exporters` and :mod:`planner.verification` (which do not import each other's stages):

* :mod:`.timed` - :func:`time_and_sample`: time and sample, nothing verified;
* :mod:`.verified` - :func:`time_and_verify`: time, sample and verify, nothing written
  (what ``mcdpr bench`` counts);
* :mod:`.exported` - :func:`time_and_export`: the same, then the trajectory files, written
  only when the verification passed (:func:`write_verified`).
"""

from planner.pipeline.exported import ExportReport, time_and_export, write_verified
from planner.pipeline.timed import TimedTrajectory, time_and_sample
from planner.pipeline.verified import VerifiedTiming, time_and_verify, verify_timed

__all__ = ["ExportReport", "TimedTrajectory", "VerifiedTiming", "time_and_export", "time_and_sample",
           "time_and_verify", "verify_timed", "write_verified"]
