"""Gymnasium environments of the paper's attitude-control MDP."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from attitude_rl.config.loading import resolve_scenario
from attitude_rl.envs.spaces import refuse_reset_options
from attitude_rl.envs.task import AttitudeTask
from attitude_rl.policy.observation import OBS_CLIP


class AttitudeEnv(gym.Env):
    """## Description
    Keep a small LEO satellite pointing with four reaction wheels while one may fail (the TD3-HD paper's task,
    arXiv/ref. in docs/envs.md). The truth model is the project's Basilisk-exact simulator (or Basilisk).

    ## Action Space
    ``Box(-1, 1, (n_wheels,), float32)``: wheel motor torque ``a_i * max_torque_nm``, held for one control
    period (1 s). With ``env.redistribution`` the paper's eq. 7 weights are applied first. Entries outside
    [-1, 1] are clipped to it (as the flight software's action layer does); a non-finite entry, or an action of
    another size, raises ``ValueError`` at that step.

    ## Observation Space
    ``Box(-1.5, 1.5, (6 + extras,), float32)``: ``[sigma_BR, omega_BR]`` log-scaled so that 0.01 deg and 90 deg
    are both resolvable (docs/envs.md), then the optional ``wheel_speeds`` (/ limit), ``wheel_availability``
    (flight-software FDIR belief) and ``previous_action``.

    ## Rewards
    ``paper`` (default): ``r1 + r2 + r3`` of eq. 8-11 with the error in degrees; ``fine_pointing``. The terms
    are in ``info``.

    ## Starting State
    ``episode.mode: train``: random error axis and angle (<= ``max_initial_angle_deg``), rates, wheel speeds,
    orbit phase, and with ``fault_probability`` one random fault; all from ``self.np_random``.
    ``eval``: the scenario's own initial state and faults.

    ## Episode End
    Terminated on loss of control (rate above ``termination.max_rate_deg_s``; a wheel at its speed limit is not an end);
    truncated after ``episode.steps`` control steps (100; ``eval``: the scenario's duration).

    ## Arguments
    ``scenario`` (path, dict or Scenario; default ``scenarios/paper.yaml``), ``env`` (overrides of the env
    section), ``backend`` (``numba`` | ``basilisk``), ``render_mode`` (``rgb_array``).

    ## Version History
    - v0: initial version.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(self, scenario=None, env: dict | None = None, backend: str = "numba",
                 render_mode: str | None = None):
        self.scenario = resolve_scenario(scenario, env)
        self.task = AttitudeTask(self.scenario, n=1, backend=backend)
        nw = self.task.n_wheels
        self.action_space = spaces.Box(-1.0, 1.0, (nw,), np.float32)
        self.observation_space = spaces.Box(-OBS_CLIP, OBS_CLIP, (self.task.obs_dim,), np.float32)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode {render_mode!r} not supported; allowed: rgb_array")
        self.render_mode = render_mode
        self._history: list[tuple[float, float, np.ndarray]] = []

    @property
    def fsw_failed(self) -> np.ndarray:
        return self.task.fsw_failed[0]

    def _info(self, terms: dict | None = None) -> dict:
        info = {"error_deg": float(self.task.e_prev_deg[0]), "t_s": float(self.task.t_s - self.task.t_reset[0]),
                "fsw_failed": self.task.fsw_failed[0].copy()}
        if terms is not None:
            info.update({k: float(v[0]) for k, v in terms.items()})
        return info

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        refuse_reset_options(options)
        super().reset(seed=seed)
        self.task.reset(np.array([0]), [self.np_random])
        self._history = [(0.0, float(self.task.e_prev_deg[0]), np.zeros(self.task.n_wheels))]
        return self.task.observation()[0], self._info()

    def step(self, action):
        reward, terms, terminated, truncated, applied = self.task.step(action)
        obs = self.task.observation()[0]
        info = self._info(terms)
        if self.render_mode is not None:
            self._history.append((info["t_s"], info["error_deg"], applied[0].copy()))
        return obs, float(reward[0]), bool(terminated[0]), bool(truncated[0]), info

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        from attitude_rl.envs.rendering import render_history

        return render_history(self._history, self.task.max_torque_nm, self.task.cfg.reward.accuracy_deg)
