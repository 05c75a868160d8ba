"""attitude_rl: fault-tolerant spacecraft attitude control with deep reinforcement learning.

The package is laid out as the data flow: ``config`` (scenario schema) -> ``dynamics`` (truth model)
-> ``control`` (classical flight software) -> ``experiments`` (closed-loop runs) -> ``analysis``
(metrics, plots); ``backends`` holds the optional Basilisk twin used for cross-validation.
"""

from attitude_rl.config import Scenario, ScenarioError, load_scenario

__all__ = ["Scenario", "ScenarioError", "load_scenario"]
__version__ = "0.1.0"
