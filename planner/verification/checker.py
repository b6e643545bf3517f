"""Independent verification of an exported trajectory (``mcdpr verify``).

The file is read back (:func:`planner.exporters.reader.load_trajectory`) and checked at the
samples and, between them, at ``substeps`` points per interval where the configuration is
interpolated as a controller would (:mod:`planner.verification.interpolate`). Nothing of the
timing code is used: cable lengths come from the project's geometry kernel
(:func:`planner.statics.geometry.cable_geometry`), cable speeds and accelerations from
finite differences of those lengths in time, the wrench the cables must supply from
Newton-Euler written here (angular rates by finite differences of the rotation matrices,
scipy ``Rotation``), tensions from the project's TDA, margins from the fast evaluator and
collisions from :class:`planner.collision.world.CollisionWorld` (real obstacles, d_min).

Checks (kind names as printed):

* ``velocity``: cable speeds (finite differences of the lengths at every fine point), base
  horizontal speed (norm) and yaw rate of the interpolation, and the file's cable speed
  column, against the robot file's limits (relative tolerance ``rel_velocity``);
* ``acceleration``: cable, base (norm) and yaw accelerations as central second differences
  of the sampled geometry (a weighted average of the true acceleration over the two
  neighbouring intervals: never above its largest value, while the second derivative of
  an interpolation overshoots wherever a profile's acceleration jumps, as toppra's and the
  clamped cubics' do), and the file's own accelerations, against the file's acceleration
  limits (metadata; else the defaults of :mod:`planner.timing.limits`), relative
  tolerance ``rel_accel``;
* ``cable_length``: within the robot's [min, max] at every point;
* ``consistency``: the file's cable lengths equal the geometry of its configurations;
* ``tension``: exported tensions exist (not NaN) and lie within the cable limits;
  ``equilibrium``: they supply the required wrench (weight, payload and inertia; JSON
  only: a CSV has no accelerations, so the inertial term is unknown);
* ``zmp`` (normalised ZMP of every base carrying cables in [0, 1]), ``sliding`` (contact force
  inside the friction pyramid), ``lift_off``: from the exported tensions at the samples;
* ``wrench``: at every point the TDA finds tensions within limits that keep every base
  stable for the required wrench (platform accelerations: the file's at the samples, or
  second differences for a CSV, linear in between);
* ``margin``: capacity margin of the scenario's required wrench set >= margin_min;
* ``collision``: no contact with the real obstacles, no base closer than d_min;
* ``nonholonomic``: diff-drive bases do not move sideways (lateral speed within
  ``lateral`` m/s plus 1 % of the base's speed limit); their fastest wheel rim speed
  ``|v| + |yaw rate| track / 2`` (v the forward speed) is a ``velocity`` check against the
  base's speed (both wheels at their top rim speed give the top speed);
* ``x_only``: x-only bases move along their own x axis only (lateral speed as above, yaw
  rate within ``lateral`` rad/s).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation

from planner.errors import InputError
from planner.exporters.reader import ExportedTrajectory, load_trajectory
from planner.scenario.model import Scenario
from planner.statics.snapshot import statics_kernel
from planner.tensions.distribute import distribute_tensions
from planner.timing.limits import JointLimits, default_limits
from planner.tolerance import LENGTH_TOL, MARGIN_TOL
from planner.checks.configs import ConfigChecks
from planner.verification.interpolate import fine_times, hermite
from planner.verification.stability import contact_resultants, friction_use, normalized_zmp, zmp
from planner.verification.violations import Violation, group


@dataclass(frozen=True)
class VerifyOptions:
    """Resolution and tolerances (see the module docstring)."""

    substeps: int = 4
    rel_velocity: float = 1e-3
    rel_accel: float = 1e-3
    length_tol: float = LENGTH_TOL
    consistency_tol: float = 1e-6
    tension_rel_tol: float = 1e-6
    equilibrium_rel_tol: float = 1e-3
    zmp_tol: float = 1e-9
    lateral: float = 1e-3
    margin_tol: float = MARGIN_TOL
    collisions: bool = True
    wrench: bool = True


@dataclass
class VerifyReport:
    """``violations`` (empty: the trajectory passes), ``checked`` (number of points),
    ``duration`` [s], and the worst values per kind (``worst``, for the record)."""

    source: str
    violations: list[Violation]
    checked: int
    duration: float
    worst: dict = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return not self.violations

    def lines(self, limit: int | None = None) -> list[str]:
        v = sorted(self.violations, key=lambda x: (x.t_start, x.kind, x.item))
        return [str(x) for x in (v if limit is None else v[:limit])]

    def to_dict(self) -> dict:
        return {"source": self.source, "passed": self.ok, "checked_points": self.checked, "duration": self.duration,
                "violations": [v.to_dict() for v in self.violations], "worst": self.worst}


def _limits(traj: ExportedTrajectory, robot) -> JointLimits:
    base = default_limits(robot)
    meta = traj.metadata.get("limits") if isinstance(traj.metadata, dict) else None
    if isinstance(meta, dict):
        lim = JointLimits.from_dict(meta, robot, traj.source)
        # velocity limits are the robot file's, whatever the file says
        return JointLimits(base.cable_speed, lim.cable_accel, lim.cable_jerk, base.base_speed, lim.base_accel,
                           lim.base_jerk, base.yaw_rate, lim.yaw_accel, lim.yaw_jerk, lim.accel_time, lim.jerk_time)
    return base


def platform_rotation(model: str, P: np.ndarray) -> np.ndarray:
    """Rotations (K, 3, 3) of platform poses (scipy): planar3 Ry(theta), spatial6
    Rz(yaw) Ry(pitch) Rx(roll), identity for point models."""
    K = len(P)
    if model == "planar3":
        return Rotation.from_euler("y", P[:, 2]).as_matrix()
    if model == "spatial6":
        return Rotation.from_euler("ZYX", np.stack([P[:, 5], P[:, 4], P[:, 3]], axis=1)).as_matrix()
    return np.broadcast_to(np.eye(3), (K, 3, 3)).copy()


def platform_position(model: str, P: np.ndarray) -> np.ndarray:
    if model in ("point2", "planar3"):
        return np.stack([P[:, 0], np.zeros(len(P)), P[:, 1]], axis=1)
    return np.asarray(P[:, :3], dtype=float)


def required_wrench(robot, t: np.ndarray, P: np.ndarray, ddpos: np.ndarray, payload: np.ndarray) -> np.ndarray:
    """(K, n) wrench the cables supply: Newton-Euler with angular rates from finite
    differences of the rotations R(t) (world frame, moments about the platform origin)."""
    model = robot.platform.model.name
    R = platform_rotation(model, P)
    K = len(t)
    if model in ("planar3", "spatial6") and K >= 3:
        rel = Rotation.from_matrix(np.einsum("kij,klj->kil", R[2:], R[:-2]))  # R_{k+1} R_{k-1}^T
        w = np.zeros((K, 3))
        w[1:-1] = rel.as_rotvec() / (t[2:] - t[:-2])[:, None]
        w[0] = Rotation.from_matrix(R[1] @ R[0].T).as_rotvec() / (t[1] - t[0])
        w[-1] = Rotation.from_matrix(R[-1] @ R[-2].T).as_rotvec() / (t[-1] - t[-2])
        al = np.gradient(w, t, axis=0)
    else:
        w = np.zeros((K, 3))
        al = np.zeros((K, 3))
    mass = robot.platform.mass + payload
    rc = np.einsum("kij,j->ki", R, robot.platform.com)
    ac = ddpos + np.cross(al, rc) + np.cross(w, np.cross(w, rc))
    F = mass[:, None] * (ac + np.array([0.0, 0.0, robot.gravity]))
    Iw = np.einsum("kij,jl,kml->kim", R, robot.platform.inertia, R)
    M = np.einsum("kij,kj->ki", Iw, al) + np.cross(w, np.einsum("kij,kj->ki", Iw, w)) + np.cross(rc, F)
    return np.concatenate([F, M], axis=1)[:, robot.arrays.wrench_rows]


def _second_difference(t: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Second derivative estimates (K, ...) at the samples: the three-point divided
    difference inside (non-uniform spacing allowed), zero at the ends (rest)."""
    y = np.asarray(y, dtype=float)
    out = np.zeros_like(y)
    if len(t) >= 3:
        h0 = (t[1:-1] - t[:-2]).reshape((-1,) + (1,) * (y.ndim - 1))
        h1 = (t[2:] - t[1:-1]).reshape((-1,) + (1,) * (y.ndim - 1))
        out[1:-1] = 2.0 * ((y[2:] - y[1:-1]) / h1 - (y[1:-1] - y[:-2]) / h0) / (h0 + h1)
    return out


