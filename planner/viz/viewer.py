"""The interactive 3-D viewer: one self-contained HTML file (no network access when opened:
three.js, the viewer's script and style and the scene's numbers are all inlined) of a
planned path or an exported trajectory (scene: :mod:`planner.viz.scene`).

three.js (r187, MIT licence, ``assets/three.LICENSE``) is vendored from the npm registry as
one minified script with its OrbitControls (``assets/three.min.js``, built by
``scripts/vendor_three.sh``); see docs/viewer.md for why three.js and not plotly.
"""

from __future__ import annotations

import html
import json
import re
from importlib import resources
from pathlib import Path

from planner.atomic import write_text_atomic

#: playback speeds offered, the first the default
SPEEDS = (1.0, 0.25, 0.5, 2.0, 5.0, 10.0, 30.0)


def asset(name: str) -> str:
    """The text of ``planner/viz/assets/<name>`` (package data)."""
    return resources.files("planner.viz").joinpath("assets", name).read_text(encoding="utf-8")


def _json_in_script(doc: dict) -> str:
    """``doc`` as JSON safe inside a <script> element: every ``<`` (only ever inside JSON
    strings) written ``\\u003c``, so no ``</script>`` or ``<!--`` in a name can end it."""
    return json.dumps(doc, separators=(",", ":"), allow_nan=False).replace("<", "\\u003c")


def playback_speed(duration: float, longest: float = 60.0) -> float:
    """The default playback speed: 1x, or the least offered speed that plays ``duration``
    (s of the time axis) within ``longest`` seconds."""
    for s in sorted(SPEEDS):
        if s >= 1.0 and duration / s <= longest:
            return s
    return max(SPEEDS)


def viewer_html(scene: dict) -> str:
    """The viewer page of ``scene`` (:func:`planner.viz.scene.build_scene`) as one string."""
    default_speed = playback_speed(float(scene.get("duration", 0.0)))
    speeds = sorted(set(SPEEDS) | {default_speed})
    options = "".join(f'<option value="{s:g}"{" selected" if s == default_speed else ""}>{s:g}x</option>'
                      for s in speeds)
    parts = {"TITLE": html.escape(scene.get("title", "mcdpr view")), "CSS": asset("viewer.css"), "SPEEDS": options,
             "SCENE": _json_in_script(scene),
             "THREE": asset("three.min.js"), "VIEWER": asset("viewer.js")}
    # one pass: the inserted texts (three.js among them) are never scanned for placeholders
    out = re.sub(r"\{\{(TITLE|CSS|SPEEDS|SCENE|THREE|VIEWER)\}\}", lambda mt: parts[mt.group(1)], asset("viewer.html"))
    return out


def write_viewer(scene: dict, target: str | Path) -> Path:
    """Write the viewer page of ``scene`` to ``target`` (atomically); returns the path."""
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    write_text_atomic(target, viewer_html(scene))
    return target
