"""SB3 ``VecEnv`` over the batched truth model: one compiled call steps all ``n`` spacecraft."""

from __future__ import annotations

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env.base_vec_env import VecEnv

from attitude_rl.envs.attitude_env import resolve_scenario
from attitude_rl.envs.spaces import OBS_CLIP
from attitude_rl.envs.task import AttitudeTask


class AttitudeVecEnv(VecEnv):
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
        self._reset_options()
        self.task.reset(self._all, self._rngs)
        return self.task.observation()

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions, np.float32)

    def step_wait(self):
        reward, terms, terminated, truncated, _ = self.task.step(self._actions)
        obs = self.task.observation()
        dones = terminated | truncated
        k0, k1, k2 = terms  # every reward has three terms
        cols = (terms[k0].tolist(), terms[k1].tolist(), terms[k2].tolist(), self.task.e_prev_deg.tolist())
        infos = [{k0: x, k1: y, k2: z, "error_deg": e} for x, y, z, e in zip(*cols, strict=True)]
        done_idx = np.nonzero(dones)[0]
        if len(done_idx):
            for i in done_idx:
                infos[i]["terminal_observation"] = obs[i].copy()  # obs[i] is overwritten below
                infos[i]["TimeLimit.truncated"] = bool(truncated[i])
            self.task.reset(done_idx, [self._rngs[i] for i in done_idx])
            obs[done_idx] = self.task.observation()[done_idx]
        return obs, reward.astype(np.float32), dones, infos

    def close(self) -> None:
        pass

    def get_attr(self, attr_name, indices=None):
        return [getattr(self, attr_name) for _ in self._get_indices(indices)]

    def set_attr(self, attr_name, value, indices=None):
        setattr(self, attr_name, value)

    def env_method(self, method_name, *method_args, indices=None, **method_kwargs):
        return [getattr(self, method_name)(*method_args, **method_kwargs) for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False for _ in self._get_indices(indices)]


def make_vec(n: int, scenario=None, env: dict | None = None, seed: int | None = None) -> AttitudeVecEnv:
    """``n`` attitude envs stepped by one compiled call (an SB3 ``VecEnv``, for PPO and A2C)."""
    venv = AttitudeVecEnv(n, scenario=scenario, env=env)
    if seed is not None:
        venv.seed(seed)
    return venv
