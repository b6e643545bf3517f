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

An edge is checked as it is driven (:mod:`planner.planning.drive`): a diff-drive base with a
free yaw turns on the spot to its heading, drives, and turns back, and each phase is a
straight motion checked as above. Two things can slip between samples and are checked
besides: the distance between base centres (closed form: it is least where the relative
motion is closest to the origin), and the capacity margin, which can fall quickly (about
0.6 t_max per metre on MoPICK): between two samples whose mean margin lies within half of
``refine_band`` (:data:`planner.tolerance.REFINE_SLOPE` t_max times the spacing) of
``margin_min``, every check runs again every :data:`planner.tolerance.RESOLUTION`, the
spacing at which the timing validates its curves; likewise where the platform comes within a
sample spacing of a base body (robot parts are checked against each other at their real
sizes, so the clearance does not cover their motion between samples).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from planner.collision.broad_phase import may_collide_at
from planner.collision.world import CollisionWorld
from planner.model.config import Configuration
from planner.planning.drive import aligned_bases, edge_phases
from planner.scenario.model import Scenario
from planner.statics.frames import platform_frame
from planner.tolerance import REFINE_SLOPE, RESOLUTION
from planner.statics.geometry import cable_geometry, cable_geometry_of
from planner.wrench.capacity_margin import binding_names, required_wrench_set
from planner.wrench.fast_margin import zono_single, evaluator

#: largest point displacement between samples along an edge when the clearance is zero [m]
MIN_STEP = 0.01

#: codes of :func:`classify_config` (MARGIN_IN_PYTHON: lengths pass, the margin is left to
#: Python, the broad phase found nothing; -MARGIN_IN_PYTHON: likewise but FCL must decide)
VALID, CABLE_LENGTH, MARGIN, MARGIN_IN_PYTHON, D_MIN, ASK_FCL, CONTACT, OUT_OF_BOUNDS, UNCHECKED = range(9)
DEFINITE_FAILURES = (CABLE_LENGTH, MARGIN, D_MIN, CONTACT, OUT_OF_BOUNDS)


@njit(cache=True, inline="always")
def classify_config(pose, bases, cables, margin, collision):
    """(code, margin) of one configuration (platform ``pose`` (n_pose,), ``bases`` (p, 3)): cable
    lengths, then the capacity margin when the margin is compiled (the evaluator's zonotope
    path with a constant required wrench set), then the compiled collision broad phase.
    The arguments after ``bases`` are :attr:`ValidityChecker.kernel_args`, three tuples:

    * ``cables``: platform model code, each cable's base (m,) int64, exits and anchors in
      their local frames (m, 3), length limits lmin, lmax (m,) [m];
    * ``margin``: compiled (bool), the zonotope tables
      (:attr:`planner.wrench.fast_margin.MarginEvaluator.zonotope_tables`), the required
      wrench set (q, n), facets only (bool), margin_min [N];
    * ``collision``: the broad phase's tables
      (:attr:`planner.collision.world.CollisionWorld.tables`).

    The margin is NaN where it was not computed (a cable length failed first, or it is left
    to Python)."""
    model_code, cable_base, exit_local, anchor_local, lmin, lmax = cables
    zono, tables, rws, facets_only, margin_min = margin
    a, b, L, u = cable_geometry_of(model_code, cable_base, exit_local, anchor_local, pose, bases)
    mu = np.nan
    for i in range(L.shape[0]):
        if L[i] < lmin[i] or L[i] > lmax[i]:
            return CABLE_LENGTH, mu
    if zono:
        e = np.empty(rws.shape[1])
        mu, _, _ = zono_single(tables, pose, bases, rws, facets_only, e)
        if mu < margin_min:
            return MARGIN, mu
    pos, _ = platform_frame(model_code, pose)
    st, _, _ = may_collide_at(a, b, L, u, pos, bases, cable_base, collision)
    if st == 1:
        return D_MIN, mu
    if st == 3 or st == 4:
        return CONTACT, mu
    if not zono:
        return (MARGIN_IN_PYTHON if st == 0 else -MARGIN_IN_PYTHON), mu
    return (VALID if st == 0 else ASK_FCL), mu


def warm_config_parts(pose: np.ndarray, bases: np.ndarray, args: tuple) -> None:
    """Compile (or load) the geometry and collision kernels :func:`classify_config` calls,
    with the argument types it passes them (``pose`` (n_pose,), ``bases`` (p, 3) writeable
    float64; ``args`` :attr:`ValidityChecker.kernel_args`), without the margin kernel: the
    warm-up runs this while a second process compiles that one (:mod:`planner.kernels`)."""
    cables, _, collision = args
    model_code, cable_base, exit_local, anchor_local = cables[:4]
    a, b, L, u = cable_geometry_of(model_code, cable_base, exit_local, anchor_local, pose, bases)
    pos, _ = platform_frame(model_code, pose)
    may_collide_at(a, b, L, u, pos, bases, cable_base, collision)


