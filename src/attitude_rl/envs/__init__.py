"""Gymnasium environments of the paper's MDP: plain, goal-conditioned (HER) and vectorised.

Registered ids (on ``import attitude_rl``, :data:`attitude_rl.ENV_IDS`): ``attitude_rl/RWFault-v0``
(:class:`AttitudeEnv`) and ``attitude_rl/RWFaultGoal-v0`` (:class:`AttitudeGoalEnv`), both with the paper's
100-step training trajectories.
"""

from attitude_rl.control.redistribution import apply_redistribution, redistribution_weights
from attitude_rl.envs.attitude_env import AttitudeEnv
from attitude_rl.envs.goal_env import AttitudeGoalEnv
from attitude_rl.envs.vec_env import AttitudeVecEnv, make_vec

__all__ = ["AttitudeEnv", "AttitudeGoalEnv", "AttitudeVecEnv", "apply_redistribution", "make_vec",
           "redistribution_weights"]
