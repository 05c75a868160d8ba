"""Build the environments and SB3 models of a :class:`~attitude_rl.config.train.TrainConfig`."""

from __future__ import annotations

import os

import numpy as np
from gymnasium import spaces
from stable_baselines3 import A2C, PPO
from stable_baselines3.common.noise import NormalActionNoise
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv

from attitude_rl.agents.features import GoalErrorExtractor
from attitude_rl.agents.her import SharedInfoHerReplayBuffer
from attitude_rl.agents.policies import PerWheelMlpPolicy, PerWheelMultiInputPolicy
from attitude_rl.agents.td3hd import TD3HD, FastTD3
from attitude_rl.config.loading import ScenarioError, resolve_scenario
from attitude_rl.config.train import TrainConfig
from attitude_rl.envs import AttitudeEnv, AttitudeGoalEnv, make_vec
from attitude_rl.policy.manifest import Ablations, env_overrides

ALGO_CLASSES = {"ppo": PPO, "a2c": A2C, "td3": FastTD3, "td3hd": TD3HD}


def uses_goal_env(cfg: TrainConfig, ablations: Ablations) -> bool:
    return cfg.algo == "td3hd" and cfg.her.enabled and not ablations.no_her


def make_env(cfg: TrainConfig, ablations: Ablations = Ablations(), seed: int = 0, evaluation: bool = False,
             eval_duration_s: float | None = None) -> VecEnv:
    """The training (or evaluation: the scenario's own fault case) environment as an SB3 VecEnv."""
    if cfg.fleet is not None:
        return make_fleet_env(cfg, seed, evaluation, eval_duration_s)
    sc = resolve_scenario(cfg.scenario, env_overrides(cfg, ablations, evaluation))
    if evaluation and eval_duration_s is not None:  # validated as the scenario's own horizon would be
        try:
            sim = sc.simulation.with_duration(eval_duration_s)
        except ValueError as exc:
            raise ScenarioError(f"{cfg.scenario} with training.eval_duration_s = {eval_duration_s:g}", [str(exc)],
                                "evaluation") from None
        sc = sc.model_copy(update={"simulation": sim})
    if not evaluation and (cfg.algo in ("ppo", "a2c") or cfg.n_envs > 1):  # parallel episodes, one batched task
        return make_vec(cfg.n_envs, scenario=sc, seed=seed, goal=uses_goal_env(cfg, ablations))
    cls = AttitudeGoalEnv if uses_goal_env(cfg, ablations) else AttitudeEnv
    venv = DummyVecEnv([lambda: cls(scenario=sc)])
    venv.seed(seed)
    return venv


def fleet_scenarios(cfg: TrainConfig, seed: int) -> list:
    """The training vehicles of a fleet config (its ``env`` section on each): ``fleet.vehicles`` and the vehicles
    drawn around them from the run's seed (:func:`attitude_rl.config.vehicle_distribution.fleet_vehicles`)."""
    from attitude_rl.config.vehicle_distribution import fleet_vehicles
    from attitude_rl.resources import SCENARIO_DIR, locate

    f = cfg.fleet
    templates = [resolve_scenario(locate(v, SCENARIO_DIR), env_overrides(cfg, Ablations(), False))
                 for v in f.vehicles]
    return fleet_vehicles(templates, f.drawn_per_vehicle, seed, f.spread, f.rotation_deg)


