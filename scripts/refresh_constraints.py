"""Refresh constraints.txt, the lock file both README commands install with.

Creates a fresh virtual environment in a temporary directory, installs the project with
every extra (``.[test,cluster]``) at the newest releases ``pyproject.toml`` allows (the
constraints are not used), and writes the exact versions it got to ``constraints.txt``
(atomically; the project itself is left out). Then run the test suite with the new file
(the README's test command) before committing it; tests/project/test_constraints.py
checks that the lock and pyproject.toml agree.

Usage: python scripts/refresh_constraints.py [--python python3.11] [--out constraints.txt]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

HEADER = """\
# Exact versions the test suite passed with (Python 3.11, Linux x86_64), used by both
# README commands as `pip install -c constraints.txt ...`. pyproject.toml keeps the ranges
# a user's own installation may take. Regenerate with
#   python scripts/refresh_constraints.py
# then run the README's test command before committing; tests/project/test_constraints.py
# checks that every dependency is pinned here within its pyproject.toml range.
"""


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--python", default="python3.11", help="interpreter for the fresh environment")
    ap.add_argument("--out", type=Path, default=ROOT / "constraints.txt")
    args = ap.parse_args(argv)
    from planner.atomic import write_text_atomic

    with tempfile.TemporaryDirectory() as tmp:
        venv = Path(tmp) / "venv"
        subprocess.run([args.python, "-m", "venv", str(venv)], check=True)
        pip = [str(venv / "bin" / "python"), "-m", "pip"]
        print("installing .[test,cluster] at the newest allowed releases ...", file=sys.stderr)
        subprocess.run([*pip, "install", "-q", f"{ROOT}[test,cluster]"], check=True)
        frozen = subprocess.run([*pip, "freeze", "--all"], check=True, capture_output=True, text=True).stdout
    keep = [line for line in frozen.splitlines()
            if "==" in line and not line.lower().startswith(("mcdpr-planner==", "mcdpr_planner==", "pip==",
                                                              "setuptools==", "wheel=="))]
    write_text_atomic(args.out, HEADER + "\n".join(sorted(keep, key=str.lower)) + "\n")
    print(f"wrote {args.out} ({len(keep)} packages)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
