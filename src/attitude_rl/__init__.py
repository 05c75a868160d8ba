"""attitude_rl: fault-tolerant spacecraft attitude control with deep reinforcement learning.

The package is laid out as the data flow: ``config`` (scenario schema) -> ``dynamics`` (truth model)
-> ``control`` (classical flight software) -> ``experiments`` (closed-loop runs) -> ``analysis``
(metrics, plots); ``backends`` holds the optional Basilisk twin used for cross-validation.
"""

import os

# numba must never swap in Intel's SVML for the C library's math (other last bits on other machines)
os.environ.setdefault("NUMBA_DISABLE_INTEL_SVML", "1")

from attitude_rl.config import Scenario, ScenarioError, load_scenario  # noqa: E402

__all__ = ["ENV_IDS", "Scenario", "ScenarioError", "load_scenario", "register_envs"]
__version__ = "0.1.0"

# Gymnasium ids: registered on ``import attitude_rl`` by string entry points (nothing heavy is imported until
# ``gym.make``). No TimeLimit: an env truncates its own episodes at their length (``env.episode.steps``, derived
# from the scenario's vehicle, or the scenario's duration in ``eval`` mode), whatever scenario it is made with
ENV_IDS = {"attitude_rl/RWFault-v0": "attitude_rl.envs.attitude_env:AttitudeEnv",
           "attitude_rl/RWFaultGoal-v0": "attitude_rl.envs.goal_env:AttitudeGoalEnv"}


def register_envs() -> None:
    from gymnasium.envs.registration import register, registry

    for env_id, entry in ENV_IDS.items():
        if env_id not in registry:
            register(id=env_id, entry_point=entry)


register_envs()
