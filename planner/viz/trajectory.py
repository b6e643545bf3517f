"""Figure of an exported trajectory (as thesis Fig. 6.14 and 6.20): joint positions, joint
velocities against their limits, cable tensions against their limits and the normalised
ZMP of every base over time."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from planner.exporters.reader import load_trajectory
from planner.scenario.model import Scenario
from planner.statics.snapshot import statics_kernel
from planner.timing.limits import default_limits
from planner.verification.stability import contact_resultants, normalized_zmp, zmp
from planner.viz import pyplot


def zmp_along(scenario: Scenario, traj) -> np.ndarray:
    """Normalised ZMP (K, p, 2) of the exported tensions at every sample."""
    robot = scenario.robot
    K, m = len(traj.t), robot.m
    exits, units = np.empty((K, m, 3)), np.empty((K, m, 3))
    for k in range(K):
        a, _, _, u, _, _, _ = statics_kernel(robot.arrays, np.ascontiguousarray(traj.platform[k]),
                                             np.ascontiguousarray(traj.bases[k]), False)
        exits[k], units[k] = a, u
    T = np.where(np.isfinite(traj.tension), traj.tension, np.nan)
    F, M = contact_resultants(robot, traj.bases, exits, units, np.nan_to_num(T))
    Z = normalized_zmp(robot, traj.bases, zmp(F, M))
    Z[~np.all(np.isfinite(T), axis=1)] = np.nan
    return Z


def plot_trajectory(scenario: Scenario, trajectory_file, target) -> Path:
    """Write the figure of ``trajectory_file`` (.json or .csv) to ``target`` (.png)."""
    plt = pyplot()

    robot = scenario.robot
    tr = load_trajectory(trajectory_file, robot)
    lim = default_limits(robot)
    t = tr.t
    Z = zmp_along(scenario, tr)
    fig, ax = plt.subplots(6, 1, figsize=(9, 14), sharex=True)
    cc = plt.cm.tab10(np.arange(max(robot.m, robot.p)) % 10)
    for i, c in enumerate(robot.cables):
        ax[0].plot(t, tr.cable_length[:, i], color=cc[i], label=f"cable {c.name}")
    ax[0].set_ylabel("cable length [m]")
    for j, b in enumerate(robot.bases):
        ax[1].plot(t, tr.bases[:, j, 0], color=cc[j], label=f"{b.name} x")
        ax[1].plot(t, tr.bases[:, j, 1], color=cc[j], ls="--", label=f"{b.name} y")
    ax[1].set_ylabel("base position [m]")
    for i, c in enumerate(robot.cables):
        ax[2].plot(t, tr.cable_speed[:, i], color=cc[i], label=f"cable {c.name}")
    for n, v in enumerate(np.unique(lim.cable_speed)):
        ax[2].axhline(v, color="tab:red", ls=":", lw=1, label="limit" if n == 0 else None)
        ax[2].axhline(-v, color="tab:red", ls=":", lw=1)
    ax[2].set_ylabel("cable speed [m/s]\n(limits dotted)")
    for j, b in enumerate(robot.bases):
        if lim.base_speed[j] > 0:
            ax[3].plot(t, np.hypot(tr.base_rate[:, j, 0], tr.base_rate[:, j, 1]) / lim.base_speed[j], color=cc[j],
                       label=f"{b.name} speed")
        if lim.yaw_rate[j] > 0:
            ax[3].plot(t, np.abs(tr.base_rate[:, j, 2]) / lim.yaw_rate[j], color=cc[j], ls="--", label=f"{b.name} |yaw rate|")
    ax[3].axhline(1.0, color="tab:red", ls=":", lw=1, label="limit")
    ax[3].set_ylabel("base speed, yaw rate\n/ limit")
    for i, c in enumerate(robot.cables):
        ax[4].plot(t, tr.tension[:, i], color=cc[i], label=f"cable {c.name}")
    for n, v in enumerate(np.unique(np.r_[robot.arrays.t_min, robot.arrays.t_max])):
        ax[4].axhline(v, color="tab:red", ls=":", lw=1, label="limit" if n == 0 else None)
    ax[4].set_ylabel("tension [N]\n(limits dotted)")
    for j, b in enumerate(robot.bases):
        if robot.arrays.base_has_cables[j]:
            ax[5].plot(t, Z[:, j, 0], color=cc[j], label=f"{b.name} xi")
            ax[5].plot(t, Z[:, j, 1], color=cc[j], ls="--", label=f"{b.name} eta")
    ax[5].axhspan(0.0, 1.0, color="0.92", zorder=0, label="stable band [0, 1]")
    ax[5].set_ylim(-0.1, 1.1)
    ax[5].set_ylabel("normalised ZMP\n(stable in [0, 1])")
    ax[5].set_xlabel("time [s]")
    for a in ax:
        a.legend(fontsize=6, ncol=4, loc="upper right")
        a.grid(alpha=0.3)
    meta = tr.metadata or {}
    par = meta.get("parametrization", {})
    fig.suptitle(f"{scenario.name}: {meta.get('planner', {}).get('name', '?')} path, "
                 f"{par.get('method', '?')} timing, {t[-1]:.1f} s", y=0.995)
    fig.tight_layout()
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = target.with_name(f".{target.stem}.tmp{os.getpid()}.png")
    fig.savefig(tmp, dpi=100)
    os.replace(tmp, target)
    plt.close(fig)
    return target
