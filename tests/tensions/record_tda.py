"""Record the compiled TDA's answers on a fixed set of cases (``tests/tensions/data/
tda_recorded.json.gz``), so that later versions of the kernel can be checked against the
answers of the version that recorded them (tests/tensions/test_recorded.py).

    PYTHONPATH=. python tests/tensions/record_tda.py

Cases: random robots of every platform model with r = 0, 1, 2 (``conftest.make_case``,
plain and friendly, seeds 0..SEEDS-1; their configuration, a moved one, a heavier
payload and, for point robots with r = 0, the platform on a cable's exit: rank deficient) and the three robots of the thesis study along their test trajectories, each
with and without the base rows. Recorded per case: the exception raised (rank deficient) or the
feasibility, method, degeneracy, conflicts and tensions. Recorded at 849b4f2 (issue 18's
starting point)."""

from __future__ import annotations

import gzip
import json
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

SEEDS = 15
SAMPLES = 80


def cases():
    """(label, robot, pose, bases, payload, external) of every recorded case."""
    from conftest import MODELS, make_case

    from planner.studies.tda_study import thesis_cases

    for model in MODELS:
        for r in (0, 1, 2):
            for seed in range(SEEDS):
                for friendly in (False, True):
                    c = make_case(model, r, seed, friendly=friendly)
                    pose = np.asarray(c.config.platform, dtype=float)
                    bases = np.asarray(c.config.bases, dtype=float)
                    ext = None if c.external is None else np.asarray(c.external, dtype=float)
                    rng = np.random.default_rng([seed, r, 7])
                    lab = {"model": model, "r": r, "seed": seed, "friendly": friendly}
                    yield {**lab, "variant": "as drawn"}, c.robot, pose, bases, 0.0, ext
                    moved = pose + rng.normal(0.0, 0.05, pose.shape)
                    yield {**lab, "variant": "moved"}, c.robot, moved, bases, 0.0, ext
                    yield {**lab, "variant": "payload"}, c.robot, pose, bases, float(rng.uniform(0.5, 5.0)), ext
                    if r == 0 and model in ("point2", "point3"):
                        # the platform's anchor on a cable's exit point: a zero column, rank < n
                        from planner.statics.geometry import cable_geometry

                        a = cable_geometry(c.robot.arrays, pose, bases)[0][0] - c.robot.arrays.anchor_local[0]
                        at = a[[0, 2]] if model == "point2" else a
                        yield {**lab, "variant": "at an exit"}, c.robot, at, bases, 0.0, ext
    for case in thesis_cases():
        for k, t in enumerate(np.linspace(0.0, case.duration, SAMPLES)):
            yield ({"thesis": case.key, "k": k}, case.robot, np.asarray(case.pose(t), dtype=float),
                   np.asarray(case.bases, dtype=float), float(case.payload(t)), None)


def answer(robot, pose, bases, payload, external, base_conditions):
    from planner.errors import RankDeficientError
    from planner.model.config import Configuration
    from planner.tensions import tension_distribution

    try:
        td = tension_distribution(robot, Configuration(pose, bases), payload, external, base_conditions)
    except (RankDeficientError, ZeroDivisionError) as exc:
        # 849b4f2's kernel divided by an exact zero pivot on some rank-deficient W
        # (ZeroDivisionError) where the general path raises RankDeficientError
        return {"raised": type(exc).__name__}
    return {"raised": None, "feasible": bool(td.feasible), "method": td.method,
            "degenerate": bool(td.degenerate), "conflicts": list(td.conflicts),
            "tensions": None if td.tensions is None else [float(x) for x in td.tensions]}


def main() -> None:
    rows = []
    for label, robot, pose, bases, payload, ext in cases():
        for bc in (True, False):
            rows.append({"case": label, "base_conditions": bc, "pose": pose.tolist(), "bases": bases.tolist(),
                         "payload": payload, "external": None if ext is None else ext.tolist(),
                         "answer": answer(robot, pose, bases, payload, ext, bc)})
    raised = sum(1 for r in rows if r["answer"]["raised"])
    out = HERE / "data" / "tda_recorded.json.gz"
    text = json.dumps({"recorded_at": "849b4f2", "cases": rows}, separators=(",", ":")) + "\n"
    out.write_bytes(gzip.compress(text.encode(), mtime=0))
    feas = sum(1 for r in rows if r["answer"].get("feasible"))
    print(f"{len(rows)} cases ({feas} feasible, {raised} raised) -> {out}")


if __name__ == "__main__":
    main()