@njit(cache=True)
def classify_configs(poses, bases, cables, margin, collision, codes, margins) -> None:
    """:func:`classify_config` of poses (k, n_pose), bases (k, p, 3) in order into ``codes``
    (k,) and ``margins`` (k,), stopping at the first definite failure (later entries:
    UNCHECKED); ``cables, margin, collision`` are :attr:`ValidityChecker.kernel_args`."""
    for q in range(poses.shape[0]):
        c, mu = classify_config(poses[q], bases[q], cables, margin, collision)
        codes[q] = c
        margins[q] = mu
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
    ``checker.motion(c0, c1)`` validates the edge between two configurations as it is
    driven (:mod:`planner.planning.drive`).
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
        #: diff-drive bases driven with their heading (:func:`planner.planning.drive.aligned_bases`)
        self.aligned = aligned_bases(robot)
        #: margins within this [N] of margin_min are re-checked every RESOLUTION (planner.tolerance)
        self.refine_band = REFINE_SLOPE * float(max(c.tension[1] for c in robot.cables)) * self.step
        self._refine = max(1, int(np.ceil(self.step / RESOLUTION)))
        self._reach = self._reaches()
        coords = robot.platform.model.pose_coords
        self._plat_index = (coords.index("x"), coords.index("y") if "y" in coords else -1, coords.index("z"),
                            float(self.world.platform_reach))
        self.kernel_args = self._kernel_args()

    def _kernel_args(self) -> tuple:
        """The arguments of :func:`classify_config` after ``pose, bases``: the tuples
        (cables, margin, collision)."""
        ev, w, ra = self.margin_eval, self.world, self.robot.arrays
        self.zono = zono = bool(ev.zonotope and self._constant_rws)
        cable_base = np.ascontiguousarray(ra.cable_base, dtype=np.int64)
        if zono:
            tables = ev.zonotope_tables
        else:  # typed placeholders: the margin is computed in Python
            tables = (int(ra.model_code), np.zeros(1, dtype=np.int64), np.zeros((1, 1)), cable_base,
                      np.zeros((1, 1, 4)), np.zeros(1, dtype=np.int64), np.zeros((1, 1), dtype=np.int64))
        cables = (int(ra.model_code), cable_base, np.ascontiguousarray(ra.exit_local, dtype=float),
                  np.ascontiguousarray(ra.anchor_local, dtype=float), self._lmin, self._lmax)
        margin = (zono, tables, np.ascontiguousarray(self._rws, dtype=float), bool(ev.facets_only),
                  float(self.margin_min))
        return cables, margin, w.tables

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

    def binding(self, config: Configuration) -> str:
        """The constraints binding the capacity margin at ``config``, comma-separated
        (:func:`planner.wrench.capacity_margin.binding_names`)."""
        try:
            return ", ".join(binding_names(self.robot, config, self.rws(config), self.margin_eval)[1])
        except Exception as exc:  # noqa: BLE001 - a naming failure must not lose a result
            return f"? ({type(exc).__name__})"

    def with_payload(self, payload: float) -> "ValidityChecker":
        """The same checks (scenario, margin_min, collision world) for another payload [kg],
        e.g. the one carried out of a way-point where the load changes."""
        return ValidityChecker(self.scenario, payload, self.margin_min, world=self.world)

    def __call__(self, config: Configuration) -> bool:
        self.checks += 1
        # writeable copies: a Configuration's read-only arrays would compile a second
        # specialisation of the kernel (numba types read-only arrays apart)
        # (one batch of one: classify_config is inlined into its two callers and has no
        # compiled entry of its own, one whole-stack LLVM optimisation fewer on a first run)
        poses = np.array(config.platform, dtype=np.float64).reshape(1, -1)
        bases = np.array(config.bases, dtype=np.float64).reshape((1, -1, 3))
        codes = np.empty(1, dtype=np.int64)
        mus = np.empty(1)
        classify_configs(poses, bases, *self.kernel_args, codes, mus)
        return self.resolve(int(codes[0]), config)

    def explain(self, config: Configuration) -> Verdict:
        _, _, L, _ = cable_geometry(self.robot.arrays, np.ascontiguousarray(config.platform),
                                    np.ascontiguousarray(config.bases))
        mu = self.margin(config)
        for i, c in enumerate(self.robot.cables):
            if not (c.length[0] <= L[i] <= c.length[1]):
                return Verdict(False, "cable_length", f"cable {c.name} length {L[i]:.3f} m outside "
                               f"[{c.length[0]:g}, {c.length[1]:g}]", mu)
        if mu < self.margin_min:
            return Verdict(False, "margin", f"capacity margin {mu:.4g} < {self.margin_min:g} (binding {self.binding(config)})", mu)
        contact = self.world.check(config)
        if contact is not None:
            return Verdict(False, "collision", str(contact), mu)
        return Verdict(True, "ok", "", mu)

    def _reaches(self) -> tuple[np.ndarray, float, np.ndarray, np.ndarray]:
        """Per base, the farthest point a turn moves (cable exits, body, wheel contacts) [m];
        the platform's reach [m]; its linear and angular pose coordinates."""
        robot = self.robot
        reach = np.zeros(robot.p)
        for i, j in enumerate(robot.arrays.cable_base):
            reach[j] = max(reach[j], self._exit_reach[i])
        for j, b in enumerate(robot.bases):  # turning moves the body and the wheel contacts
            body = b.radius if b.radius is not None else float(np.max(np.linalg.norm(b.footprint, axis=1)))
            reach[j] = max(reach[j], body, float(np.max(np.linalg.norm(b.contacts, axis=1))))
        coords = robot.platform.model.pose_coords
        lin = np.array([k for k, n in enumerate(coords) if n in ("x", "y", "z")], dtype=int)
        ang = np.array([k for k, n in enumerate(coords) if n not in ("x", "y", "z")], dtype=int)
        reach_p = max(self._anchor_reach, robot.platform.radius or 0.0,
                      0.5 * float(np.linalg.norm(robot.platform.size)) if robot.platform.size is not None else 0.0)
        return reach, float(reach_p), lin, ang

    def samples(self, c0: Configuration, c1: Configuration) -> int:
        """Number of intervals for the edge c0 -> c1 (see the module docstring)."""
        reach, reach_p, lin, ang = self._reach
        b0, b1 = np.asarray(c0.bases), np.asarray(c1.bases)
        d_base = np.hypot(b1[:, 0] - b0[:, 0], b1[:, 1] - b0[:, 1])
        d_yaw = np.abs(_wrap(b1[:, 2] - b0[:, 2]))
        base_move = float(np.max(d_base + d_yaw * reach, initial=0.0))
        dp = np.asarray(c1.platform) - np.asarray(c0.platform)
        plat_move = float(np.sqrt(np.dot(dp[lin], dp[lin])) + (np.sum(np.abs(dp[ang])) * reach_p if len(ang) else 0.0))
        return max(1, int(np.ceil(max(base_move, plat_move) / self.step)))

    def motion(self, c0: Configuration, c1: Configuration) -> bool:
        """Whether the edge c0 -> c1 is valid as it is driven (:mod:`planner.planning.drive`:
        diff-drive bases with a free yaw turn to their heading, drive, turn back; every
        other coordinate straight, yaw interpolated the short way). The drive phase is
        checked first (where most edges fail), then the turns."""
        phases = edge_phases(self.aligned, c0, c1)
        for kind, a, b in sorted(phases, key=lambda ph: ph[0] != "drive"):
            if not self.straight(a, b, turn=kind == "turn"):
                return False
        return True

    def straight(self, c0: Configuration, c1: Configuration, turn: bool = False) -> bool:
        """Whether the straight edge c0 -> c1 (yaw interpolated the short way) is valid:
        every check at :meth:`samples` points; for a drive (not a ``turn``) the bases'
        distance at its least along the edge (closed form: base centres move linearly);
        and every check again every :data:`planner.tolerance.RESOLUTION` between two
        samples whose mean margin lies within half of ``refine_band`` of ``margin_min``, or
        where the platform comes within a sample spacing of a base body."""
        k = self.samples(c0, c1)
        s = np.linspace(0.0, 1.0, k + 1)[1:]
        checked = self._check_at(c0, c1, s)
        if checked is None:
            return False
        mus, poses, bases = checked
        if not turn and self.world.d_min > 0 and not bases_keep_apart(c0.bases, c1.bases, self.world.d_min):
            return False
        if self._refine <= 1:
            return True
        # Lipschitz-style test per interval: a dip below margin_min between two samples
        # needs their mean margin within half the band of it
        left = np.concatenate([[np.nan], mus[:-1]])
        mean = np.where(np.isnan(left), mus, 0.5 * (left + mus))
        close = mean < self.margin_min + 0.5 * self.refine_band if self.zono else np.zeros(len(s), dtype=bool)
        # the platform and the base bodies are checked at their real sizes (no clearance
        # to cover the motion between samples): where they come within a sample spacing
        # of each other, refine too
        gap = self._platform_base_gap(np.concatenate([np.asarray(c0.platform, dtype=float)[None], poses]),
                                      np.concatenate([np.asarray(c0.bases, dtype=float)[None], bases]))
        close |= np.minimum(gap[:-1], gap[1:]) < self.step
        near = np.nonzero(close)[0]
        if len(near) == 0:
            return True
        inner = np.arange(1, self._refine) / self._refine
        fine = ((near[:, None] + inner[None, :]) / k).reshape(-1)
        return self._check_at(c0, c1, fine) is not None

    def _platform_base_gap(self, poses: np.ndarray, bases: np.ndarray) -> np.ndarray:
        """Least gap [m] (k,) between the platform's bounding sphere and the base bodies'
        bounding cylinders at poses (k, n_pose) and layouts (k, p, 3) (negative where they
        may overlap)."""
        ix, iy, iz, r_plat = self._plat_index
        x = poses[:, ix]
        y = poses[:, iy] if iy >= 0 else np.zeros(len(poses))
        z = poses[:, iz]
        horiz = np.hypot(bases[:, :, 0] - x[:, None], bases[:, :, 1] - y[:, None]) - self.world.base_reach[None]
        vert = z[:, None] - self.world.base_height[None]
        return np.min(np.maximum(horiz, vert), axis=1, initial=np.inf) - r_plat

    def motion_samples(self, c0: Configuration, c1: Configuration, fine: bool = True):
        """Every configuration :meth:`motion` may check on the edge c0 -> c1, in the order
        of the motion, as ``(phase, s, config)`` (phase ``turn`` or ``drive``, s the
        fraction of that phase): each phase's samples, with ``fine`` every
        :data:`planner.tolerance.RESOLUTION` (the refinement's spacing everywhere)."""
        for kind, a, b in edge_phases(self.aligned, c0, c1):
            k = self.samples(a, b) * (self._refine if fine and self.zono else 1)
            s = np.linspace(0.0, 1.0, k + 1)[1:]
            poses, bases = interpolate(a, b, s)
            for q in range(len(s)):
                yield kind, float(s[q]), Configuration(poses[q], bases[q])

    def explain_motion(self, c0: Configuration, c1: Configuration) -> tuple[str, str]:
        """Why :meth:`motion` rejects the edge c0 -> c1, as (reason, text): the first
        invalid configuration of :meth:`motion_samples`, or the bases' closest approach
        below d_min."""
        for kind, a, b in edge_phases(self.aligned, c0, c1):
            if kind == "drive" and self.world.d_min > 0 and not bases_keep_apart(a.bases, b.bases, self.world.d_min):
                return "collision", f"collision: two bases pass closer than d_min {self.world.d_min:g} m on the {kind}"
        for kind, s, cfg in self.motion_samples(c0, c1):
            v = self.explain(cfg)
            if not v.valid:
                where = "turn on the spot" if kind == "turn" else "drive"
                return v.reason, f"{v.reason} {v.detail} at s = {s:.3f} of the {where}"
        return "unknown", "invalid (no sample explains it)"

    def _check_at(self, c0: Configuration, c1: Configuration, s: np.ndarray):
        """Every check at fractions ``s`` (k,) of the edge: (margins (k,) (NaN where not
        computed), poses (k, n_pose), layouts (k, p, 3)), or None at the first failure."""
        poses, bases = interpolate(c0, c1, s)
        codes = np.empty(len(s), dtype=np.int64)
        mus = np.empty(len(s))
        classify_configs(poses, bases, *self.kernel_args, codes, mus)
        for q in range(len(s)):
            code = int(codes[q])
            self.checks += 1
            if code in DEFINITE_FAILURES:
                return None
            if code != VALID and not self.resolve(code, Configuration(poses[q], bases[q])):
                return None
        return mus, poses, bases


def bases_keep_apart(b0: np.ndarray, b1: np.ndarray, d_min: float) -> bool:
    """Whether base centres moving linearly from ``b0`` to ``b1`` (p, 3) stay at least
    ``d_min`` [m] apart all along (the least distance of each pair in closed form)."""
    p0 = np.asarray(b0, dtype=float)[:, :2]
    d = np.asarray(b1, dtype=float)[:, :2] - p0
    j, k = np.triu_indices(len(p0), 1)
    r0 = p0[j] - p0[k]
    dr = d[j] - d[k]
    dd = np.einsum("ij,ij->i", dr, dr)
    t = np.where(dd > 0, np.clip(-np.einsum("ij,ij->i", r0, dr) / np.where(dd > 0, dd, 1.0), 0.0, 1.0), 0.0)
    closest = r0 + t[:, None] * dr
    return bool(np.all(np.einsum("ij,ij->i", closest, closest) >= d_min * d_min))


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
