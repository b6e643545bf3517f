"""Committed results name no machine's paths (a home, a temporary directory, a checkout
location): shipped files appear as environments/<kind>/<file>, temporary outputs as <tmp>."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
MACHINE_PATH = re.compile(r"(?<![\w.])/(home|root|tmp|work|Users|private|var/folders)/")
TEXT = {".md", ".json", ".csv", ".txt", ".log", ".yaml", ".toml"}


def committed_results() -> list[Path]:
    out = subprocess.run(["git", "ls-files", "results"], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    return [ROOT / f for f in out.split()]


def test_no_machine_paths_in_committed_results():
    files = committed_results()
    assert files, "no committed results found (is this a git checkout?)"
    bad = []
    for f in files:
        if f.suffix in TEXT and f.is_file():
            m = MACHINE_PATH.search(f.read_text(errors="replace"))
            if m:
                bad.append(f"{f.relative_to(ROOT)}: ...{f.read_text(errors='replace')[max(0, m.start() - 40):m.end() + 40]}...")
    assert not bad, "\n".join(bad[:10])
