"""Metrics, plots and reports of closed-loop trajectories."""

from attitude_rl.analysis.metrics import PointingSummary, summarize

__all__ = ["PointingSummary", "summarize"]
