"""TD3 policies whose actor is one sub-network per reaction wheel (TD3-HD's actor, paper Fig. 4).

Wheel ``d``'s torque is ``tanh(f_d(features))`` with ``f_d`` its own MLP: no parameter is shared between
wheels, so a gradient that reaches one wheel's output changes that wheel's sub-network only (a masked wheel's
sub-network gets exactly zero gradient). The sub-networks are evaluated together (one matrix product for all
first layers).
"""

from __future__ import annotations

import math

import torch as th
from stable_baselines3.common.preprocessing import get_action_dim
from stable_baselines3.td3.policies import Actor, MultiInputPolicy, TD3Policy
from torch import nn


class PerWheelMLP(nn.Module):
    """``n_heads`` independent MLPs ``in_dim -> hidden... -> 1`` with tanh output, computed in one pass."""

    def __init__(self, in_dim: int, n_heads: int, hidden: list[int], activation_fn: type[nn.Module] = nn.ReLU):
        super().__init__()
        self.n_heads = n_heads
        sizes = [in_dim, *hidden, 1]
        self.weights = nn.ParameterList()
        self.biases = nn.ParameterList()
        for a, b in zip(sizes[:-1], sizes[1:], strict=True):
            w = th.empty(n_heads, a, b)
            for k in range(n_heads):  # nn.Linear's default initialisation, per head
                nn.init.kaiming_uniform_(w[k].T, a=math.sqrt(5))
            self.weights.append(nn.Parameter(w))
            self.biases.append(nn.Parameter(th.empty(n_heads, b).uniform_(-1 / math.sqrt(a), 1 / math.sqrt(a))))
        self.activation = activation_fn()

    def forward(self, x: th.Tensor) -> th.Tensor:
        # first layer: every head's weights side by side in one matrix product (B, heads * hidden); deeper layers
        # per head (a single output: a multiply and a sum); 25 % less time per forward and backward here than a
        # batched matrix product per layer (benchmarks/bench_train.py)
        W0, b0 = self.weights[0], self.biases[0]
        h = th.addmm(b0.reshape(-1), x, W0.transpose(0, 1).reshape(x.shape[1], -1)).view(x.shape[0], self.n_heads, -1)
        for w, b in zip(self.weights[1:], self.biases[1:], strict=True):
            a = self.activation(h)
            h = (a * w[:, :, 0]).sum(-1, keepdim=True) + b if w.shape[2] == 1 else th.einsum("bha,hac->bhc", a, w) + b
        return th.tanh(h.squeeze(-1))


class PerWheelActor(Actor):
    """SB3's TD3 ``Actor`` with ``mu`` replaced by :class:`PerWheelMLP` (``net_arch``: each wheel's hidden sizes)."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.mu = PerWheelMLP(self.features_dim, get_action_dim(self.action_space), self.net_arch,
                              self.activation_fn)


class _PerWheelMixin:
    def make_actor(self, features_extractor=None) -> PerWheelActor:
        actor_kwargs = self._update_features_extractor(self.actor_kwargs, features_extractor)
        return PerWheelActor(**actor_kwargs).to(self.device)


class PerWheelMlpPolicy(_PerWheelMixin, TD3Policy):
    """For Box observations (TD3-HD without HER)."""


class PerWheelMultiInputPolicy(_PerWheelMixin, MultiInputPolicy):
    """For the goal env's Dict observations (TD3-HD with HER)."""


def shared_wheel_inputs(slots: int) -> th.Tensor:
    """For each wheel slot, the indices of its inputs in a fleet goal observation's features ``[sigma_BR (3),
    omega (3), in_use (slots), per wheel b, p, c (7 slots)]``: the six body quantities, its flag, its seven numbers
    (:mod:`attitude_rl.envs.fleet`)."""
    from attitude_rl.policy.wheel_geometry import PER_WHEEL

    rows = [[*range(6), 6 + d, *range(6 + slots + PER_WHEEL * d, 6 + slots + PER_WHEEL * (d + 1))]
            for d in range(slots)]
    return th.as_tensor(rows, dtype=th.long)


class SharedWheelMLP(nn.Module):
    """One MLP ``[body (6), wheel (8)] -> hidden... -> 1`` (tanh) applied to every wheel slot: a wheel is a wheel,
    whatever vehicle it is on (the fleet-wide policy's actor, docs/policies.md "One policy for the fleet")."""

    def __init__(self, slots: int, hidden: list[int], activation_fn: type[nn.Module] = nn.ReLU):
        super().__init__()
        self.register_buffer("inputs", shared_wheel_inputs(slots), persistent=False)
        sizes = [self.inputs.shape[1], *hidden, 1]
        layers: list[nn.Module] = []
        for a, b in zip(sizes[:-1], sizes[1:], strict=True):
            layers += [nn.Linear(a, b), activation_fn()]
        self.net = nn.Sequential(*layers[:-1])

    def forward(self, x: th.Tensor) -> th.Tensor:
        return th.tanh(self.net(x[:, self.inputs]).squeeze(-1))


class SharedWheelActor(Actor):
    """SB3's TD3 ``Actor`` with ``mu`` replaced by :class:`SharedWheelMLP` over the action's wheel slots."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.mu = SharedWheelMLP(get_action_dim(self.action_space), self.net_arch, self.activation_fn)


class SharedWheelMultiInputPolicy(MultiInputPolicy):
    """The fleet-wide TD3-HD policy (HER's Dict observations of :class:`~attitude_rl.envs.fleet.FleetGoalVecEnv`)."""

    def make_actor(self, features_extractor=None) -> SharedWheelActor:
        actor_kwargs = self._update_features_extractor(self.actor_kwargs, features_extractor)
        return SharedWheelActor(**actor_kwargs).to(self.device)