def verify_trajectory(scenario: Scenario, traj: ExportedTrajectory, options: VerifyOptions | None = None) -> VerifyReport:
    """Check ``traj`` against ``scenario`` (see the module docstring)."""
    o = options or VerifyOptions()
    if o.substeps < 1:
        raise InputError("substeps", "", f"must be >= 1, got {o.substeps}")
    robot = scenario.robot
    m, p = robot.m, robot.p
    payloads = scenario.payloads()
    if traj.segment.max() >= max(1, len(payloads)):
        raise InputError(traj.source, "segment", f"segment {int(traj.segment.max())} beyond the scenario's "
                         f"{len(payloads)} way-points")
    lim = _limits(traj, robot)
    checks = ConfigChecks(scenario)
    viol: list[Violation] = []
    worst: dict = {}
    cables = [c.name for c in robot.cables]
    bnames = [b.name for b in robot.bases]
    model = robot.platform.model.name
    ra = robot.arrays

    # ---- fine interpolation of the configuration
    t = traj.t
    tf = fine_times(t, o.substeps)
    P, dP, ddP = hermite(t, traj.platform, traj.platform_rate, traj.platform_accel, tf)
    Bf = traj.bases.reshape(len(t), -1)
    B, dB, ddB = hermite(t, Bf, traj.base_rate.reshape(len(t), -1),
                         None if traj.base_accel is None else traj.base_accel.reshape(len(t), -1), tf)
    B, dB, ddB = (x.reshape(len(tf), p, 3) for x in (B, dB, ddB))
    # a fine point inside interval (k, k+1) belongs to the segment of sample k+1
    kk = np.clip(np.searchsorted(t, tf, side="left"), 0, len(t) - 1)
    seg_f = traj.segment[kk]
    pay_f = np.asarray(payloads, dtype=float)[seg_f]

    # ---- cable lengths and their time derivatives (finite differences of the geometry)
    L = checks.lengths(P, B)
    dL = np.gradient(L, tf, axis=0, edge_order=2) if len(tf) > 2 else np.zeros_like(L)
    Ls = L[::o.substeps]  # at the samples
    dev = np.abs(Ls - traj.cable_length)
    viol += group("consistency", [f"cable {c} length" for c in cables], t, dev > o.consistency_tol, dev,
                  o.consistency_tol, "the file's cable length differs from the geometry of its configuration")
    bad = (L < checks.lmin - o.length_tol) | (L > checks.lmax + o.length_tol)
    viol += group("cable_length", [f"cable {c}" for c in cables], tf, bad, L,
                  np.where(L < checks.lmin, checks.lmin, checks.lmax), "length outside [min, max]")

    # ---- velocity and acceleration limits
    def limit_check(kind, items, values, limits, rel):
        V = np.abs(values)
        lim_arr = np.broadcast_to(limits, V.shape)
        badm = V > lim_arr * (1 + rel) + 1e-9
        worst[f"{kind}"] = max(worst.get(kind, 0.0), float(np.max(np.where(lim_arr > 0, V / np.where(lim_arr > 0, lim_arr, 1), 0), initial=0.0)))
        return group(kind, items, tf if len(V) == len(tf) else t, badm, V, lim_arr)

    vxy = np.hypot(dB[..., 0], dB[..., 1])
    viol += limit_check("velocity", [f"cable {c}" for c in cables], dL, lim.cable_speed, o.rel_velocity)
    viol += limit_check("velocity", [f"cable {c} (file)" for c in cables], traj.cable_speed, lim.cable_speed, o.rel_velocity)
    viol += limit_check("velocity", [f"base {b} speed" for b in bnames], vxy, lim.base_speed, o.rel_velocity)
    viol += limit_check("velocity", [f"base {b} yaw rate" for b in bnames], dB[..., 2], lim.yaw_rate, o.rel_velocity)
    # Accelerations: central second differences of the sampled geometry (each is a
    # triangular-kernel average of the true acceleration over the two neighbouring
    # intervals, so it never exceeds the true largest value and needs no interpolation,
    # whose second derivative overshoots where a profile's acceleration jumps), and the
    # file's own accelerations where it has them.
    acc_t = _second_difference(t, Ls)
    xy = traj.bases[..., :2]
    acc_b = np.linalg.norm(_second_difference(t, xy.reshape(len(t), -1)).reshape(len(t), p, 2), axis=2)
    acc_y = _second_difference(t, traj.bases[..., 2])
    viol += limit_check("acceleration", [f"cable {c}" for c in cables], acc_t, lim.cable_accel, o.rel_accel)
    viol += limit_check("acceleration", [f"base {b}" for b in bnames], acc_b, lim.base_accel, o.rel_accel)
    viol += limit_check("acceleration", [f"base {b} yaw" for b in bnames], acc_y, lim.yaw_accel, o.rel_accel)
    if traj.cable_accel is not None:
        viol += limit_check("acceleration", [f"cable {c} (file)" for c in cables], traj.cable_accel, lim.cable_accel, o.rel_accel)
        viol += limit_check("acceleration", [f"base {b} (file)" for b in bnames],
                            np.linalg.norm(traj.base_accel[..., :2], axis=2), lim.base_accel, o.rel_accel)
        viol += limit_check("acceleration", [f"base {b} yaw (file)" for b in bnames], traj.base_accel[..., 2],
                            lim.yaw_accel, o.rel_accel)

    # ---- non-holonomic bases: speeds along (forward) and across (lateral) each base's heading
    c, s = np.cos(B[..., 2]), np.sin(B[..., 2])
    forward, lateral = np.abs(dB[..., 0] * c + dB[..., 1] * s), np.abs(-dB[..., 0] * s + dB[..., 1] * c)
    dd = [j for j, b in enumerate(robot.bases) if b.mobility == "diff-drive"]
    if dd:
        lat = lateral[:, dd]
        tol = o.lateral + 1e-2 * lim.base_speed[dd]
        viol += group("nonholonomic", [f"base {bnames[j]}" for j in dd], tf, lat > tol, lat, tol,
                      "a differential-drive base moves sideways")
        worst["lateral"] = float(lat.max(initial=0.0))
    # wheel rims: |v| + |yaw rate| track / 2 within the base speed (both wheels at top rim speed)
    wheeled = [j for j in dd if robot.bases[j].track]
    if wheeled:
        half = np.array([0.5 * robot.bases[j].track for j in wheeled])
        rim = forward[:, wheeled] + np.abs(dB[..., 2])[:, wheeled] * half
        viol += limit_check("velocity", [f"base {bnames[j]} wheel rim" for j in wheeled], rim,
                            lim.base_speed[wheeled], o.rel_velocity)
    # x-only bases: along their own x axis only (no sideways motion, no turning)
    xo = [j for j, b in enumerate(robot.bases) if b.mobility == "x-only"]
    if xo:
        lat = lateral[:, xo]
        tol = o.lateral + 1e-2 * lim.base_speed[xo]
        viol += group("x_only", [f"base {bnames[j]}" for j in xo], tf, lat > tol, lat, tol,
                      "an x-only base moves off its x axis")
        turn = np.abs(dB[..., 2])[:, xo]
        viol += group("x_only", [f"base {bnames[j]} yaw rate" for j in xo], tf, turn > o.lateral, turn, o.lateral,
                      "an x-only base turns")

    # ---- exported tensions at the samples: limits, equilibrium, base stability
    K = len(t)
    T = traj.tension
    nan = ~np.isfinite(T)
    viol += group("tension", [f"cable {c}" for c in cables], t, nan, np.where(nan, np.nan, T), np.nan,
                  "no tension in the file (the TDA found none at export)")
    ttol = o.tension_rel_tol * max(1.0, float(ra.t_max.max()))
    Tz = np.where(nan, 0.0, T)
    viol += group("tension", [f"cable {c}" for c in cables], t, ~nan & (Tz > ra.t_max + ttol), Tz, ra.t_max, "above t_max")
    viol += group("tension", [f"cable {c}" for c in cables], t, ~nan & (Tz < ra.t_min - ttol), Tz, ra.t_min, "below t_min",
                  worst="min")
    Ps, Bs = P[::o.substeps], B[::o.substeps]
    # platform accelerations at the samples: the file's, else second differences; linear
    # in between (the inertial term must not pick up interpolation overshoot)
    has_acc = traj.platform_accel is not None
    ddP_s = traj.platform_accel if has_acc else _second_difference(t, traj.platform)
    w_req = required_wrench(robot, t, Ps, platform_position(model, ddP_s), np.asarray(payloads)[traj.segment])
    exits = np.empty((K, m, 3))
    units = np.empty((K, m, 3))
    resid = np.zeros(K)
    for k in range(K):
        a, b, _, u, W, _, _ = statics_kernel(ra, np.ascontiguousarray(Ps[k]), np.ascontiguousarray(Bs[k]), True)
        exits[k], units[k] = a, u
        resid[k] = np.max(np.abs(W @ Tz[k] - w_req[k])) if not nan[k].any() else 0.0
    weight = (robot.platform.mass + np.asarray(payloads)[traj.segment]) * robot.gravity
    eq_tol = o.equilibrium_rel_tol * weight
    if has_acc:
        viol += group("equilibrium", ["platform"], t, resid > eq_tol, resid, eq_tol,
                      "the exported tensions do not supply the required wrench")
        worst["equilibrium_residual"] = float(resid.max(initial=0.0))
    else:
        worst["equilibrium_residual"] = "not checked: the file has no accelerations (CSV)"
    F, M = contact_resultants(robot, Bs, exits, units, Tz)
    Z = normalized_zmp(robot, Bs, zmp(F, M))
    carry = [j for j in range(p) if ra.base_has_cables[j]]
    zdev = np.maximum(-Z, Z - 1).max(axis=2)[:, carry]  # > 0 outside
    zbad = ~np.isfinite(zdev) | (zdev > o.zmp_tol)
    viol += group("zmp", [f"base {bnames[j]}" for j in carry], t, zbad & ~nan.any(axis=1)[:, None],
                  np.nan_to_num(zdev, nan=np.inf), 0.0, "normalised ZMP outside [0, 1] (the base tips)")
    worst["zmp_normalized_min"] = float(np.nanmin(Z[:, carry])) if carry else None
    worst["zmp_normalized_max"] = float(np.nanmax(Z[:, carry])) if carry else None
    fr = friction_use(robot, Bs, F)[:, carry]
    fscale = 1e-9 * max(1.0, float(np.max([b.mass for b in robot.bases])) * robot.gravity)
    viol += group("sliding", [f"base {bnames[j]}" for j in carry], t, (fr > fscale) & ~nan.any(axis=1)[:, None], fr, 0.0,
                  "contact force outside the friction pyramid")
    lift = -F[..., 2][:, carry]
    viol += group("lift_off", [f"base {bnames[j]}" for j in carry], t, lift > fscale, lift, 0.0, "no ground contact force")

    # ---- at every fine point: a stable tension distribution exists for the required wrench
    if o.wrench:
        ddP_f = np.stack([np.interp(tf, t, ddP_s[:, k]) for k in range(ddP_s.shape[1])], axis=1)
        wf = required_wrench(robot, tf, P, platform_position(model, ddP_f), pay_f)
        feas = np.ones(len(tf), dtype=bool)
        Pc, Bc = np.ascontiguousarray(P), np.ascontiguousarray(B)
        for k in range(len(tf)):
            _, _, _, _, W, G, h = statics_kernel(ra, Pc[k], Bc[k], True)
            try:
                feas[k] = distribute_tensions(W, wf[k], G, h, ra.t_min, ra.t_max, robot.constraint_labels).feasible
            except ValueError:
                feas[k] = False
        viol += group("wrench", ["platform"], tf, ~feas, np.zeros(len(tf)), np.nan,
                      "no tensions within limits keep the bases stable for the required wrench")

    # ---- capacity margin and collisions at every fine point
    mu = checks.margins(P, B, pay_f)
    worst["margin_min"] = float(mu.min())
    viol += group("margin", ["capacity margin"], tf, mu < checks.margin_min - o.margin_tol, mu, checks.margin_min,
                  worst="min")
    if o.collisions:
        hits = checks.collisions(P, B)
        if hits:
            names = sorted({h[1] for h in hits})
            mask = np.zeros((len(tf), len(names)), dtype=bool)
            for k, name in hits:
                mask[k, names.index(name)] = True
            viol += group("collision", names, tf, mask, np.zeros(mask.shape), np.nan)
    worst = {k: (None if isinstance(v, float) and not np.isfinite(v) else v) for k, v in worst.items()}
    return VerifyReport(traj.source, viol, len(tf), float(t[-1] - t[0]), worst)


