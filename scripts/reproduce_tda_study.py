"""Regenerate the thesis' TDA study (3.4): results/tda_study/*.png, summary.json, summary.md.

Usage: python scripts/reproduce_tda_study.py [--samples N] [--out DIR]
(the same as ``mcdpr study tda``).
"""

from __future__ import annotations

import sys

from planner.cli.main import main

if __name__ == "__main__":
    raise SystemExit(main(["study", "tda", *sys.argv[1:]]))
