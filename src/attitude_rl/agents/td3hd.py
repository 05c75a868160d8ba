"""TD3-HD: TD3 + Hindsight Experience Replay + Dimension-Wise Clipping + per-wheel actor (docs/td3hd.md).

A small subclass of :class:`FastTD3` (SB3's ``TD3`` with a cheaper update, the same numbers): the critic update
is TD3's; the delayed actor update uses the DWC loss

    L = -E[ Q1(s, mu_bar + clip(m * Delta, -eps, eps)) ] + alpha_IS E[ 1/2 sum_d (m_d Delta_d / eps_d)^2 ]
    Delta = mu_theta(s) - mu_bar(s)

with ``mu_bar`` a lagging reference actor (stop-gradient) and ``m`` the per-wheel mask (0 for a wheel the
flight software flags failed, read from the ``wheel_availability`` part of the observation; where a backup carries
a flagged wheel's torque, the actions the action layer uses: the flagged wheel's in, the backup's own out). HER is SB3's
``HerReplayBuffer`` passed by ``replay_buffer_class``; the actor is
:class:`~attitude_rl.agents.policies.PerWheelMultiInputPolicy`.
"""

from __future__ import annotations

import copy

import numpy as np
import torch as th
from stable_baselines3 import TD3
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


class FastTD3(TD3):
    """SB3's ``TD3`` with the same update at a lower fixed cost per gradient step (what makes many small
    updates on the batched simulator affordable): the Polyak updates of all target parameters as two fused
    ``torch._foreach`` calls (the same arithmetic as SB3's ``polyak_update``: ``t = t (1 - tau) + tau p``), and no
    host synchronisation per step (losses are kept as tensors and read once per ``train`` call, when logged).
    ``optimizer_kwargs={"foreach": True}`` (set by the factory) fuses Adam too. The plain TD3 baseline of this
    project is this class; TD3-HD subclasses it.
    """

    def __init__(self, *args, guide=None, **kwargs):
        self.guide = guide  # a GuideConfig (config/train.py) or None: plain TD3
        super().__init__(*args, **kwargs)

    def _setup_model(self) -> None:
        super()._setup_model()
        self._targets = None
        self._guide_policy = None
        self._demos: list = []  # (observation, action) of the guided warm-up, for the behaviour-cloning start
        # the gradient step at which the actor was cloned (None: not yet; kept by a checkpoint's load)
        self._cloned_at: int | None = getattr(self, "_cloned_at", None)

    def _excluded_save_params(self) -> list[str]:
        return [*super()._excluded_save_params(), "_targets", "_guide_policy", "_demos"]

    # --- guided start (training.guide; docs/td3hd.md "Guided start"): an option, never the plain result ----------
    def _sample_action(self, learning_starts, action_noise=None, n_envs=1):
        if self.guide is None or self.num_timesteps >= learning_starts:
            return super()._sample_action(learning_starts, action_noise, n_envs)
        if self._guide_policy is None:
            from attitude_rl.control.rate_limited_pd import RateLimitedPd

            venv = self.env
            while hasattr(venv, "venv"):  # under SB3's wrappers
                venv = venv.venv
            if not hasattr(venv, "task"):
                raise ValueError("training.guide needs the project's batched env (make_vec): n_envs > 1")
            self._guide_policy = (venv, RateLimitedPd(venv.scenario, self.guide.max_rate_deg_s))
        venv, guide = self._guide_policy
        action = np.asarray(guide(0, venv), np.float32)
        self._demos.append((copy.deepcopy(self._last_obs), action.copy()))
        noisy = np.clip(action + self.guide.noise_std * np.random.standard_normal(action.shape), -1.0, 1.0)
        return noisy.astype(np.float32), noisy.astype(np.float32)

    def _clone_guide(self) -> None:
        """Behaviour cloning of the guide's (noise-free) actions over the warm-up's observations, then the actor's
        target (and TD3-HD's reference) set to the clone."""
        obs_rows, acts = zip(*self._demos, strict=True)
        if isinstance(obs_rows[0], dict):
            obs = {k: np.concatenate([o[k] for o in obs_rows]) for k in obs_rows[0]}
        else:
            obs = np.concatenate(obs_rows)
        act = th.as_tensor(np.concatenate(acts), device=self.device)
        n = act.shape[0]
        gen = th.Generator().manual_seed(int(self.seed or 0))
        for _ in range(self.guide.bc_steps):
            idx = th.randint(0, n, (min(256, n),), generator=gen)
            batch = {k: v[idx.numpy()] for k, v in obs.items()} if isinstance(obs, dict) else obs[idx.numpy()]
            loss = F.mse_loss(self.actor(self.policy.obs_to_tensor(batch)[0]), act[idx])
            self.actor.optimizer.zero_grad()
            loss.backward()
            self.actor.optimizer.step()
        self.logger.record("guide/bc_loss", float(loss.detach()))
        self.actor_target.load_state_dict(self.actor.state_dict())
        self._demos = []
        self._cloned_at = self._n_updates

    def _actor_updates_held(self) -> bool:
        """During the guide's critic warm-up the actor (the clone) is held while the critic learns its value."""
        return (self.guide is not None and self._cloned_at is not None
                and self._n_updates <= self._cloned_at + self.guide.critic_warmup_steps)

    def _polyak(self) -> None:
        if self._targets is None:  # the parameter lists, built once
            self._targets = ([*self.critic_target.parameters(), *self.actor_target.parameters()],
                             [*self.critic.parameters(), *self.actor.parameters()])
        targets, sources = self._targets
        with th.no_grad():
            th._foreach_mul_(targets, 1.0 - self.tau)
            th._foreach_add_(targets, sources, alpha=self.tau)
            for src, dst in ((self.critic_batch_norm_stats, self.critic_batch_norm_stats_target),
                             (self.actor_batch_norm_stats, self.actor_batch_norm_stats_target)):
                if src:
                    th._foreach_copy_(dst, src)

    def _on_train_round(self) -> None:
        """Called at the start of each ``train`` call (a subclass's per-round work)."""

    def _before_update(self) -> None:
        """Called before each gradient step."""

    def _actor_loss(self, obs) -> th.Tensor:
        return -self.critic.q1_forward(obs, self.actor(obs)).mean()

    def train(self, gradient_steps: int, batch_size: int = 100) -> None:
        self.policy.set_training_mode(True)
        self._update_learning_rate([self.actor.optimizer, self.critic.optimizer])
        if self.guide is not None and self._cloned_at is None and self._demos:
            self._clone_guide()
        self._on_train_round()
        actor_losses, critic_losses = [], []
        for _ in range(gradient_steps):
            self._n_updates += 1
            self._before_update()
            data = self.replay_buffer.sample(batch_size, env=self._vec_normalize_env)
            critic_losses.append(self._critic_step(data))
            if self._n_updates % self.policy_delay != 0:
                continue
            if self._actor_updates_held():  # the targets still follow (the actor's target is the clone)
                self._polyak()
                continue
            loss = self._actor_loss(data.observations)
            actor_losses.append(loss.detach())
            self.actor.optimizer.zero_grad()
            loss.backward()
            self.actor.optimizer.step()
            self._polyak()
        self._log(actor_losses, critic_losses)

    def _critic_step(self, data) -> th.Tensor:
        """TD3's clipped double-Q critic update (unchanged); the loss, detached."""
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
        return critic_loss.detach()

    def _log(self, actor_losses, critic_losses) -> None:
        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        if critic_losses:
            self.logger.record("train/critic_loss", float(th.stack(critic_losses).mean()))
        if actor_losses:
            self.logger.record("train/actor_loss", float(th.stack(actor_losses).mean()))


