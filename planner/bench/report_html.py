"""A benchmark's ``report.html``: its summary (the text and the table of ``summary.md``) and
its figures (``figures/*.png``, linked relative to the report, each with a caption), one
page to open from disk."""

from __future__ import annotations

import html
import os
from pathlib import Path

from planner.atomic import write_text_atomic

#: what each figure shows, by file name
CAPTIONS = {
    "time.png": "Planning time of the successful runs per planner (box plots; log scale), per scenario and budget.",
    "length_platform.png": "Platform path length [m] of the successful runs.",
    "length_bases.png": "Summed path length of the bases [m] of the successful runs.",
    "margin.png": "Least capacity margin along each successful run's path [N].",
    "success_vs_budget.png": "Success rate [%] at each time budget, per planner and scenario.",
    "solved_within.png": "Runs solved within a planning time t [%] at the largest budget.",
}


def _inline(text: str) -> str:
    """Markdown inline code (`x`) as <code>, the rest escaped."""
    parts = text.split("`")
    return "".join(f"<code>{html.escape(p)}</code>" if k % 2 else html.escape(p) for k, p in enumerate(parts))


def _markdown_blocks(md: str) -> str:
    """The summary's markdown (headings, paragraphs, pipe tables) as HTML."""
    out, table = [], []

    def flush():
        if table:
            head, *body = [r for r in table if not set(r.replace("|", "").strip()) <= set("-: ")]
            cells = lambda r: [c.strip() for c in r.strip().strip("|").split("|")]  # noqa: E731
            out.append("<table><thead><tr>" + "".join(f"<th>{_inline(c)}</th>" for c in cells(head)) + "</tr></thead><tbody>"
                       + "".join("<tr>" + "".join(f"<td>{_inline(c)}</td>" for c in cells(r)) + "</tr>" for r in body)
                       + "</tbody></table>")
            table.clear()
    for line in md.splitlines():
        if line.startswith("|"):
            table.append(line)
            continue
        flush()
        if line.startswith("#"):
            level = min(len(line) - len(line.lstrip("#")), 4)
            out.append(f"<h{level}>{_inline(line.lstrip('#').strip())}</h{level}>")
        elif line.strip():
            out.append(f"<p>{_inline(line)}</p>")
    flush()
    return "\n".join(out)


def report_html(out: Path, summary_md: str, figures: list) -> str:
    """The page: the summary, then each figure with its caption (paths relative to ``out``)."""
    figs = []
    for f in figures:
        rel = os.path.relpath(f, out)
        name = Path(f).name
        cap = CAPTIONS.get(name, name)
        figs.append(f'<figure><a href="{html.escape(rel)}"><img src="{html.escape(rel)}" alt="{html.escape(cap)}"></a>'
                    f"<figcaption>{html.escape(cap)} (<code>{html.escape(rel)}</code>)</figcaption></figure>")
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>Benchmark report</title>
<style>
body {{ font: 14px/1.45 system-ui, sans-serif; margin: 1.5em; color: #222; max-width: 1400px; }}
table {{ border-collapse: collapse; font-size: 12px; }} th, td {{ border: 1px solid #ccc; padding: 3px 6px; }}
th {{ background: #f2f2f2; }} td {{ font-variant-numeric: tabular-nums; }}
figure {{ margin: 1em 0; }} figure img {{ max-width: 100%; border: 1px solid #ddd; }}
figcaption {{ color: #444; font-size: 13px; }}
</style></head><body>
{_markdown_blocks(summary_md)}
<h2>Figures</h2>
{chr(10).join(figs) or "<p>No figures.</p>"}
</body></html>
"""


def write_report_html(out, summary_md: str, figures: list) -> Path:
    """Write ``out/report.html`` (:func:`report_html`)."""
    out = Path(out)
    target = out / "report.html"
    write_text_atomic(target, report_html(out, summary_md, figures))
    return target
