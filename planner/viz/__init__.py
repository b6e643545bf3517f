"""Figures (PNG, written atomically with :func:`planner.atomic.save_figure_atomic`), the
interactive viewer (HTML) and animations (MP4, GIF); the one package that draws. The CLI,
the reports and the scripts import these; the modules below take plain values (scenarios,
paths, records) and import nothing above them.

* :mod:`.floor` - floor bounds and obstacles on an axis;
* :mod:`.plan` - a planned path over the floor plan, and its capacity margin;
* :mod:`.trajectory` - an exported trajectory (joints, velocities, tensions, ZMP);
* :mod:`.workspace` - a wrench-feasible workspace map;
* :mod:`.bench` - benchmark box plots, success against budget, solved within a time;
* :mod:`.redundancy` - the redundancy study's time sets, Pareto front, efficiency maps;
* :mod:`.tda_study` - the TDA study's tensions and margins along a trajectory;
* :mod:`.scene` - the scene of a path or trajectory as plain numbers, thinned for display;
* :mod:`.viewer` - the self-contained 3-D viewer page (three.js from ``assets/``);
* :mod:`.animate` - the scene rendered frame by frame to MP4 or GIF.
"""

from __future__ import annotations


def pyplot():
    """``matplotlib.pyplot`` on the non-interactive Agg backend (figures are files here)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt
