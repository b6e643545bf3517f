"""The lock file and the package metadata agree: every dependency of pyproject.toml (the
package's and every extra's) is pinned exactly in constraints.txt, within its range; the
environment the tests run in has the pinned versions; both README commands and .ci/run
install with the lock."""

from __future__ import annotations

import re
import tomllib
from importlib import metadata
from pathlib import Path

from packaging.requirements import Requirement
from packaging.utils import canonicalize_name
from packaging.version import Version

ROOT = Path(__file__).resolve().parents[2]


def locked() -> dict[str, Version]:
    pins: dict[str, Version] = {}
    for k, line in enumerate((ROOT / "constraints.txt").read_text().splitlines(), 1):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        m = re.fullmatch(r"([A-Za-z0-9._-]+)==([^\s;]+)", line)
        assert m, f"constraints.txt:{k}: not an exact pin: {line!r}"
        name = canonicalize_name(m[1])
        assert name not in pins, f"constraints.txt:{k}: {name} pinned twice"
        pins[name] = Version(m[2])
    return pins


def requirements() -> list[Requirement]:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    reqs = [Requirement(r) for r in project["dependencies"]]
    for extra in project.get("optional-dependencies", {}).values():
        reqs += [Requirement(r) for r in extra]
    return reqs


def test_every_dependency_is_pinned_within_its_range():
    pins = locked()
    for req in requirements():
        name = canonicalize_name(req.name)
        assert name in pins, f"{req.name} (pyproject.toml) is not pinned in constraints.txt"
        assert req.specifier.contains(pins[name], prereleases=True), \
            f"constraints.txt pins {name}=={pins[name]}, outside pyproject.toml's {req}"


def test_every_dependency_has_an_upper_bound():
    for req in requirements():
        assert any(s.operator in ("<", "<=", "==", "~=") for s in req.specifier), \
            f"{req} (pyproject.toml) has no upper bound"


def test_the_installed_versions_are_the_pinned_ones():
    """The suite runs with the lock (the README's test command installs with it)."""
    drift = []
    for name, version in locked().items():
        try:
            got = Version(metadata.version(name))
        except metadata.PackageNotFoundError:
            continue  # a platform-specific pin not needed here
        if got != version:
            drift.append(f"{name}: installed {got}, locked {version}")
    assert not drift, "installed without constraints.txt? " + "; ".join(drift)


def test_readme_commands_and_ci_use_the_lock():
    readme = (ROOT / "README.md").read_text()
    commands = re.findall(r"^python3\.11 -m venv .*$", readme, flags=re.M)
    assert len(commands) == 2, commands
    for cmd in commands:
        assert "-c constraints.txt" in cmd, cmd
    ci = (ROOT / ".ci" / "run").read_text()
    assert commands[1] in ci, "the .ci/run command is not the README's test command"
