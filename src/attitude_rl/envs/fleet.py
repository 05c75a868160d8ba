"""Episodes of several vehicles in one SB3 ``VecEnv``: the training env of a fleet-wide policy.

Each vehicle is a :class:`~attitude_rl.envs.vec_env.AttitudeGoalVecEnv` of its own (its task in its own units);
their Dict observations are laid out on ``wheel_slots`` wheels, the slots a vehicle lacks reading zero, and an
action's first ``n_wheels`` entries are the vehicle's. ``observation`` is ``[omega_BN_B (3), wheel_geometry]`` with
the feature's parts padded: ``[in_use (slots), per wheel b, p, c (7 slots)]``
(:mod:`attitude_rl.policy.wheel_geometry`). Every transition's ``info`` names its vehicle (``"vehicle"``), so
``compute_reward`` (what HER calls for relabelled goals) gives each transition its own vehicle's reward.
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from attitude_rl.envs.goal_env import goal_spaces
from attitude_rl.envs.vec_env import AttitudeGoalVecEnv, InProcessVecEnv
from attitude_rl.policy.observation import OBS_CLIP
from attitude_rl.policy.wheel_geometry import PER_WHEEL, padded_observation


class FleetGoalVecEnv(InProcessVecEnv):
    """:param scenarios: the vehicles (each with its ``env`` section resolved); :param n_per_vehicle: envs each;
    :param slots: the most wheels any vehicle has (``fleet.wheel_slots``)."""

    def __init__(self, scenarios: list, n_per_vehicle: int, slots: int):
        self.envs = [AttitudeGoalVecEnv(n_per_vehicle, scenario=sc) for sc in scenarios]
        for sc, e in zip(scenarios, self.envs, strict=True):
            if e.task.n_wheels > slots:
                raise ValueError(f"{sc.name}: {e.task.n_wheels} wheels, over the fleet's wheel_slots ({slots})")
            if e.scenario.env.observation.features != ["wheel_geometry"]:
                raise ValueError("a fleet env observes env.observation.features [wheel_geometry] only, not "
                                 f"{e.scenario.env.observation.features}")
        self.scenarios = [e.scenario for e in self.envs]
        self.slots = slots
        self.n_per = n_per_vehicle
        self.n_wheels = [e.task.n_wheels for e in self.envs]
        obs_space, _ = goal_spaces(self.envs[0].task)
        dim = 3 + slots * (1 + PER_WHEEL)
        obs_space = spaces.Dict({"observation": spaces.Box(-OBS_CLIP, OBS_CLIP, (dim,), np.float32),
                                 "achieved_goal": obs_space["achieved_goal"],
                                 "desired_goal": obs_space["desired_goal"]})
        super().__init__(n_per_vehicle * len(self.envs), obs_space, spaces.Box(-1.0, 1.0, (slots,), np.float32))
        self._actions = np.zeros((self.num_envs, slots), np.float32)

    @property
    def task(self):  # the first vehicle's task (what tools that read one env's scenario see)
        return self.envs[0].task

    @property
    def scenario(self):
        return self.scenarios[0]

    def _join(self, parts: list[dict]) -> dict:
        obs = [padded_observation(p["observation"], n, self.slots)
               for p, n in zip(parts, self.n_wheels, strict=True)]
        return {"observation": np.concatenate(obs),
                "achieved_goal": np.concatenate([p["achieved_goal"] for p in parts]),
                "desired_goal": np.concatenate([p["desired_goal"] for p in parts])}

    def seed(self, seed=None):
        for k, e in enumerate(self.envs):
            e.seed(None if seed is None else seed + k * self.n_per)
        return [None if seed is None else seed + i for i in range(self.num_envs)]

    def reset(self):
        return self._join([e.reset() for e in self.envs])

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions, np.float32)

    def step_wait(self):
        obs, rewards, dones, infos = [], [], [], []
        for k, (e, n) in enumerate(zip(self.envs, self.n_wheels, strict=True)):
            e.step_async(self._actions[k * self.n_per:(k + 1) * self.n_per, :n])
            o, r, d, inf = e.step_wait()
            for i in inf:
                i["vehicle"] = k
                if "terminal_observation" in i:
                    t = i["terminal_observation"]
                    i["terminal_observation"] = {**t, "observation": padded_observation(
                        t["observation"][None], n, self.slots)[0]}
            obs.append(o)
            rewards.append(r)
            dones.append(d)
            infos += inf
        return self._join(obs), np.concatenate(rewards), np.concatenate(dones), infos

    def compute_reward(self, achieved_goal, desired_goal, info):
        """Each transition's reward on its own vehicle (``info["vehicle"]``)."""
        infos = np.ravel(info)
        vehicle = np.array([i["vehicle"] for i in infos])
        out = np.zeros(len(infos), np.float64)
        for k in np.unique(vehicle):
            rows = np.flatnonzero(vehicle == k)
            out[rows] = self.envs[k].compute_reward(np.asarray(achieved_goal)[rows], np.asarray(desired_goal)[rows],
                                                    infos[rows])
        return out.reshape(np.shape(info))
