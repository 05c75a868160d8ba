"""Goal-conditioned version of the task for Hindsight Experience Replay (SB3 ``HerReplayBuffer``)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from attitude_rl.config.loading import resolve_scenario
from attitude_rl.envs.rewards import compute_reward
from attitude_rl.envs.spaces import error_angle_deg, mrp_sub_batch, refuse_reset_options
from attitude_rl.envs.task import AttitudeTask
from attitude_rl.policy.observation import OBS_CLIP, OMEGA_BOUND

GOAL_DIM = 9  # [sigma_BN at the step start (3), sigma_BN now (3), omega_BN_B now (3)]


def goal_spaces(task: AttitudeTask) -> tuple[spaces.Dict, spaces.Box]:
    """The goal env's observation and action spaces for ``task``."""
    obs_dim = task.obs_dim - 3  # the attitude error is not part of `observation`
    goal_low = np.array([-1.0] * 6 + [-OMEGA_BOUND] * 3, np.float32)
    goal = spaces.Box(goal_low, -goal_low, dtype=np.float32)
    return (spaces.Dict({"observation": spaces.Box(-OBS_CLIP, OBS_CLIP, (obs_dim,), np.float32),
                         "achieved_goal": goal, "desired_goal": goal}),
            spaces.Box(-1.0, 1.0, (task.n_wheels,), np.float32))


def goal_observation(task: AttitudeTask, sigma_prev: np.ndarray) -> dict:
    """Rows ``{observation, achieved_goal, desired_goal}`` (n, ...) of every spacecraft of ``task``."""
    n = task.n
    m = task.measurement  # what flight software sees (the policy's goal, as in flight)
    achieved = np.concatenate([sigma_prev, m.sigma_BN, np.clip(m.omega_BN_B, -OMEGA_BOUND, OMEGA_BOUND)], axis=1)
    desired = np.concatenate([task.sigma_RN, task.sigma_RN, np.zeros((n, 3))], axis=1)
    return {"observation": task.observation()[:, 3:], "achieved_goal": achieved.astype(np.float32),
            "desired_goal": desired.astype(np.float32)}


class GoalReward:
    """The goal env's reward for any (batch of) achieved / desired goals: exactly the step reward."""

    def __init__(self, reward_cfg, termination=None):
        self.cfg = reward_cfg
        self.termination = termination

    def terms(self, achieved_goal, desired_goal, effort=None):
        ach = np.asarray(achieved_goal, float)
        target = np.asarray(desired_goal, float)[..., 3:6]
        e_prev = error_angle_deg(mrp_sub_batch(ach[..., 0:3], target))
        e = error_angle_deg(mrp_sub_batch(ach[..., 3:6], target))
        rate_deg_s = np.degrees(np.linalg.norm(ach[..., 6:9], axis=-1))
        reward, terms = compute_reward(e_prev, e, rate_deg_s, None, self.cfg, self.termination)
        if self.cfg.kind == "fine_pointing":  # the goal-free effort term, as the step computed it
            terms["r_effort"] = np.broadcast_to(np.asarray(effort, float), np.shape(e)).copy()
            reward = terms["r_point"] + terms["r_rate"] + terms["r_effort"] + terms["r_alive"]
        return reward, terms

    @staticmethod
    def effort(info) -> np.ndarray | float:
        infos = [info] if isinstance(info, dict) else list(np.ravel(info))
        try:
            eff = np.array([float(i["r_effort"]) for i in infos])
        except KeyError:
            raise ValueError("the fine_pointing reward needs info['r_effort'] of each transition; with SB3's "
                             "HerReplayBuffer set replay_buffer_kwargs copy_info_dict=True") from None
        return eff[0] if isinstance(info, dict) else eff.reshape(np.shape(info))

    def __call__(self, achieved_goal, desired_goal, info):
        effort = self.effort(info) if self.cfg.kind == "fine_pointing" else None
        return self.terms(achieved_goal, desired_goal, effort)[0]


class AttitudeGoalEnv(gym.Env):
    """## Description
    :class:`~attitude_rl.envs.AttitudeEnv` with a Dict observation ``{observation, achieved_goal,
    desired_goal}``; the goal is an inertial attitude ``sigma_RN``.

    ## Observation Space
    - ``observation``: ``[omega_BN_B, *features]`` scaled; nothing computed from the desired goal (no attitude
      error), so a relabelled transition stays a true transition.
    - ``achieved_goal``: ``[sigma_BN(t - 1), sigma_BN(t), omega_BN_B(t)]`` (9). The paper's r1 needs the error
      at the step start and r2 the rate, so both are carried here, in the goal representation.
    - ``desired_goal``: same layout; only its middle part (the target attitude) is read. The env's own desired
      goal is ``[sigma_RN, sigma_RN, 0]``; HER substitutes achieved goals of later steps.

    ## Rewards
    ``compute_reward(achieved, desired, info)`` (vectorised) is exactly the step reward: the paper's eq. 8-11
    with ``e_prev`` and ``e`` the errors of the two achieved attitudes to the desired one, or ``fine_pointing``:
    its effort term depends on the action only, not on the goal, so it is carried in ``info["r_effort"]`` and
    read back from the ``info`` HER passes (train with ``copy_info_dict=True``).

    Action space, starting state, episode end and arguments: as :class:`~attitude_rl.envs.AttitudeEnv`.

    ## Version History
    - v0: initial version.
    """

    metadata = {"render_modes": []}

    def __init__(self, scenario=None, env: dict | None = None, backend: str = "numba"):
        self.scenario = resolve_scenario(scenario, env)
        self.task = AttitudeTask(self.scenario, n=1, backend=backend)
        self.observation_space, self.action_space = goal_spaces(self.task)
        self.reward = GoalReward(self.scenario.env.reward, self.scenario.env.termination)
        self._sigma_prev = np.zeros(3)

    def _obs(self) -> dict:
        return {k: v[0] for k, v in goal_observation(self.task, self._sigma_prev[None]).items()}

    def compute_reward(self, achieved_goal, desired_goal, info):
        """Vectorised reward of (batches of) transitions for any desired goal; equals the step reward."""
        return self.reward(achieved_goal, desired_goal, info)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        refuse_reset_options(options)
        super().reset(seed=seed)
        self.task.reset(np.array([0]), [self.np_random])
        self._sigma_prev = self.task.measurement.sigma_BN[0].copy()
        return self._obs(), {"error_deg": float(self.task.e_prev_deg[0])}

    def step(self, action):
        _, step_terms, terminated, truncated, _ = self.task.step(action)
        obs = self._obs()
        self._sigma_prev = self.task.measurement.sigma_BN[0].copy()
        effort = step_terms["r_effort"][0] if "r_effort" in step_terms else None
        reward, terms = self.reward.terms(obs["achieved_goal"], obs["desired_goal"], effort)
        info = {k: float(v) for k, v in terms.items()}
        info["error_deg"] = float(self.task.e_prev_deg[0])
        return obs, float(reward), bool(terminated[0]), bool(truncated[0]), info
