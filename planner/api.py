"""The package's public functions (``import planner``; documented in ``docs/api.md``): load a
robot or a scenario, plan, time, verify and export, and the mechanics' two everyday numbers
(the tension distribution and the capacity margin). The CLI, the jobs and the benchmarks
are shells over the same layers.

Units: SI throughout (m, rad, s, kg, N); poses in the world frame, z up.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path as FsPath

import numpy as np

from planner.errors import InputError
from planner.model.config import Configuration
from planner.model.robot import Robot


class ExportRefused(RuntimeError):
    """:func:`export` found violations and wrote nothing (``report`` says which)."""

    def __init__(self, report):
        self.report = report
        lines = report.verification.lines(5)
        super().__init__(f"the trajectory fails verification ({len(report.verification.violations)} violations), "
                         "nothing written: " + "; ".join(lines) + " (force=True writes it marked unverified)")


def load_robot(name_or_path: str | FsPath) -> Robot:
    """A robot file (TOML) by path, or a shipped robot by name (``mopick``, ``fastkit``, ...)."""
    from planner.model.loader import load_robot as load

    return load(name_or_path)


def load_scenario(name_or_path: str | FsPath):
    """A scenario file (TOML) by path, or a shipped scenario by name (``mopick_test``, ...):
    a :class:`planner.scenario.model.Scenario`."""
    from planner.scenario import load_scenario as load

    return load(name_or_path)


def planners() -> tuple[str, ...]:
    """The names :func:`plan` takes: OMPL's planners, ``iterative``, ``transcription``,
    ``hybrid`` and any registered ones (:func:`planner.planning.registry.register_planner`)."""
    from planner.planning.registry import planner_names

    return planner_names()


def plan(scenario, planner: str = "RRTConnect", *, seed: int | None = None, time_limit: float | None = None,
         objective: str = "length", options: Mapping | None = None):
    """Plan ``scenario`` with the planner called ``planner``: a
    :class:`planner.planning.result.PlanResult` (``status``, ``reason``, ``path``, ...).

    ``time_limit`` [s]: per segment for OMPL planners, the whole run for the others (None:
    the scenario's ``planning.time``); ``seed`` (None: a fresh one, recorded in the path);
    ``objective`` (OMPL's: ``length``, ``margin`` or ``combined``); ``options`` the
    planner's own (e.g. ``{"k4": 60}`` for the transcription), checked before planning:
    an unknown or bad option is an :class:`~planner.errors.InputError` naming it."""
    from planner.planning.multi_segment import solve_scenario
    from planner.planning.registry import get_planner

    if time_limit is not None and not (isinstance(time_limit, (int, float)) and np.isfinite(time_limit)
                                       and time_limit > 0):
        raise InputError("time_limit", "", f"must be a finite number > 0 s, got {time_limit!r}")
    entry = get_planner(planner)
    scenario, resolved = entry.options_for(scenario, options or {})
    return solve_scenario(scenario, planner, time_limit, seed, objective, resolved)


def _path_of(path_or_result):
    from planner.planning.path import Path
    from planner.planning.result import PlanResult

    if isinstance(path_or_result, PlanResult):
        path_or_result = path_or_result.path
    if not isinstance(path_or_result, Path):
        raise InputError("path", "", f"expected a planned Path or PlanResult, got {type(path_or_result).__name__}")
    if not path_or_result.ok or len(path_or_result.states) < 2:
        raise InputError("path", "", f"a {path_or_result.status} path of {len(path_or_result.states)} states cannot "
                         f"be timed ({path_or_result.reason or 'plan again'})")
    return path_or_result


def time_path(path, scenario, method: str = "toppra", *, rate: float = 100.0, duration: float | None = None,
              dynamic: bool = False, limits=None):
    """Time a planned ``path`` (a Path or a PlanResult) of ``scenario`` with ``method``
    (``cubic``, ``toppra`` or ``ruckig``) under the robot file's joint limits (or
    ``limits``, a :class:`planner.timing.limits.JointLimits`), sampled at ``rate`` [Hz]:
    a :class:`planner.pipeline.timed.TimedTrajectory` (``duration`` [s], ``trajectory``,
    ``samples`` with tensions and margins). ``duration`` [s] asks for a longer total time;
    ``dynamic`` adds the wrench constraint (toppra)."""
    from planner.pipeline import time_and_sample

    return time_and_sample(scenario, _path_of(path), method, rate, duration, dynamic, limits=limits)


def verify(trajectory, scenario=None):
    """The independent check ``mcdpr verify`` makes, of a timed trajectory
    (:func:`time_path`) or an exported file (``trajectory.json`` or ``.csv``): a
    :class:`planner.verification.VerifyReport` (``ok``, ``violations``, ``lines()``). ``scenario``
    defaults to the trajectory's own; a file needs one."""
    from planner.pipeline import TimedTrajectory
    from planner.verification import verify_file, verify_samples

    if isinstance(trajectory, TimedTrajectory):
        sc = trajectory.scenario if scenario is None else scenario
        return verify_samples(sc, trajectory.samples, trajectory.metadata)
    if isinstance(trajectory, (str, FsPath)):
        if scenario is None:
            raise InputError(str(trajectory), "", "verifying a file needs its scenario (verify(file, scenario))")
        return verify_file(trajectory, scenario)
    raise InputError("trajectory", "", f"expected a TimedTrajectory or a file path, got {type(trajectory).__name__}")


def export(trajectory, out_dir: str | FsPath, *, effort: str = "none", force: bool = False, figures: bool = False):
    """Verify a timed trajectory (:func:`time_path`) and write ``trajectory.csv``,
    ``trajectory.json``, ``trajectory.yaml`` and the rosbag2 ``trajectory_bag/`` into
    ``out_dir`` (each atomically; other files there are left alone); ``effort`` the
    JointTrajectory effort field (``none`` or ``tensions``); ``figures`` also
    ``trajectory.png``. Returns the :class:`planner.pipeline.ExportReport` (``files``);
    raises :class:`ExportRefused`, writing nothing, when the verification fails (unless
    ``force``: then written, marked unverified)."""
    from planner.pipeline import TimedTrajectory, verify_timed, write_verified

    if not isinstance(trajectory, TimedTrajectory):
        raise InputError("trajectory", "", f"expected a TimedTrajectory (planner.time_path), got "
                         f"{type(trajectory).__name__}")
    report = write_verified(trajectory.scenario, verify_timed(trajectory), out_dir, force=force, figures=figures,
                            effort=effort)
    if not report.ok and not force:
        raise ExportRefused(report)
    return report


def tda(robot: Robot, config: Configuration, payload: float = 0.0, *, base_conditions: bool = True,
        external: np.ndarray | None = None):
    """The tension distribution at ``config`` (thesis ch. 3) for the static weight of
    platform plus ``payload`` [kg] and an optional ``external`` wrench (6,) [N, N m]: a
    :class:`planner.tensions.TensionDistribution` (``feasible``, ``tensions`` [N], ...).
    ``base_conditions=False``: cable limits only (the classical CDPR)."""
    from planner.tensions import tension_distribution

    return tension_distribution(robot, _config(robot, config), payload, external=external,
                                base_conditions=base_conditions)


def _config(robot: Robot, config) -> Configuration:
    if isinstance(config, Configuration):
        return config
    if isinstance(config, (tuple, list)) and len(config) == 2:
        return Configuration.of(robot, config[0], config[1])
    raise InputError("config", "", "expected a Configuration or (platform pose, bases)")


def margin(robot: Robot, config_or_batch, payload=0.0, *, half_widths: np.ndarray | None = None,
           with_bases: bool = True):
    """The capacity margin [N] (thesis ch. 4; tipping and sliding included unless
    ``with_bases=False``) of the required wrench set (the static weight of platform plus
    ``payload`` [kg], with a box of ``half_widths`` (6,) around it).

    ``config_or_batch``: a :class:`Configuration` (returns a float), a sequence of them, or
    a pair of arrays ``(poses (K, n_pose), bases (K, p, 3) or (p, 3))`` (returns (K,),
    computed in one compiled batch)."""
    from planner.wrench.capacity_margin import required_wrench_sets
    from planner.wrench.fast_margin import evaluator

    single = isinstance(config_or_batch, Configuration)
    if single:
        P, B = config_or_batch.platform[None], config_or_batch.bases[None]
    elif isinstance(config_or_batch, Sequence) and config_or_batch and all(
            isinstance(c, Configuration) for c in config_or_batch):
        P = np.array([c.platform for c in config_or_batch])
        B = np.array([c.bases for c in config_or_batch])
    elif isinstance(config_or_batch, (tuple, list)) and len(config_or_batch) == 2:
        P = np.asarray(config_or_batch[0], dtype=float)
        B = np.asarray(config_or_batch[1], dtype=float)
        n, p = len(robot.platform.model.pose_coords), robot.p
        if P.ndim != 2 or P.shape[1] != n:
            raise InputError("poses", "", f"expected shape (K, {n}), got {P.shape}")
        if B.shape == (p, 3):
            B = np.broadcast_to(B, (len(P), p, 3))
        if B.shape != (len(P), p, 3):
            raise InputError("bases", "", f"expected shape ({len(P)}, {p}, 3) or ({p}, 3), got {B.shape}")
    else:
        raise InputError("config_or_batch", "", "expected a Configuration, a list of them or (poses, bases) arrays")
    P, B = np.ascontiguousarray(P, dtype=float), np.ascontiguousarray(B, dtype=float)
    mu = evaluator(robot, with_bases).batch(P, B, required_wrench_sets(robot, P, B, payload, half_widths))
    return float(mu[0]) if single else mu
