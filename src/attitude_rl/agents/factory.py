"""Build the environments and SB3 models of a :class:`~attitude_rl.config.train.TrainConfig`."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from stable_baselines3 import A2C, PPO
from stable_baselines3.common.noise import NormalActionNoise
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv

from attitude_rl.agents.features import GoalErrorExtractor
from attitude_rl.agents.her import SharedInfoHerReplayBuffer
from attitude_rl.agents.policies import PerWheelMlpPolicy, PerWheelMultiInputPolicy
from attitude_rl.agents.td3hd import TD3HD, FastTD3
from attitude_rl.config.train import TrainConfig
from attitude_rl.envs import AttitudeEnv, AttitudeGoalEnv, make_vec
from attitude_rl.envs.attitude_env import resolve_scenario

ALGO_CLASSES = {"ppo": PPO, "a2c": A2C, "td3": FastTD3, "td3hd": TD3HD}


@dataclass(frozen=True)
class Ablations:
    """TD3-HD switches (``--no-her``, ``--no-dwc``, ``--shared-actor``, ``--no-redistribution``)."""

    no_her: bool = False
    no_dwc: bool = False
    shared_actor: bool = False
    no_redistribution: bool = False


def _env_overrides(cfg: TrainConfig, ablations: Ablations, evaluation: bool) -> dict:
    env = {k: (dict(v) if isinstance(v, dict) else v) for k, v in cfg.env.items()}
    if ablations.no_redistribution:
        env["redistribution"] = False
    if evaluation:
        env["episode"] = {**env.get("episode", {}), "mode": "eval"}
    return env


def uses_goal_env(cfg: TrainConfig, ablations: Ablations) -> bool:
    return cfg.algo == "td3hd" and cfg.her.enabled and not ablations.no_her


def make_env(cfg: TrainConfig, ablations: Ablations = Ablations(), seed: int = 0, evaluation: bool = False,
             eval_duration_s: float | None = None) -> VecEnv:
    """The training (or evaluation: the scenario's own fault case) environment as an SB3 VecEnv."""
    sc = resolve_scenario(cfg.scenario, _env_overrides(cfg, ablations, evaluation))
    if evaluation and eval_duration_s is not None:
        sc = sc.model_copy(update={"simulation": sc.simulation.model_copy(update={"duration_s": eval_duration_s})})
    if not evaluation and (cfg.algo in ("ppo", "a2c") or cfg.n_envs > 1):  # parallel episodes, one batched task
        return make_vec(cfg.n_envs, scenario=sc, seed=seed, goal=uses_goal_env(cfg, ablations))
    cls = AttitudeGoalEnv if uses_goal_env(cfg, ablations) else AttitudeEnv
    venv = DummyVecEnv([lambda: cls(scenario=sc)])
    venv.seed(seed)
    return venv


def availability_index(cfg: TrainConfig, ablations: Ablations, n_wheels: int) -> int | None:
    """Where the wheel-availability flags start in the (``observation`` part of the) observation."""
    sc = resolve_scenario(cfg.scenario, _env_overrides(cfg, ablations, False))
    features = sc.env.observation.features
    if "wheel_availability" not in features:
        return None
    base = 3 if uses_goal_env(cfg, ablations) else 6
    return base + n_wheels * features.index("wheel_availability")


def make_model(cfg: TrainConfig, env: VecEnv, seed: int, ablations: Ablations = Ablations(),
               tensorboard_log: str | None = None, steps: int | None = None):
    """The SB3 model of ``cfg`` on ``env``. The replay buffer is capped at the run's step count (a larger
    one would never fill and would only make checkpoints heavy)."""
    hp = dict(cfg.hyperparameters)
    common = dict(env=env, seed=seed, tensorboard_log=tensorboard_log, verbose=0)
    if cfg.algo in ("ppo", "a2c"):
        return ALGO_CLASSES[cfg.algo](policy="MlpPolicy", policy_kwargs={"net_arch": cfg.policy.net_arch},
                                      **common, **hp)
    if steps is not None and "buffer_size" in hp:
        hp["buffer_size"] = int(min(hp["buffer_size"], max(steps, 1000)))
    if isinstance(hp.get("train_freq"), list):
        hp["train_freq"] = tuple(hp["train_freq"])
    n = env.action_space.shape[0]
    noise = NormalActionNoise(np.zeros(n), cfg.training.action_noise_std * np.ones(n))
    # Adam's multi-tensor ("foreach") implementation: one fused update instead of a loop over parameters
    policy_kwargs = {"net_arch": {"pi": cfg.policy.actor, "qf": cfg.policy.critic},
                     "optimizer_kwargs": {"foreach": True}}
    if cfg.algo == "td3":
        return FastTD3(policy="MlpPolicy", policy_kwargs=policy_kwargs, action_noise=noise, **common, **hp)
    goal = uses_goal_env(cfg, ablations)
    if ablations.shared_actor or cfg.policy.shared_actor:
        policy = "MultiInputPolicy" if goal else "MlpPolicy"
    else:
        policy = PerWheelMultiInputPolicy if goal else PerWheelMlpPolicy
    if goal:
        sc = resolve_scenario(cfg.scenario, _env_overrides(cfg, ablations, False))
        hp["replay_buffer_class"] = SharedInfoHerReplayBuffer
        hp["replay_buffer_kwargs"] = {"n_sampled_goal": cfg.her.n_sampled_goal,
                                      "goal_selection_strategy": cfg.her.goal_selection_strategy,
                                      # the fine_pointing effort term travels in info (see AttitudeGoalEnv)
                                      "copy_info_dict": sc.env.reward.kind == "fine_pointing"}
        policy_kwargs["features_extractor_class"] = GoalErrorExtractor
        policy_kwargs["features_extractor_kwargs"] = {"sigma_resolution": sc.env.observation.sigma_resolution}
    d = cfg.dwc
    return TD3HD(policy=policy, policy_kwargs=policy_kwargs, action_noise=noise,
                 dwc=d.enabled and not ablations.no_dwc, dwc_eps=d.eps, alpha_is=d.alpha_is,
                 dwc_penalty_target=d.penalty_target, reference=d.reference, reference_refresh=d.reference_refresh,
                 availability_index=availability_index(cfg, ablations, n), **common, **hp)
