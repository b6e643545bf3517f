"""CI draws the same hypothesis cases on every run (the "ci" profile, chosen when CI is
set), a developer's run draws new ones, and a failing draw prints its reproduce blob."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

TESTS = Path(__file__).resolve().parents[1]

PROBE = r"""
import json, sys
sys.path.insert(0, sys.argv[1])
import conftest  # selects the profile
from hypothesis import given, settings, strategies as st
drawn = []
@given(st.integers(0, 2**62))
@settings(max_examples=30)
def probe(x):
    drawn.append(x)
probe()
s = settings.default
print(json.dumps({"profile": conftest.HYPOTHESIS_PROFILE, "derandomize": s.derandomize,
                  "print_blob": s.print_blob, "drawn": drawn}))
"""


def run_probe(**env) -> dict:
    base = {k: v for k, v in os.environ.items() if k not in ("CI", "HYPOTHESIS_PROFILE")}
    r = subprocess.run([sys.executable, "-c", PROBE, str(TESTS)], env={**base, **env},
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr[-3000:]
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_ci_is_derandomized_and_repeats_its_draws():
    a, b = run_probe(CI="true"), run_probe(CI="true")
    assert a["profile"] == "ci" and a["derandomize"] and a["print_blob"]
    assert a["drawn"] == b["drawn"]


def test_developer_runs_draw_new_cases():
    a, b = run_probe(), run_probe()
    assert a["profile"] == "dev" and not a["derandomize"] and a["print_blob"]
    assert a["drawn"] != b["drawn"]


def test_profile_can_be_chosen():
    assert run_probe(CI="true", HYPOTHESIS_PROFILE="thorough")["profile"] == "thorough"