def make_fleet_env(cfg: TrainConfig, seed: int, evaluation: bool, eval_duration_s: float | None):
    """A fleet config's env: its vehicles' training episodes, ``n_envs`` spread evenly; ``evaluation``: the
    config's ``scenario`` own case alone (one env), on the fleet's wheel slots."""
    from attitude_rl.envs.fleet import FleetGoalVecEnv

    if evaluation:
        sc = resolve_scenario(cfg.scenario, env_overrides(cfg, Ablations(), True))
        if eval_duration_s is not None:
            sc = sc.model_copy(update={"simulation": sc.simulation.with_duration(eval_duration_s)})
        venv = FleetGoalVecEnv([sc], 1, cfg.fleet.wheel_slots)
    else:
        vehicles = fleet_scenarios(cfg, seed)
        venv = FleetGoalVecEnv(vehicles, cfg.n_envs // len(vehicles), cfg.fleet.wheel_slots)
    venv.seed(seed)
    return venv


def availability_index(cfg: TrainConfig, ablations: Ablations, n_wheels: int) -> int | None:
    """Where the wheel-availability flags start in the (``observation`` part of the) observation."""
    sc = resolve_scenario(cfg.scenario, env_overrides(cfg, ablations, False))
    features = sc.env.observation.features
    if "wheel_availability" not in features:
        return None
    base = 3 if uses_goal_env(cfg, ablations) else 6
    return base + n_wheels * features.index("wheel_availability")


def action_mask_table(cfg: TrainConfig, ablations: Ablations) -> list[list[float]] | None:
    """DWC's mask per failure pattern where the task's backup carries a flagged wheel's torque (the flagged wheel's
    action is then the one in use, the backup's own is not), else None: the mask is the availability flags."""
    from attitude_rl.control.redistribution import action_mask_table as table
    from attitude_rl.policy.action_layer import ActionLayer

    sc = resolve_scenario(cfg.scenario, env_overrides(cfg, ablations, False))
    if "wheel_availability" not in sc.env.observation.features or not ActionLayer.from_scenario(sc).handover:
        return None
    return table(list(sc.wheels.backup), sc.wheels.gs_B, sc.wheels.per_wheel("max_torque_nm"))


def physical_memory_bytes() -> int:
    return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")


def check_buffer_memory(key: str, rows: int, env: VecEnv, both_obs: bool) -> None:
    """Refuse (``ValueError`` naming ``key``) a replay / rollout buffer of ``rows`` transitions of ``env`` that
    would take more than half of this machine's memory (float32 observations, ``both_obs``: and the next ones,
    actions, reward and flags), before SB3 allocates it."""
    obs = env.observation_space
    obs_n = sum(int(np.prod(s.shape)) for s in obs.spaces.values()) if isinstance(obs, spaces.Dict) else int(
        np.prod(obs.shape))
    row_bytes = 4 * ((2 if both_obs else 1) * obs_n + int(np.prod(env.action_space.shape)) + 4)
    need, have = rows * row_bytes, physical_memory_bytes()
    if need > have // 2:
        raise ValueError(f"{key}: {rows:,} transitions of {row_bytes} bytes need {need / 2**30:,.1f} GiB; this "
                         f"machine has {have / 2**30:.1f} GiB and a buffer may take half: at most "
                         f"{have // 2 // row_bytes:,} transitions")


def make_model(cfg: TrainConfig, env: VecEnv, seed: int, ablations: Ablations = Ablations(),
               tensorboard_log: str | None = None, steps: int | None = None):
    """The SB3 model of ``cfg`` on ``env``. The replay buffer is capped at the run's step count (a larger
    one would never fill and would only make checkpoints heavy). SB3 checks some hyperparameters with
    ``assert``: such a refusal is a ``ValueError`` here, like the others."""
    try:
        return _make_model(cfg, env, seed, ablations, tensorboard_log, steps)
    except AssertionError as exc:
        raise ValueError(f"hyperparameters: {' '.join(str(exc).split())}") from None


def _make_model(cfg: TrainConfig, env: VecEnv, seed: int, ablations: Ablations, tensorboard_log: str | None,
                steps: int | None):
    hp = dict(cfg.hyperparameters)
    common = dict(env=env, seed=seed, tensorboard_log=tensorboard_log, verbose=0)
    if cfg.algo in ("ppo", "a2c"):
        n_steps = hp.get("n_steps", 2048 if cfg.algo == "ppo" else 5)
        check_buffer_memory("hyperparameters.n_steps x n_envs", n_steps * env.num_envs, env, both_obs=False)
        return ALGO_CLASSES[cfg.algo](policy="MlpPolicy", policy_kwargs={"net_arch": cfg.policy.net_arch},
                                      **common, **hp)
    if steps is not None and "buffer_size" in hp:
        hp["buffer_size"] = int(min(hp["buffer_size"], max(steps, 1000)))
    check_buffer_memory("hyperparameters.buffer_size", int(hp.get("buffer_size", 1_000_000)), env, both_obs=True)
    if isinstance(hp.get("train_freq"), list):
        hp["train_freq"] = tuple(hp["train_freq"])
    n = env.action_space.shape[0]
    noise = NormalActionNoise(np.zeros(n), cfg.training.action_noise_std * np.ones(n))
    # Adam's multi-tensor ("foreach") implementation: one fused update instead of a loop over parameters
    policy_kwargs = {"net_arch": {"pi": cfg.policy.actor, "qf": cfg.policy.critic},
                     "optimizer_kwargs": {"foreach": True}}
    if cfg.algo == "td3":
        return FastTD3(policy="MlpPolicy", policy_kwargs=policy_kwargs, action_noise=noise,
                       guide=cfg.training.guide, **common, **hp)
    goal = uses_goal_env(cfg, ablations)
    if cfg.fleet is not None:
        return _make_fleet_model(cfg, env, hp, policy_kwargs, noise, common)
    if ablations.shared_actor or cfg.policy.shared_actor:
        policy = "MultiInputPolicy" if goal else "MlpPolicy"
    else:
        policy = PerWheelMultiInputPolicy if goal else PerWheelMlpPolicy
    if goal:
        sc = resolve_scenario(cfg.scenario, env_overrides(cfg, ablations, False))
        # the fine_pointing effort term travels in info (see AttitudeGoalEnv)
        _use_her(cfg, hp, policy_kwargs, env.num_envs, _decisions(sc), sc.env.observation.sigma_resolution,
                 copy_info=sc.env.reward.kind == "fine_pointing")
    d = cfg.dwc
    return TD3HD(policy=policy, policy_kwargs=policy_kwargs, action_noise=noise,
                 dwc=d.enabled and not ablations.no_dwc, dwc_eps=d.eps, alpha_is=d.alpha_is,
                 dwc_penalty_target=d.penalty_target, reference=d.reference, reference_refresh=d.reference_refresh,
                 availability_index=availability_index(cfg, ablations, n),
                 action_mask_table=action_mask_table(cfg, ablations), guide=cfg.training.guide, **common, **hp)


def _decisions(sc) -> int:
    """The decisions of one training episode of scenario ``sc`` (an action held ``action_hold_steps`` periods)."""
    return -(-sc.env.episode.steps // (sc.env.action_hold_steps or 1))


def _use_her(cfg: TrainConfig, hp: dict, policy_kwargs: dict, n_envs: int, decisions: int,
             sigma_resolution: float, copy_info: bool) -> None:
    """Set ``hp`` and ``policy_kwargs`` for HER (``cfg.her``) over goal envs whose episodes hold ``decisions``
    decisions: the replay buffer, the goal-error features and a ``learning_starts`` no earlier than the first
    episodes end (HER samples finished episodes only; the configured number wins when it is later)."""
    hp["replay_buffer_class"] = SharedInfoHerReplayBuffer
    hp["replay_buffer_kwargs"] = {"n_sampled_goal": cfg.her.n_sampled_goal,
                                  "goal_selection_strategy": cfg.her.goal_selection_strategy,
                                  "copy_info_dict": copy_info}
    hp["learning_starts"] = max(int(hp.get("learning_starts", 100)), n_envs * (decisions + 1))
    policy_kwargs["features_extractor_class"] = GoalErrorExtractor
    policy_kwargs["features_extractor_kwargs"] = {"sigma_resolution": sigma_resolution}


def _make_fleet_model(cfg: TrainConfig, env, hp: dict, policy_kwargs: dict, noise, common: dict):
    """TD3-HD with one actor network for every wheel slot (:class:`SharedWheelMultiInputPolicy`), HER over the
    fleet's episodes (each relabelled transition rewarded on its own vehicle), DWC masked by the wheels in use."""
    from attitude_rl.agents.policies import SharedWheelMultiInputPolicy

    # the vehicle and fine_pointing's effort travel in info
    _use_her(cfg, hp, policy_kwargs, env.num_envs, max(_decisions(e.scenario) for e in env.envs),
             env.scenario.env.observation.sigma_resolution, copy_info=True)
    d = cfg.dwc
    return TD3HD(policy=SharedWheelMultiInputPolicy, policy_kwargs=policy_kwargs, action_noise=noise,
                 dwc=d.enabled, dwc_eps=d.eps, alpha_is=d.alpha_is, dwc_penalty_target=d.penalty_target,
                 reference=d.reference, reference_refresh=d.reference_refresh,
                 availability_index=3,  # the in-use flags follow omega in `observation` (envs/fleet.py)
                 action_mask_table=None, guide=cfg.training.guide, **common, **hp)
