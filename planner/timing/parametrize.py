"""One call that times a planned path with any of the three parametrizations.

:func:`time_path` builds the geometric path (smooth validated pieces for ``cubic`` and
``toppra``, the planned straight edges for ``ruckig``: :mod:`planner.timing.geometric`) and
times it. Sampling, verification and export of the result are composed above this package,
in :mod:`planner.pipeline`.
"""

from __future__ import annotations

from planner.errors import InputError
from planner.planning.path import Path
from planner.scenario.model import Scenario
from planner.timing.geometric import GeometricPath, build_geometric_path, polyline_path
from planner.timing.limits import JointLimits, default_limits
from planner.timing.rates import check_duration
from planner.timing.report import TimingReport
from planner.timing.trajectory import Trajectory

METHODS = ("cubic", "toppra", "ruckig")


def check_method(method: str) -> str:
    if method not in METHODS:
        raise InputError("method", "", f"unknown parametrization {method!r} (one of {', '.join(METHODS)})")
    return method


def time_path(scenario: Scenario, path: Path, method: str, duration: float | None = None, dynamic: bool = False,
              limits: JointLimits | None = None, dynamic_margin: float | None = None,
              source: str = "path", drive: str = "smooth") -> tuple[Trajectory, TimingReport, GeometricPath]:
    """Time ``path`` with ``method`` (cubic | toppra | ruckig). ``duration`` [s]: the total
    time (cubic) or a slower-than-optimal total time (toppra, ruckig); ``dynamic`` adds the
    wrench constraint (toppra only), kept ``dynamic_margin`` inside the available wrench set
    (default a tenth of the scenario's margin_min); ``drive`` how diff-drive bases are driven
    (:data:`planner.timing.geometric.DRIVES`; cubic and toppra: ruckig follows the planned
    straight edges, stopping at every planned state)."""
    check_method(method)
    if dynamic and method != "toppra":
        raise InputError("dynamic", "", f"the dynamic constraint is a toppra option, not {method}")
    if duration is not None:
        check_duration(duration)
    limits = default_limits(scenario.robot) if limits is None else limits
    payloads = scenario.payloads()
    if method == "ruckig":
        from planner.timing.ruckig_param import ruckig_trajectory

        geo = polyline_path(scenario, path, source=source)
        traj, rep = ruckig_trajectory(geo, limits, payloads, duration)
    else:
        geo = build_geometric_path(scenario, path, source=source, drive=drive)
        if method == "cubic":
            from planner.timing.cubic import cubic_trajectory

            traj, rep = cubic_trajectory(geo, limits, payloads, duration)
        else:
            from planner.timing.toppra_param import toppra_trajectory

            margin = 0.1 * scenario.planning.margin_min if dynamic_margin is None else float(dynamic_margin)
            traj, rep = toppra_trajectory(geo, limits, payloads, dynamic, margin, duration)
    if geo.failures:
        rep.notes.append("geometric path: " + "; ".join(geo.failures))
    return traj, rep, geo
