"""Where the shipped robot, scenario and job files are.

An installed wheel carries them as package data, ``planner/environments/{robots,scenarios,
jobs}/*.toml`` (``setup.py`` maps the repository's top-level ``environments/`` there); a
checkout or an editable install reads the repository's ``environments/`` itself. Both keep
the same tree, so the relative paths inside the files (``robot = "../robots/mopick.toml"``)
hold in either.
"""

from __future__ import annotations

import os
from importlib import resources
from pathlib import Path


def environments_dir() -> Path:
    """The directory holding ``robots/``, ``scenarios/`` and ``jobs/``."""
    packaged = resources.files("planner") / "environments"
    if packaged.is_dir():
        return Path(str(packaged)).resolve()
    return Path(__file__).resolve().parents[1] / "environments"


ENVIRONMENTS_DIR = environments_dir()
ROBOTS_DIR = ENVIRONMENTS_DIR / "robots"
SCENARIOS_DIR = ENVIRONMENTS_DIR / "scenarios"
JOBS_DIR = ENVIRONMENTS_DIR / "jobs"


def display_path(path: str | Path) -> str:
    """How a file is named in messages and records: a shipped file as
    ``environments/<kind>/<file>`` (the same on every machine, and the repository path of
    the file), any other path as given."""
    try:
        rel = Path(os.path.normpath(Path(path).absolute())).relative_to(ENVIRONMENTS_DIR)
    except ValueError:
        return str(path)
    return f"environments/{rel.as_posix()}"


def shipped_path(name: str) -> Path | None:
    """The shipped file a :func:`display_path` name ``environments/<kind>/<file>`` stands
    for, None for any other name."""
    prefix = "environments/"
    if not str(name).startswith(prefix):
        return None
    p = ENVIRONMENTS_DIR / str(name)[len(prefix):]
    return p if p.is_file() else None
