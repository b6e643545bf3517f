"""Direct transcription planner (thesis 6.4) with CasADi and IPOPT.

Modules, one job each:

* :mod:`.settings` - the scenario's ``[transcription]`` table resolved with defaults, and
  the check that the robot is supported (point3 platform, one cable per base);
* :mod:`.tables` - constant tables: tension-interval rows per cable, facet pairs, the
  required wrench set of every step;
* :mod:`.margin` - the exact, smooth epigraph of the capacity margin;
* :mod:`.clearance` - exact separating-plane clearance and base-distance rows over the
  straight motion between consecutive steps (not only at the steps);
* :mod:`.problem` - the NLP (SX + ``nlpsol``/IPOPT) and its build cache;
* :mod:`.derivatives` - its exact sparse derivatives, assembled from those of its parts
  (one step's rows, one clearance pair's rows) differentiated once each;
* :mod:`.initial` - straight-line guesses and warm starts from any path;
* :mod:`.route` - the floor-routed guess and the choice between it and the straight lines
  (a departure from the thesis: ``guess="straight"`` keeps the thesis' guess alone);
* :mod:`.accept` - accepting IPOPT's last iterate when it stops without success, with
  ``dt`` raised to meet the speed limits and every other limit checked again (a departure:
  ``accept_iterate=False`` turns it off);
* :mod:`.check` - the independent check of a solution (numpy, shapely, the fast margin
  evaluator, and the validity checker on every state and every edge);
* :mod:`.profile` - clamped cubic spline motion profiles (6.4.1.2);
* :mod:`.planner` - :func:`plan_transcription`.
"""

from planner.planning.transcription.initial import default_initial, initial_from_path
from planner.planning.transcription.planner import plan_transcription
from planner.planning.transcription.profile import motion_profile, path_profile

__all__ = ["plan_transcription", "initial_from_path", "default_initial", "motion_profile", "path_profile"]