def verify_file(path, scenario: Scenario, options: VerifyOptions | None = None) -> VerifyReport:
    """Read and check an exported trajectory file (.json or .csv)."""
    return verify_trajectory(scenario, load_trajectory(path, scenario.robot), options)


def exported_in_memory(robot, samples, metadata: dict | None = None,
                       source: str = "trajectory (in memory)") -> ExportedTrajectory:
    """What :func:`load_trajectory` reads back from the ``trajectory.json`` the export writes
    for ``samples`` (:class:`planner.timing.samples.TrajectorySamples`, SI units) and
    ``metadata``, without the file: the JSON's columns and accelerations
    (:mod:`planner.exporters.table`), assembled and checked by the reader's own code; values the
    JSON writes as null (non-finite) are NaN, as the reader makes them. The JSON keeps every
    finite float exactly (shortest round-trip decimals), so the arrays are the file's."""
    from planner.exporters.reader import assemble
    from planner.exporters.table import extras, table

    def column(values) -> np.ndarray:
        v = np.array(values, dtype=float)
        v[~np.isfinite(v)] = np.nan
        return v

    cols = table(robot, samples)
    acc = extras(robot, samples)["accelerations"]
    return assemble(robot, lambda c: column(cols[c]), source, dict(metadata or {}), lambda c: column(acc[c]))


def verify_samples(scenario: Scenario, samples, metadata: dict | None = None, options: VerifyOptions | None = None,
                   source: str = "trajectory (in memory)") -> VerifyReport:
    """Check a sampled trajectory before (or without) writing it: the same check as
    :func:`verify_file` on its exported ``trajectory.json`` (:func:`exported_in_memory`).
    ``metadata`` supplies the acceleration limits (``limits``) as the file's does."""
    return verify_trajectory(scenario, exported_in_memory(scenario.robot, samples, metadata, source), options)
