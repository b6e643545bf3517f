"""Independent verification of exported trajectories (see :mod:`planner.verification.checker`)."""

from planner.verification.checker import VerifyOptions, VerifyReport, verify_file, verify_samples, verify_trajectory
from planner.verification.violations import Violation

__all__ = ["VerifyOptions", "VerifyReport", "Violation", "verify_file", "verify_samples", "verify_trajectory"]
