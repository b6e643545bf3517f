"""Every benchmark and reproduction script under scripts/ starts: ``--help`` imports all it
needs and prints its usage (a renamed module must not break a script unnoticed)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

SCRIPTS = sorted((Path(__file__).resolve().parents[2] / "scripts").glob("*.py"))


def test_there_are_scripts():
    assert len(SCRIPTS) >= 10


@pytest.mark.parametrize("script", SCRIPTS, ids=[s.name for s in SCRIPTS])
def test_script_help(script):
    r = subprocess.run([sys.executable, str(script), "--help"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "usage" in r.stdout.lower(), r.stdout[:500]


@pytest.mark.parametrize("script", SCRIPTS, ids=[s.name for s in SCRIPTS])
def test_script_imports_of_the_package_resolve(script):
    """Imports of ``planner`` modules anywhere in the script (also those inside functions,
    which --help does not reach) name modules and attributes that exist."""
    import ast
    import importlib

    tree = ast.parse(script.read_text(), filename=str(script))
    checked = 0
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] == "planner":
            mod = importlib.import_module(node.module)
            for alias in node.names:
                ok = hasattr(mod, alias.name) or importlib.util.find_spec(f"{node.module}.{alias.name}") is not None
                assert ok, f"{script.name}: from {node.module} import {alias.name}"
                checked += 1
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] == "planner":
                    importlib.import_module(alias.name)
                    checked += 1
    assert checked > 0, f"{script.name} imports nothing from planner"
