"""Gymnasium environments of the paper's MDP: plain, goal-conditioned (HER) and vectorised.

Registered ids: ``attitude_rl/RWFault-v0`` (:class:`AttitudeEnv`) and ``attitude_rl/RWFaultGoal-v0``
(:class:`AttitudeGoalEnv`), both with the paper's 100-step training trajectories.
"""

from gymnasium.envs.registration import register, registry

from attitude_rl.envs.attitude_env import AttitudeEnv
from attitude_rl.envs.goal_env import AttitudeGoalEnv
from attitude_rl.envs.redistribution import apply_redistribution, redistribution_weights
from attitude_rl.envs.vec_env import AttitudeVecEnv, make_vec

__all__ = ["AttitudeEnv", "AttitudeGoalEnv", "AttitudeVecEnv", "apply_redistribution", "make_vec",
           "redistribution_weights"]

for _id, _entry in (("attitude_rl/RWFault-v0", "attitude_rl.envs.attitude_env:AttitudeEnv"),
                    ("attitude_rl/RWFaultGoal-v0", "attitude_rl.envs.goal_env:AttitudeGoalEnv")):
    if _id not in registry:
        register(id=_id, entry_point=_entry, max_episode_steps=100)
