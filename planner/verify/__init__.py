"""Independent verification of exported trajectories (see :mod:`planner.verify.checker`)."""

from planner.verify.checker import VerifyOptions, VerifyReport, verify_file, verify_samples, verify_trajectory
from planner.verify.violations import Violation

__all__ = ["VerifyOptions", "VerifyReport", "Violation", "verify_file", "verify_samples", "verify_trajectory"]
