"""SB3 ``VecEnv`` over the batched truth model: one compiled call steps all ``n`` spacecraft."""

from __future__ import annotations

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env.base_vec_env import VecEnv

from attitude_rl.config.loading import resolve_scenario
from attitude_rl.envs.spaces import refuse_reset_options
from attitude_rl.envs.task import AttitudeTask
from attitude_rl.policy.observation import OBS_CLIP


class InProcessVecEnv(VecEnv):
    """A ``VecEnv`` whose envs are one object in this process: an attribute or method of "each env" is this
    object's (what SB3's HER buffer calls ``compute_reward`` through)."""

    render_mode = None  # the batched envs do not render (SB3 warned on every training run that it was undefined)

    def close(self) -> None:
        pass

    def get_images(self):
        return [None for _ in range(self.num_envs)]

    def get_attr(self, attr_name, indices=None):
        return [getattr(self, attr_name) for _ in self._get_indices(indices)]

    def set_attr(self, attr_name, value, indices=None):
        setattr(self, attr_name, value)

    def env_method(self, method_name, *method_args, indices=None, **method_kwargs):
        return [getattr(self, method_name)(*method_args, **method_kwargs) for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False for _ in self._get_indices(indices)]


class AttitudeVecEnv(InProcessVecEnv):
    """``n`` copies of :class:`~attitude_rl.envs.AttitudeEnv` with SB3's autoreset semantics: a finished env is
    reset inside ``step_wait``, its last observation in ``infos[i]["terminal_observation"]`` and
    ``infos[i]["TimeLimit.truncated"]`` set on truncation. Env ``i`` draws its episodes from its own generator,
    seeded ``seed + i`` by :meth:`seed`."""

    def __init__(self, n: int, scenario=None, env: dict | None = None):
        self.scenario = resolve_scenario(scenario, env)
        self.task = AttitudeTask(self.scenario, n=n)
        nw = self.task.n_wheels
        super().__init__(n, spaces.Box(-OBS_CLIP, OBS_CLIP, (self.task.obs_dim,), np.float32),
                         spaces.Box(-1.0, 1.0, (nw,), np.float32))
        self._rngs = [np.random.default_rng() for _ in range(n)]
        self._actions = np.zeros((n, nw), np.float32)
        self._all = np.arange(n)

    def reset(self):
        for i, s in enumerate(self._seeds):
            if s is not None:
                self._rngs[i] = np.random.default_rng(s)
        self._reset_seeds()
        refuse_reset_options({k: v for o in self._options for k, v in (o or {}).items()})
        self._reset_options()
        self.task.reset(self._all, self._rngs)
        return self._after_reset()

    def _after_reset(self):
        return self.task.observation()

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions, np.float32)

    def step_wait(self):
        reward, terms, terminated, truncated, _ = self.task.step(self._actions)
        obs = self.task.observation()
        dones = terminated | truncated
        keys = list(terms)
        cols = [terms[k].tolist() for k in keys]
        err = self.task.e_prev_deg.tolist()
        infos = [{**{k: c[i] for k, c in zip(keys, cols, strict=True)}, "error_deg": err[i]}
                 for i in range(self.num_envs)]
        done_idx = np.nonzero(dones)[0]
        if len(done_idx):
            for i in done_idx:
                infos[i]["terminal_observation"] = obs[i].copy()  # obs[i] is overwritten below
                infos[i]["TimeLimit.truncated"] = bool(truncated[i])
            self.task.reset(done_idx, [self._rngs[i] for i in done_idx])
            obs[done_idx] = self.task.observation()[done_idx]
        return obs, reward.astype(np.float32), dones, infos



class AttitudeGoalVecEnv(AttitudeVecEnv):
    """``n`` copies of :class:`~attitude_rl.envs.AttitudeGoalEnv` (Dict observations for HER) stepped by one
    compiled call, with the same autoreset semantics as :class:`AttitudeVecEnv`; ``compute_reward`` (what
    SB3's ``HerReplayBuffer`` calls through ``env_method``) equals the step reward of every env."""

    def __init__(self, n: int, scenario=None, env: dict | None = None):
        from attitude_rl.envs.goal_env import GoalReward, goal_spaces

        super().__init__(n, scenario=scenario, env=env)
        self.observation_space, self.action_space = goal_spaces(self.task)
        self.reward = GoalReward(self.scenario.env.reward, self.scenario.env.termination)
        self._sigma_prev = np.zeros((n, 3))

    def _obs(self) -> dict:
        from attitude_rl.envs.goal_env import goal_observation

        return goal_observation(self.task, self._sigma_prev)

    def _after_reset(self) -> dict:
        self._sigma_prev = self.task.measurement.sigma_BN.copy()
        return self._obs()

    def compute_reward(self, achieved_goal, desired_goal, info):
        return self.reward(achieved_goal, desired_goal, info)

    def step_wait(self):
        _, step_terms, terminated, truncated, _ = self.task.step(self._actions)
        obs = self._obs()
        self._sigma_prev = self.task.measurement.sigma_BN.copy()
        effort = step_terms.get("r_effort")
        reward, terms = self.reward.terms(obs["achieved_goal"], obs["desired_goal"], effort)
        keys = list(terms)
        cols = [np.asarray(terms[k], float).tolist() for k in keys]
        err = self.task.e_prev_deg.tolist()
        infos = [{**{k: c[i] for k, c in zip(keys, cols, strict=True)}, "error_deg": err[i]}
                 for i in range(self.num_envs)]
        dones = terminated | truncated
        done_idx = np.nonzero(dones)[0]
        if len(done_idx):
            for i in done_idx:
                infos[i]["terminal_observation"] = {k: v[i].copy() for k, v in obs.items()}
                infos[i]["TimeLimit.truncated"] = bool(truncated[i])
            self.task.reset(done_idx, [self._rngs[i] for i in done_idx])
            self._sigma_prev[done_idx] = self.task.measurement.sigma_BN[done_idx]
            fresh = self._obs()
            for k in obs:
                obs[k][done_idx] = fresh[k][done_idx]
        return obs, np.asarray(reward, np.float32), dones, infos


def make_vec(n: int, scenario=None, env: dict | None = None, seed: int | None = None,
             goal: bool = False) -> AttitudeVecEnv:
    """``n`` attitude envs stepped by one compiled call (an SB3 ``VecEnv``: PPO, A2C, and TD3 / TD3-HD on
    parallel episodes); ``goal``: the goal-conditioned version for HER."""
    import numbers

    if isinstance(n, bool) or not isinstance(n, numbers.Integral) or n < 1:
        raise ValueError(f"make_vec: n (the number of envs) must be a whole number >= 1, got {n!r}")
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, numbers.Integral)
                             or not 0 <= seed <= 2**32 - 1 - int(n)):
        raise ValueError(f"make_vec: seed must be None or a whole number from 0 to 2**32 - 1 - n (env i is seeded "
                         f"seed + i), got {seed!r}")
    venv = (AttitudeGoalVecEnv if goal else AttitudeVecEnv)(int(n), scenario=scenario, env=env)
    if seed is not None:
        venv.seed(int(seed))
    return venv
