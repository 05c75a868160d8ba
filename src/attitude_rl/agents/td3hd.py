"""TD3-HD: TD3 + Hindsight Experience Replay + Dimension-Wise Clipping + per-wheel actor (docs/td3hd.md).

A small subclass of SB3's ``TD3``: the critic update is TD3's; the delayed actor update uses the DWC loss

    L = -E[ Q1(s, mu_bar + clip(m * Delta, -eps, eps)) ] + alpha_IS E[ 1/2 sum_d (m_d Delta_d / eps_d)^2 ]
    Delta = mu_theta(s) - mu_bar(s)

with ``mu_bar`` a lagging reference actor (stop-gradient) and ``m`` the per-wheel mask (0 for a wheel the
flight software flags failed, read from the ``wheel_availability`` part of the observation). HER is SB3's
``HerReplayBuffer`` passed by ``replay_buffer_class``; the actor is
:class:`~attitude_rl.agents.policies.PerWheelMultiInputPolicy`.
"""

from __future__ import annotations

import copy

import numpy as np
import torch as th
from stable_baselines3 import TD3
from stable_baselines3.common.utils import polyak_update
from torch.nn import functional as F

ALPHA_MIN, ALPHA_MAX = 2.0**-10, 64.0


def dwc_actor_loss(q1, obs, mu, mu_bar, mask, eps, alpha):
    """The DWC actor loss and its parts. ``q1(obs, a)`` is the first critic; ``mu`` the actor's actions
    (with gradient), ``mu_bar`` the reference's (no gradient); ``mask``, ``eps`` broadcast over the batch."""
    delta = (mu - mu_bar) * mask
    action = mu_bar + th.clamp(delta, -eps, eps)  # zero gradient in a dimension once |Delta_d| > eps_d
    q_term = -q1(obs, action).mean()
    penalty = 0.5 * ((delta / eps) ** 2).sum(dim=1).mean()
    return q_term + alpha * penalty, q_term, penalty, delta


