"""Where the shipped robot, scenario and job files are.

An installed wheel carries them as package data, ``planner/environments/{robots,scenarios,
jobs}/*.toml`` (``setup.py`` maps the repository's top-level ``environments/`` there); a
checkout or an editable install reads the repository's ``environments/`` itself. Both keep
the same tree, so the relative paths inside the files (``robot = "../robots/mopick.toml"``)
hold in either.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path


def environments_dir() -> Path:
    """The directory holding ``robots/``, ``scenarios/`` and ``jobs/``."""
    packaged = resources.files("planner") / "environments"
    if packaged.is_dir():
        return Path(str(packaged))
    return Path(__file__).resolve().parents[1] / "environments"


ENVIRONMENTS_DIR = environments_dir()
ROBOTS_DIR = ENVIRONMENTS_DIR / "robots"
SCENARIOS_DIR = ENVIRONMENTS_DIR / "scenarios"
JOBS_DIR = ENVIRONMENTS_DIR / "jobs"
