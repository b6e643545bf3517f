"""The benchmark database: OMPL's own ``ompl_benchmark_statistics`` (installed by the ompl
wheel) reads the OMPL-format logs and writes the SQLite database Planner Arena opens
(tables ``experiments``, ``plannerConfigs``, ``runs``, ``progress``, ``enums``; views
``bestPlannerConfigs``, ``bestPlannerConfigsPerExperiment``). The database is built beside
its target and moved into place, so a failed conversion leaves the old one."""

from __future__ import annotations

import os
import shutil
import sqlite3
import subprocess
import sys
from pathlib import Path

PLANNER_ARENA_TABLES = ("experiments", "plannerConfigs", "runs", "progress", "enums")


def statistics_command() -> list[str]:
    """OMPL's converter: the console script beside this Python, else its module."""
    exe = Path(sys.executable).with_name("ompl_benchmark_statistics")
    if exe.exists():
        return [str(exe)]
    found = shutil.which("ompl_benchmark_statistics")
    if found:
        return [found]
    return [sys.executable, "-m", "ompl.ompl_benchmark_statistics"]


def build_database(logs: list[Path], db: Path) -> Path:
    """Convert ``logs`` into the database ``db`` (replaced) with ``ompl_benchmark_statistics
    LOG... -d DB``; raises RuntimeError with OMPL's message when it fails."""
    db = Path(db)
    tmp = db.with_name(f".{db.name}.tmp{os.getpid()}")
    if tmp.exists():
        tmp.unlink()
    cmd = [*statistics_command(), *[str(p) for p in logs], "-d", str(tmp)]
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0 or not tmp.exists():
        tail = (res.stderr or res.stdout).strip().splitlines()[-3:]
        if tmp.exists():
            tmp.unlink()
        raise RuntimeError(f"ompl_benchmark_statistics failed ({res.returncode}): {' | '.join(tail)}")
    try:
        clash = column_collisions(tmp)
    except sqlite3.Error as exc:
        clash = [f"unreadable database ({exc})"]
    if clash:
        tmp.unlink()
        raise RuntimeError(f"{db}: experiment and run columns collide ({', '.join(clash)}): Planner Arena would show "
                           "no runs; rename the experiment property")
    os.replace(tmp, db)
    return db


def column_collisions(db: Path) -> list[str]:
    """Experiment-property columns of ``db`` whose name, with spaces and underscores alike
    (as Planner Arena compares them), is also a column of ``runs`` or ``progress``."""
    from planner.bench.ompl_log import EXPERIMENT_COLUMNS

    con = sqlite3.connect(str(db))
    try:
        def cols(table):
            return [r[1] for r in con.execute(f"PRAGMA table_info({table})")]

        norm = lambda c: c.replace(" ", "_").lower()  # noqa: E731
        taken = {norm(c) for c in cols("runs") + cols("progress")}
        return [c for c in cols("experiments") if c not in EXPERIMENT_COLUMNS and norm(c) in taken]
    finally:
        con.close()


def table_counts(db: Path) -> dict[str, int]:
    """Rows per Planner Arena table (-1 where a table is missing)."""
    con = sqlite3.connect(str(db))
    try:
        names = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type='table'")}
        return {t: (con.execute(f"SELECT COUNT(*) FROM {t}").fetchone()[0] if t in names else -1)
                for t in PLANNER_ARENA_TABLES}
    finally:
        con.close()
