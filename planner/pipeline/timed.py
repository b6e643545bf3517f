"""Time and sample a planned path, nothing verified or written.

:func:`time_and_sample` times the path (:func:`planner.timing.parametrize.time_path`) and
samples it at the export rate (tensions from the TDA, margins: :mod:`planner.timing.samples`)
into a :class:`TimedTrajectory`, with the metadata an export records.
"""

from __future__ import annotations

import platform as _platform
import time
from dataclasses import dataclass
from pathlib import Path as FsPath

from planner.planning.path import Path
from planner.scenario.model import Scenario
from planner.timing.geometric import GeometricPath
from planner.timing.limits import JointLimits, default_limits
from planner.timing.parametrize import time_path
from planner.timing.rates import DEFAULT_RATE, check_rate, check_samples
from planner.timing.report import TimingReport
from planner.timing.samples import sample_trajectory
from planner.timing.trajectory import Trajectory


def versions() -> dict:
    from importlib.metadata import PackageNotFoundError, version

    out = {"python": _platform.python_version()}
    for pkg in ("mcdpr-planner", "numpy", "scipy", "toppra", "ruckig", "numba"):
        try:
            out[pkg] = version(pkg)
        except PackageNotFoundError:
            out[pkg] = None
    return out


def _scenario_file(source: str) -> str:
    """The scenario file as ``mcdpr verify`` finds it again (a shipped file by its
    ``environments/...`` name, valid on every machine)."""
    from planner.shipped import display_path

    return display_path(source) if FsPath(source).is_file() else str(source)


def metadata(scenario: Scenario, path: Path, method: str, rate: float, duration, dynamic: bool,
             limits: JointLimits, rep: TimingReport, geo: GeometricPath, traj: Trajectory,
             drive: str = "smooth") -> dict:
    return {
        "robot": {"name": scenario.robot.name, "source": scenario.robot.source},
        "scenario": {"name": scenario.name, "source": scenario.source, "file": _scenario_file(scenario.source),
                     "margin_min": float(scenario.planning.margin_min)},
        "planner": {"name": path.planner, "seed": path.seed, "status": path.status, "objective": path.objective,
                    "states": len(path.states)},
        "seed": path.seed,
        "parametrization": {"method": method, "rate": rate, "requested_duration": duration, "dynamic": dynamic,
                            "dynamic_margin": traj.info.get("dynamic_margin"), "pieces": len(geo.pieces),
                            "drive": drive,
                            "stops_at_planned_states": list(map(int, geo.splits)),
                            "aligned_heading_bases": [scenario.robot.bases[j].name for j in geo.aligned]},
        "limits": limits.to_dict(),
        "duration": traj.duration,
        "timing": rep.to_dict(),
        "versions": versions(),
        "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
    }


@dataclass(frozen=True, eq=False)
class TimedTrajectory:
    """A planned path timed and sampled: the ``scenario`` and ``path`` it came from, the
    ``method``, the ``trajectory`` with its ``timing`` report and ``geo`` path, ``samples``
    at ``rate`` [Hz] (tensions, margins), the export ``metadata`` (without a verification
    block) and ``sample_time`` [s] (sampling, TDA included)."""

    scenario: Scenario
    path: Path
    method: str
    rate: float
    trajectory: Trajectory
    timing: TimingReport
    geo: GeometricPath
    samples: object
    metadata: dict
    sample_time: float

    @property
    def duration(self) -> float:
        """Total duration [s] of the trajectory."""
        return float(self.trajectory.duration)


def time_and_sample(scenario: Scenario, path: Path, method: str, rate: float = DEFAULT_RATE,
                    duration: float | None = None, dynamic: bool = False, *,
                    limits: JointLimits | None = None, drive: str = "smooth") -> TimedTrajectory:
    """Time ``path`` with ``method`` (cubic | toppra | ruckig) and sample it every ``1 / rate``
    seconds; ``duration`` [s] a total (cubic) or slower-than-optimal (toppra, ruckig) time;
    ``dynamic`` the wrench constraint (toppra); ``limits`` the joint limits (the robot
    file's by default); ``drive`` how diff-drive bases are driven
    (:data:`planner.timing.geometric.DRIVES`)."""
    check_rate(rate)
    limits = default_limits(scenario.robot) if limits is None else limits
    traj, rep, geo = time_path(scenario, path, method, duration, dynamic, limits, drive=drive)
    check_samples(traj.duration, rate)
    t0 = time.perf_counter()
    samples = sample_trajectory(scenario, traj, rate)
    meta = metadata(scenario, path, method, rate, duration, dynamic, limits, rep, geo, traj, drive)
    return TimedTrajectory(scenario, path, method, float(rate), traj, rep, geo, samples, meta,
                           time.perf_counter() - t0)
