"""Feature extractor for goal-conditioned attitude policies (TD3-HD with HER).

The goal env's ``achieved_goal`` / ``desired_goal`` are raw inertial MRPs (so that HER can substitute goals), but
a pointing error of 0.01 deg is a difference of 4e-5 between two MRPs of order 0.1: an MLP reading the raw goal
vectors cannot resolve it. :class:`GoalErrorExtractor` computes the attitude error ``sigma_BR`` of the current
attitude (``achieved_goal[3:6]``) to the desired one (``desired_goal[3:6]``) with the same subMRP as the truth
model and scales it like the plain env's observation (asinh, :mod:`attitude_rl.policy.observation`). It has no
parameters: a relabelled goal changes the features exactly as a real one would.
"""

from __future__ import annotations

import math

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor

from attitude_rl.policy.compiled import goal_error_features
from attitude_rl.policy.observation import OBS_CLIP


def mrp_sub_torch(s1: th.Tensor, s2: th.Tensor) -> th.Tensor:
    """``sigma_BR`` of rows ``s1`` (BN) and ``s2`` (RN), short set; :func:`attitude_rl.dynamics.mrp.mrp_sub_rows`."""
    n1 = (s1 * s1).sum(-1, keepdim=True)
    n2 = (s2 * s2).sum(-1, keepdim=True)
    den = 1.0 + n1 * n2 + 2.0 * (s1 * s2).sum(-1, keepdim=True)
    near = den.abs() < 1e-5  # near 360 deg: the shadow set of the first
    s1 = th.where(near, -s1 / n1.clamp_min(1e-30), s1)
    n1 = (s1 * s1).sum(-1, keepdim=True)
    den = 1.0 + n1 * n2 + 2.0 * (s1 * s2).sum(-1, keepdim=True)
    out = ((1.0 - n2) * s1 - (1.0 - n1) * s2 + 2.0 * th.cross(s1, s2, dim=-1)) / den
    oo = (out * out).sum(-1, keepdim=True)
    return th.where(oo > 1.0, -out / oo, out)


class GoalErrorExtractor(BaseFeaturesExtractor):
    """Features ``[asinh-scaled sigma_BR(achieved, desired), observation]`` of a goal env's Dict observation.

    :param sigma_resolution: the MRP kept visible (``env.observation.sigma_resolution``)
    """

    def __init__(self, observation_space: spaces.Dict, sigma_resolution: float = 4.363e-5):
        obs_dim = observation_space["observation"].shape[0]
        super().__init__(observation_space, features_dim=3 + obs_dim)
        self.sigma_resolution = float(sigma_resolution)
        self._k = 1.0 / math.asinh(1.0 / self.sigma_resolution)

    # One TD3 update passes the same observation tensors through five extractors (actor, actor target, both
    # critics, DWC's reference): parameter-free and identical, so the last results are reused for the very same
    # tensor objects (identity, held alive by the cache: no address reuse). 14 % of TD3-HD's update time here.
    _recent: list[tuple] = []

    def forward(self, observations: dict[str, th.Tensor]) -> th.Tensor:
        a, d, o = observations["achieved_goal"], observations["desired_goal"], observations["observation"]
        if not (a.requires_grad or d.requires_grad or o.requires_grad):
            for ca, cd, co, res, out in GoalErrorExtractor._recent:
                if ca is a and cd is d and co is o and res == self.sigma_resolution:
                    return out
        out = self._features(observations)
        if not (a.requires_grad or d.requires_grad or o.requires_grad):
            GoalErrorExtractor._recent = [(a, d, o, self.sigma_resolution, out), *GoalErrorExtractor._recent[:3]]
        return out

    def _features(self, observations: dict[str, th.Tensor]) -> th.Tensor:
        a, d, o = observations["achieved_goal"], observations["desired_goal"], observations["observation"]
        if a.device.type == "cpu" and not (a.requires_grad or d.requires_grad or o.requires_grad):
            # the compiled features of the deterministic forward pass (the same function flies the policy): one
            # call instead of ~25 small torch operations, 6 % of a TD3-HD update here (benchmarks/bench_train.py)
            out = np.empty((a.shape[0], 3 + o.shape[1]), np.float32)
            goal_error_features(a.numpy().astype(np.float64), d.numpy().astype(np.float64),
                                np.ascontiguousarray(o.numpy()), self.sigma_resolution, OBS_CLIP, out)
            return th.from_numpy(out).to(o.dtype)
        # float64 for the subtraction: float32 MRPs resolve ~1e-7, i.e. ~2e-5 deg, well below the resolution
        ach = observations["achieved_goal"][:, 3:6].double()
        des = observations["desired_goal"][:, 3:6].double()
        err = th.asinh(mrp_sub_torch(ach, des) / self.sigma_resolution) * self._k
        err = err.clamp(-OBS_CLIP, OBS_CLIP).to(observations["observation"].dtype)
        return th.cat([err, observations["observation"]], dim=1)
