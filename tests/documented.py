"""The field names a documentation page gives an output file: the first column of a
Markdown table (`` | `name` | ... ``), so a test can compare them with a written file both
ways and documentation that drifts from the writers fails."""

from __future__ import annotations

import re
from pathlib import Path

DOCS = Path(__file__).resolve().parents[1] / "docs"


def documented_fields(intro: str, page: str = "formats.md") -> set[str]:
    """First-column names of the first table after the paragraph holding ``intro`` in
    ``docs/<page>``."""
    text = (DOCS / page).read_text(encoding="utf-8")
    assert text.count(intro) == 1, f"{intro!r} should occur once in docs/{page}"
    start = text.index(intro)
    block = text[start:].split("\n\n", 2)[1]
    assert block.startswith("|"), f"no table right after {intro!r} in docs/{page}"
    rows = re.findall(r"^\| `([^`]+)` \|", block, flags=re.M)
    assert rows, intro
    assert len(rows) == len(set(rows)), f"a field is documented twice after {intro!r}"
    return set(rows)
