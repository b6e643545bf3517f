"""State and motion validity for planning: collision-free (FCL), cable lengths within
limits, and capacity margin >= ``margin_min`` for the segment's required wrench set.

Motion validation: an edge between two configurations is checked at interpolated
configurations spaced so that no point of the robot (base bodies, platform, any point of any
cable: all are convex combinations of exit and anchor points) moves more than
``2 * clearance`` between consecutive samples. The obstacles are inflated by the clearance
in every check, so the robot at any intermediate configuration lies within the inflated
obstacles' complement whenever both neighbouring samples pass: a cable cannot jump over an
obstacle corner between samples. With zero clearance the spacing falls back to
``MIN_STEP``. The margin and cable lengths are checked at the same samples.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from planner.collision.broad_phase import may_collide_at
from planner.collision.world import END_TRIM, CollisionWorld
from planner.model.config import Configuration
from planner.scenario.model import Scenario
from planner.statics.frames import platform_frame
from planner.statics.geometry import cable_geometry, cable_geometry_of
from planner.wrench.capacity_margin import required_wrench_set
from planner.wrench.fast_margin import _zono_single, evaluator

#: largest point displacement between samples along an edge when the clearance is zero [m]
MIN_STEP = 0.01

#: codes of :func:`classify_config` (MARGIN_IN_PYTHON: lengths pass, the margin is left to
#: Python, the broad phase found nothing; -MARGIN_IN_PYTHON: likewise but FCL must decide)
VALID, CABLE_LENGTH, MARGIN, MARGIN_IN_PYTHON, D_MIN, ASK_FCL, CONTACT, OUT_OF_BOUNDS, UNCHECKED = range(9)
DEFINITE_FAILURES = (CABLE_LENGTH, MARGIN, D_MIN, CONTACT, OUT_OF_BOUNDS)


@njit(cache=True)
def classify_config(pose, bases, model_code, cable_base, exit_local, anchor_local, lmin, lmax,
                    zono, wrench_rows, cab, rowtab, row_cnt, subsets, rws, facets_only, margin_min,
                    base_reach, base_height, base_exact, platform_reach, platform_exact, cable_r,
                    exit_trim, anchor_trim, crossable, obstacles, shapes, d_min) -> int:
    """Code of one configuration (platform ``pose`` (n_pose,), ``bases`` (p, 3)): cable
    lengths, then the capacity margin when ``zono`` (the evaluator's zonotope path with a
    constant required wrench set ``rws`` (q, n)), then the compiled collision broad phase.
    The arguments after ``bases`` are :attr:`ValidityChecker.kernel_args`."""
    a, b, L, u = cable_geometry_of(model_code, cable_base, exit_local, anchor_local, pose, bases)
    for i in range(L.shape[0]):
        if L[i] < lmin[i] or L[i] > lmax[i]:
            return CABLE_LENGTH
    if zono:
        e = np.empty(wrench_rows.shape[0])
        mu, _, _ = _zono_single(model_code, wrench_rows, cab, cable_base, rowtab, row_cnt, subsets, pose,
                                bases, rws, facets_only, e)
        if mu < margin_min:
            return MARGIN
    pos, _ = platform_frame(model_code, pose)
    st, _, _ = may_collide_at(a, b, L, u, pos, bases, cable_base, base_reach, base_height, base_exact,
                              platform_reach, platform_exact, cable_r, exit_trim, anchor_trim, crossable,
                              obstacles, shapes, d_min)
    if st == 1:
        return D_MIN
    if st == 3 or st == 4:
        return CONTACT
    if not zono:
        return MARGIN_IN_PYTHON if st == 0 else -MARGIN_IN_PYTHON
    return VALID if st == 0 else ASK_FCL


def warm_config_parts(pose: np.ndarray, bases: np.ndarray, args: tuple) -> None:
    """Compile (or load) the geometry and collision kernels :func:`classify_config` calls,
    with the argument types it passes them (``pose`` (n_pose,), ``bases`` (p, 3) writeable
    float64; ``args`` :attr:`ValidityChecker.kernel_args`), without the margin kernel: the
    warm-up runs this while a second process compiles that one (:mod:`planner.kernels`)."""
    (model_code, cable_base, exit_local, anchor_local, _lmin, _lmax, _zono, _wrench_rows, _cab, _rowtab,
     _row_cnt, _subsets, _rws, _facets_only, _margin_min, *collision) = args
    a, b, L, u = cable_geometry_of(model_code, cable_base, exit_local, anchor_local, pose, bases)
    pos, _ = platform_frame(model_code, pose)
    may_collide_at(a, b, L, u, pos, bases, cable_base, *collision)


@njit(cache=True)
def classify_configs(poses, bases, model_code, cable_base, exit_local, anchor_local, lmin, lmax,
                     zono, wrench_rows, cab, rowtab, row_cnt, subsets, rws, facets_only, margin_min,
                     base_reach, base_height, base_exact, platform_reach, platform_exact, cable_r,
                     exit_trim, anchor_trim, crossable, obstacles, shapes, d_min, codes) -> None:
    """:func:`classify_config` of poses (k, n_pose), bases (k, p, 3) in order into ``codes``
    (k,), stopping at the first definite failure (later entries: UNCHECKED)."""
    for q in range(poses.shape[0]):
        c = classify_config(poses[q], bases[q], model_code, cable_base, exit_local, anchor_local, lmin, lmax,
                            zono, wrench_rows, cab, rowtab, row_cnt, subsets, rws, facets_only, margin_min,
                            base_reach, base_height, base_exact, platform_reach, platform_exact, cable_r,
                            exit_trim, anchor_trim, crossable, obstacles, shapes, d_min)
        codes[q] = c
        if c == CABLE_LENGTH or c == MARGIN or c == D_MIN or c == CONTACT:
            for r in range(q + 1, poses.shape[0]):
                codes[r] = UNCHECKED
            return


@dataclass(frozen=True)
class Verdict:
    """Why a configuration is valid or not: ``reason`` is ``ok``, ``collision``,
    ``cable_length`` or ``margin``; ``detail`` names the pair, cable or binding constraint."""

    valid: bool
    reason: str
    detail: str
    margin: float


class ValidityChecker:
    """Validity of configurations of ``scenario.robot`` carrying ``payload`` [kg].

    ``checker(config)`` answers fast; ``checker.explain(config)`` says why;
    ``checker.motion(c0, c1)`` validates the straight edge between two configurations.
    Counts every full check in ``self.checks``.
    """

    def __init__(self, scenario: Scenario, payload: float = 0.0, margin_min: float | None = None,
                 world: CollisionWorld | None = None):
        self.scenario = scenario
        self.robot = robot = scenario.robot
        self.payload = float(payload)
        self.margin_min = scenario.planning.margin_min if margin_min is None else float(margin_min)
        self.world = world or CollisionWorld(robot, scenario.obstacles, scenario.planning.clearance,
                                             scenario.planning.d_min)
        self.margin_eval = evaluator(robot)
        self.rws_box = np.asarray(scenario.planning.rws_box, dtype=float)
        self._constant_rws = not np.any(robot.platform.com)
        self._rws = required_wrench_set(robot, scenario.start, self.payload, self.rws_box)
        self._lmin = np.array([c.length[0] for c in robot.cables])
        self._lmax = np.array([c.length[1] for c in robot.cables])
        step = 2.0 * scenario.planning.clearance
        self.step = step if step > 0 else MIN_STEP
        ra = robot.arrays
        self._exit_reach = np.array([np.linalg.norm(ra.exit_local[i, :2]) for i in range(robot.m)])
        self._anchor_reach = float(np.max(np.linalg.norm(ra.anchor_local, axis=1), initial=0.0))
        self.checks = 0
        self.kernel_args = self._kernel_args()

    def _kernel_args(self) -> tuple:
        """The arguments of :func:`classify_config` after ``pose, bases``."""
        ev, w, ra = self.margin_eval, self.world, self.robot.arrays
        self.zono = zono = bool(ev.zonotope and self._constant_rws)
        if zono:
            _, wrench_rows, cab, _, rowtab, row_cnt, subsets = ev._zargs
        else:  # typed placeholders: the margin is computed in Python
            wrench_rows, cab = np.zeros(1, dtype=np.int64), np.zeros((1, 1))
            rowtab, row_cnt, subsets = np.zeros((1, 1, 4)), np.zeros(1, dtype=np.int64), np.zeros((1, 1), dtype=np.int64)
        return (int(ra.model_code), np.ascontiguousarray(ra.cable_base, dtype=np.int64),
                np.ascontiguousarray(ra.exit_local, dtype=float), np.ascontiguousarray(ra.anchor_local, dtype=float),
                self._lmin, self._lmax, zono, wrench_rows, cab, rowtab, row_cnt, subsets,
                np.ascontiguousarray(self._rws, dtype=float), bool(ev.facets_only), float(self.margin_min),
                w._base_reach, w._base_height, w._base_exact, float(w._platform_reach), bool(w._platform_exact),
                w._cable_r, END_TRIM, float(w._anchor_trim), w._crossable_matrix, w._obstacle_boxes,
                w._obstacle_shapes, float(w.d_min))

    def resolve(self, code: int, config: Configuration) -> bool:
        """Finish a :func:`classify_config` answer: the margin (when left to Python) and
        FCL's narrow phase (when the broad phase could not decide)."""
        if code == VALID:
            return True
        if code in DEFINITE_FAILURES:
            return False
        if abs(code) == MARGIN_IN_PYTHON and self.margin(config) < self.margin_min:
            return False
        if code == MARGIN_IN_PYTHON:
            return True
        return not self.world.contacts(config, first_only=True)

    def rws(self, config: Configuration) -> np.ndarray:
        """Required wrench set vertices (q, n) at ``config``."""
        if self._constant_rws:
            return self._rws
        return required_wrench_set(self.robot, config, self.payload, self.rws_box)

    def margin(self, config: Configuration) -> float:
        return float(self.margin_eval(config.platform, config.bases, self.rws(config)))

    def with_payload(self, payload: float) -> "ValidityChecker":
        """The same checks (scenario, margin_min, collision world) for another payload [kg],
        e.g. the one carried out of a way-point where the load changes."""
        return ValidityChecker(self.scenario, payload, self.margin_min, world=self.world)

    def __call__(self, config: Configuration) -> bool:
        self.checks += 1
        # writeable copies: a Configuration's read-only arrays would compile a second
        # specialisation of the kernel (numba types read-only arrays apart)
        pose = np.array(config.platform, dtype=np.float64)
        bases = np.array(config.bases, dtype=np.float64)
        return self.resolve(classify_config(pose, bases, *self.kernel_args), config)

    def explain(self, config: Configuration) -> Verdict:
        _, _, L, _ = cable_geometry(self.robot.arrays, np.ascontiguousarray(config.platform),
                                    np.ascontiguousarray(config.bases))
        mu = self.margin(config)
        for i, c in enumerate(self.robot.cables):
            if not (c.length[0] <= L[i] <= c.length[1]):
                return Verdict(False, "cable_length", f"cable {c.name} length {L[i]:.3f} m outside "
                               f"[{c.length[0]:g}, {c.length[1]:g}]", mu)
        if mu < self.margin_min:
            from planner.wrench.capacity_margin import capacity_margin

            binding = ", ".join(capacity_margin(self.robot, config, self.rws(config)).binding)
            return Verdict(False, "margin", f"capacity margin {mu:.4g} < {self.margin_min:g} (binding {binding})", mu)
        contact = self.world.check(config)
        if contact is not None:
            return Verdict(False, "collision", str(contact), mu)
        return Verdict(True, "ok", "", mu)

    def samples(self, c0: Configuration, c1: Configuration) -> int:
        """Number of intervals for the edge c0 -> c1 (see the module docstring)."""
        d_base = np.linalg.norm(c1.bases[:, :2] - c0.bases[:, :2], axis=1)
        d_yaw = np.abs(_wrap(c1.bases[:, 2] - c0.bases[:, 2]))
        reach = np.zeros(self.robot.p)
        for i, j in enumerate(self.robot.arrays.cable_base):
            reach[j] = max(reach[j], self._exit_reach[i])
        for j, b in enumerate(self.robot.bases):
            body = b.radius if b.radius is not None else float(np.max(np.linalg.norm(b.footprint, axis=1)))
            reach[j] = max(reach[j], body)
        base_move = float(np.max(d_base + d_yaw * reach, initial=0.0))
        dp = np.asarray(c1.platform) - np.asarray(c0.platform)
        coords = self.robot.platform.model.pose_coords
        lin = [k for k, n in enumerate(coords) if n in ("x", "y", "z")]
        ang = [k for k, n in enumerate(coords) if n not in ("x", "y", "z")]
        reach_p = max(self._anchor_reach, self.robot.platform.radius or 0.0,
                      0.5 * float(np.linalg.norm(self.robot.platform.size)) if self.robot.platform.size is not None else 0.0)
        plat_move = float(np.linalg.norm(dp[lin]) + (np.sum(np.abs(dp[ang])) * reach_p if ang else 0.0))
        return max(1, int(np.ceil(max(base_move, plat_move) / self.step)))

    def motion(self, c0: Configuration, c1: Configuration) -> bool:
        """Whether the straight edge c0 -> c1 (yaw interpolated the short way) is valid."""
        k = self.samples(c0, c1)
        s = np.linspace(0.0, 1.0, k + 1)[1:]
        poses, bases = interpolate(c0, c1, s)
        codes = np.empty(len(s), dtype=np.int64)
        classify_configs(poses, bases, *self.kernel_args, codes)
        for q in range(len(s)):
            code = int(codes[q])
            self.checks += 1
            if code in DEFINITE_FAILURES:
                return False
            if code != VALID and not self.resolve(code, Configuration(poses[q], bases[q])):
                return False
        return True


def _wrap(a):
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


def interpolate(c0: Configuration, c1: Configuration, s: np.ndarray):
    """Poses (k, n_pose) and bases (k, p, 3) at fractions ``s`` (k,) of the edge c0 -> c1;
    angles go the short way."""
    s = np.asarray(s, dtype=float)[:, None]
    dp = np.asarray(c1.platform) - np.asarray(c0.platform)
    poses = np.ascontiguousarray(c0.platform + s * dp)
    db = np.asarray(c1.bases) - np.asarray(c0.bases)
    db[:, 2] = _wrap(db[:, 2])
    bases = np.ascontiguousarray(c0.bases[None] + s[:, :, None] * db[None])
    return poses, bases
