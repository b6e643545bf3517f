"""Export of timed trajectories: CSV, JSON and ROS ``trajectory_msgs/JointTrajectory`` YAML
(:mod:`.writers`, column layout in :mod:`.table`), read back by :mod:`.reader`; figures in
:mod:`planner.viz.trajectory`; all files written atomically (:mod:`planner.atomic`)."""

from planner.exporters.reader import ExportedTrajectory, load_trajectory
from planner.exporters.writers import csv_text, json_text, ros_yaml_text, write_all

__all__ = ["ExportedTrajectory", "load_trajectory", "csv_text", "json_text", "ros_yaml_text", "write_all"]
