"""Planning with one degree of kinematic redundancy (thesis 6.2, FASTKIT task mode).

The moving base's position rho_2 is scheduled along a two-segment pick-and-place path; the
bi-objective problem of Eq. 6.10 (total time t_1 + t_2 against the mass-weighted mean
capacity margin f_2) is solved over a grid of segment times, with the best schedule for each
pair from a dynamic programme over rho_2. Modules: :mod:`task` (the problem and its path),
:mod:`cells` (per-point constraints, batched), :mod:`schedule` (the DP), :mod:`study` (the
time grid and the Pareto set), :mod:`pareto`, :mod:`verify` (independent checks),
:mod:`maps` (efficiency maps), :mod:`planner.viz.redundancy` (figures), :mod:`report`.
"""

from planner.redundancy.maps import EfficiencyMap, efficiency_map
from planner.redundancy.pareto import dominates, non_dominated, pick_spread
from planner.redundancy.schedule import best_schedule
from planner.redundancy.study import RedundancyResult, solve, time_grid
from planner.redundancy.task import RedundancyTask, task_from_scenario
from planner.redundancy.verify import ScheduleCheck, check_schedule

__all__ = [
    "EfficiencyMap", "RedundancyResult", "RedundancyTask", "ScheduleCheck", "best_schedule",
    "check_schedule", "dominates", "efficiency_map", "non_dominated", "pick_spread", "solve",
    "task_from_scenario", "time_grid",
]