class TD3HD(FastTD3):
    """:param dwc: use dimension-wise clipping (False: TD3's actor loss, with the mask still applied)
    :param dwc_eps: per-wheel threshold eps_d in the normalised action space (paper: 0.2)
    :param alpha_is: initial weight of the proximity penalty (paper: 1), adapted as DISC does
    :param dwc_penalty_target: the per-sample penalty alpha_IS steers to
    :param reference: ``"snapshot"`` (paper's Algorithm 1: a copy of the actor held fixed while the actor takes
        gradient steps away from it) or ``"target"`` (the Polyak target actor)
    :param reference_refresh: gradient steps between snapshot refreshes; None: at the start of every ``train``
        call (Algorithm 1's round: right with 100 gradient steps per call, a no-op with one, where Delta = 0 at
        the only step: set it for training on parallel episodes with few gradient steps per call)
    :param availability_index: start of the wheel-availability flags in the (``observation`` part of the)
        observation, or None (no masking)
    :param action_mask_table: None (the mask is the availability flags) or, for each failure pattern ``k`` (bit
        ``d`` set: wheel ``d`` flagged), the mask row ``table[k]``: the actions the action layer uses with the
        backup's hand-over (``control/redistribution.py::actions_in_use``)
    Other arguments: as SB3's ``TD3``.
    """

    def __init__(self, policy, env, dwc: bool = True, dwc_eps: float | list[float] = 0.2, alpha_is: float = 1.0,
                 dwc_penalty_target: float = 0.1, reference: str = "snapshot", reference_refresh: int | None = None,
                 availability_index: int | None = None, action_mask_table: list | None = None, **kwargs):
        if reference not in ("snapshot", "target"):
            raise ValueError(f"reference must be 'snapshot' or 'target', not {reference!r}")
        if reference_refresh is not None and reference_refresh < 1:
            raise ValueError(f"reference_refresh must be a positive number of gradient steps, not {reference_refresh}")
        self.dwc = dwc
        self.dwc_eps = dwc_eps
        self.alpha_is = float(alpha_is)
        self.dwc_penalty_target = float(dwc_penalty_target)
        self.reference = reference
        self.reference_refresh = reference_refresh
        self.availability_index = availability_index
        self.action_mask_table = None if action_mask_table is None else [list(map(float, r)) for r in action_mask_table]
        super().__init__(policy=policy, env=env, **kwargs)

    def _setup_model(self) -> None:
        super()._setup_model()
        self._reference = copy.deepcopy(self.actor)
        self._reference.requires_grad_(False)
        n = self.action_space.shape[0]
        self._eps = th.as_tensor(np.broadcast_to(np.asarray(self.dwc_eps, np.float32), (n,)).copy(),
                                 device=self.device)
        self._penalties, self._clipped = [], []
        table = getattr(self, "action_mask_table", None)  # a model saved before the table: None
        self._mask_lut = None if table is None else th.as_tensor(np.asarray(table, np.float32), device=self.device)
        self._mask_bits = th.as_tensor(2 ** np.arange(n), device=self.device)

    def _excluded_save_params(self) -> list[str]:
        return [*super()._excluded_save_params(), "_reference", "_eps", "_penalties", "_clipped", "_mask_lut",
                "_mask_bits"]

    def _mask(self, obs) -> th.Tensor:
        n = self.action_space.shape[0]
        if self.availability_index is None:
            return th.ones(n, device=self.device)
        flat = obs["observation"] if isinstance(obs, dict) else obs
        available = flat[:, self.availability_index:self.availability_index + n]
        if self._mask_lut is None:
            return available
        pattern = ((available < 0.5).long() * self._mask_bits).sum(dim=1)
        return self._mask_lut[pattern]

    def _refresh_reference(self) -> None:
        self._reference.load_state_dict(self.actor.state_dict())

    def _anchored(self) -> bool:
        """With ``training.guide.anchor`` the DWC reference is the behaviour-cloned actor for good (a trust region
        around the clone), not a lagging snapshot."""
        return self.guide is not None and self.guide.anchor and self._cloned_at is not None

    def _clone_guide(self) -> None:
        super()._clone_guide()
        self._refresh_reference()

    def _on_train_round(self) -> None:
        self._penalties, self._clipped = [], []
        if self.reference == "snapshot" and self.reference_refresh is None and not self._anchored():
            self._refresh_reference()  # the round's stable reference

    def _before_update(self) -> None:
        if (self.reference == "snapshot" and self.reference_refresh is not None and not self._anchored()
                and (self._n_updates - 1) % self.reference_refresh == 0):
            self._refresh_reference()

    def _actor_loss(self, obs) -> th.Tensor:
        mu = self.actor(obs)
        mask = self._mask(obs)
        if not self.dwc:  # TD3's loss; a masked wheel's action is held at its value without gradient
            action = mu * mask + mu.detach() * (1 - mask)
            return -self.critic.q1_forward(obs, action).mean()
        reference = self._reference if self.reference == "snapshot" or self._anchored() else self.actor_target
        with th.no_grad():
            mu_bar = reference(obs)
        loss, _, penalty, delta = dwc_actor_loss(self.critic.q1_forward, obs, mu, mu_bar, mask, self._eps,
                                                 self.alpha_is)
        self._penalties.append(penalty.detach())
        self._clipped.append((delta.detach().abs() > self._eps).float().mean(dim=0))
        return loss

    def _log(self, actor_losses, critic_losses) -> None:
        super()._log(actor_losses, critic_losses)
        if self._penalties:
            p = float(th.stack(self._penalties).mean())
            if p > 1.5 * self.dwc_penalty_target:  # DISC's adaptation of the IS weight
                self.alpha_is = min(self.alpha_is * 2.0, ALPHA_MAX)
            elif p < self.dwc_penalty_target / 1.5:
                self.alpha_is = max(self.alpha_is / 2.0, ALPHA_MIN)
            self.logger.record("dwc/penalty", p)
            self.logger.record("dwc/alpha_is", self.alpha_is)
            self.clip_fraction = th.stack(self._clipped).mean(dim=0).cpu().numpy()
            for d, frac in enumerate(self.clip_fraction):
                self.logger.record(f"dwc/clip_frac_rw{d}", float(frac))
