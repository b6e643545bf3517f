"""Warehouse task jobs: job files, and running them (plan, time, verify, export)."""

from planner.jobs.loader import load_job
from planner.jobs.runner import run_job

__all__ = ["load_job", "run_job"]
