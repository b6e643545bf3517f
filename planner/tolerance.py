"""One definition of the check resolution and of each limit's tolerance, shared by the
planners' checks (:mod:`planner.planning.validity`), the timing's validation
(:mod:`planner.timing.geometric`) and the verifier (:mod:`planner.verification`).

Every check compares against the same limits (cable lengths, ``margin_min``, ``d_min``,
collisions with obstacles). The planners accept a value only when it is within the limit
(no tolerance); the timing validates with the same comparison every :data:`RESOLUTION`;
the verifier allows the round-off tolerances below. So what a planner accepts the timing
accepts, and what the timing accepts the verifier accepts, up to what changes between
samples :data:`RESOLUTION` apart.
"""

#: spacing [m] of the fine checks: the timing validates every RESOLUTION of the largest
#: displacement of any moving part, and the planners re-check an edge at this spacing where
#: its margin comes near ``margin_min`` (see :data:`REFINE_SLOPE`)
RESOLUTION = 0.005
#: an edge whose sampled capacity margin comes within ``REFINE_SLOPE * t_max * step`` of
#: ``margin_min`` (t_max the largest cable tension limit [N], step the sample spacing [m])
#: is re-checked every RESOLUTION: margins were seen to fall by up to about 0.6 t_max per
#: metre between samples (MoPICK, 9.5 N/m with t_max 15 N)
REFINE_SLOPE = 1.0
#: round-off allowed by the verifier [m] on cable lengths and distances
LENGTH_TOL = 1e-9
#: round-off allowed by the verifier on the capacity margin [N]
MARGIN_TOL = 1e-9