class TD3HD(TD3):
    """:param dwc: use dimension-wise clipping (False: TD3's actor loss, with the mask still applied)
    :param dwc_eps: per-wheel threshold eps_d in the normalised action space (paper: 0.2)
    :param alpha_is: initial weight of the proximity penalty (paper: 1), adapted as DISC does
    :param dwc_penalty_target: the per-sample penalty alpha_IS steers to
    :param reference: ``"snapshot"`` (paper's Algorithm 1: the actor copied at the start of each training
        round, held for the round's gradient steps) or ``"target"`` (the Polyak target actor)
    :param availability_index: start of the wheel-availability flags in the (``observation`` part of the)
        observation, or None (no masking)
    Other arguments: as SB3's ``TD3``.
    """

    def __init__(self, policy, env, dwc: bool = True, dwc_eps: float | list[float] = 0.2, alpha_is: float = 1.0,
                 dwc_penalty_target: float = 0.1, reference: str = "snapshot",
                 availability_index: int | None = None, **kwargs):
        if reference not in ("snapshot", "target"):
            raise ValueError(f"reference must be 'snapshot' or 'target', not {reference!r}")
        self.dwc = dwc
        self.dwc_eps = dwc_eps
        self.alpha_is = float(alpha_is)
        self.dwc_penalty_target = float(dwc_penalty_target)
        self.reference = reference
        self.availability_index = availability_index
        super().__init__(policy=policy, env=env, **kwargs)

    def _setup_model(self) -> None:
        super()._setup_model()
        self._reference = copy.deepcopy(self.actor)
        self._reference.requires_grad_(False)
        n = self.action_space.shape[0]
        self._eps = th.as_tensor(np.broadcast_to(np.asarray(self.dwc_eps, np.float32), (n,)).copy(),
                                 device=self.device)

    def _excluded_save_params(self) -> list[str]:
        return [*super()._excluded_save_params(), "_reference", "_eps"]

    def _mask(self, obs) -> th.Tensor:
        n = self.action_space.shape[0]
        if self.availability_index is None:
            return th.ones(n, device=self.device)
        flat = obs["observation"] if isinstance(obs, dict) else obs
        return flat[:, self.availability_index:self.availability_index + n]

    def train(self, gradient_steps: int, batch_size: int = 100) -> None:
        self.policy.set_training_mode(True)
        self._update_learning_rate([self.actor.optimizer, self.critic.optimizer])
        if self.reference == "snapshot":  # the round's stable policy reference
            self._reference.load_state_dict(self.actor.state_dict())
        reference = self._reference if self.reference == "snapshot" else self.actor_target
        actor_losses, critic_losses, penalties, clipped = [], [], [], []
        for _ in range(gradient_steps):
            self._n_updates += 1
            data = self.replay_buffer.sample(batch_size, env=self._vec_normalize_env)
            critic_losses.append(self._critic_step(data))
            if self._n_updates % self.policy_delay != 0:
                continue
            obs = data.observations
            mu = self.actor(obs)
            mask = self._mask(obs)
            with th.no_grad():
                mu_bar = reference(obs)
            if self.dwc:
                loss, _, penalty, delta = dwc_actor_loss(self.critic.q1_forward, obs, mu, mu_bar, mask, self._eps,
                                                         self.alpha_is)
                penalties.append(penalty.item())
                clipped.append((delta.abs() > self._eps).float().mean(dim=0).cpu().numpy())
            else:  # TD3's loss; a masked wheel's action is held at its value without gradient
                action = mu * mask + mu.detach() * (1 - mask)
                loss = -self.critic.q1_forward(obs, action).mean()
            actor_losses.append(loss.item())
            self.actor.optimizer.zero_grad()
            loss.backward()
            self.actor.optimizer.step()
            polyak_update(self.critic.parameters(), self.critic_target.parameters(), self.tau)
            polyak_update(self.actor.parameters(), self.actor_target.parameters(), self.tau)
            polyak_update(self.critic_batch_norm_stats, self.critic_batch_norm_stats_target, 1.0)
            polyak_update(self.actor_batch_norm_stats, self.actor_batch_norm_stats_target, 1.0)
        self._log(actor_losses, critic_losses, penalties, clipped)

    def _critic_step(self, data) -> float:
        """TD3's clipped double-Q critic update (unchanged)."""
        discounts = data.discounts if data.discounts is not None else self.gamma
        with th.no_grad():
            noise = data.actions.clone().data.normal_(0, self.target_policy_noise)
            noise = noise.clamp(-self.target_noise_clip, self.target_noise_clip)
            next_actions = (self.actor_target(data.next_observations) + noise).clamp(-1, 1)
            next_q = th.cat(self.critic_target(data.next_observations, next_actions), dim=1)
            next_q, _ = th.min(next_q, dim=1, keepdim=True)
            target_q = data.rewards + (1 - data.dones) * discounts * next_q
        current_q = self.critic(data.observations, data.actions)
        critic_loss = sum(F.mse_loss(q, target_q) for q in current_q)
        self.critic.optimizer.zero_grad()
        critic_loss.backward()
        self.critic.optimizer.step()
        return critic_loss.item()

    def _log(self, actor_losses, critic_losses, penalties, clipped) -> None:
        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        if critic_losses:
            self.logger.record("train/critic_loss", np.mean(critic_losses))
        if actor_losses:
            self.logger.record("train/actor_loss", np.mean(actor_losses))
        if penalties:
            p = float(np.mean(penalties))
            if p > 1.5 * self.dwc_penalty_target:  # DISC's adaptation of the IS weight
                self.alpha_is = min(self.alpha_is * 2.0, ALPHA_MAX)
            elif p < self.dwc_penalty_target / 1.5:
                self.alpha_is = max(self.alpha_is / 2.0, ALPHA_MIN)
            self.logger.record("dwc/penalty", p)
            self.logger.record("dwc/alpha_is", self.alpha_is)
            for d, frac in enumerate(np.mean(clipped, axis=0)):
                self.logger.record(f"dwc/clip_frac_rw{d}", float(frac))
