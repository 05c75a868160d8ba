"""Closed-loop runs: a scenario and a controller in, a :class:`Trajectory` out."""

from attitude_rl.experiments.simulate import run_closed_loop
from attitude_rl.experiments.trajectory import Trajectory

__all__ = ["Trajectory", "run_closed_loop"]
