"""Training configuration files (``configs/*.yaml``): algorithm, task, hyperparameters, schedule."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any, Literal, get_args

from pydantic import Field, ValidationError

from attitude_rl.config.base import StrictModel
from attitude_rl.config.loading import ScenarioError, _describe, read_yaml

Algo = Literal["ppo", "a2c", "td3", "td3hd"]
ALGOS: tuple[str, ...] = get_args(Algo)  # the one list of algorithm names


class PolicyConfig(StrictModel):
    """``actor`` / ``critic`` hidden sizes (for TD3-HD ``actor`` is each wheel's sub-network); ``net_arch`` for
    PPO/A2C (shared by policy and value function)."""

    actor: list[int] = [256, 256]
    critic: list[int] = [256, 256]
    net_arch: list[int] = [64, 64]
    shared_actor: bool = False  # TD3-HD ablation: one actor network for all wheels


class HerConfig(StrictModel):
    enabled: bool = True
    n_sampled_goal: Annotated[int, Field(gt=0)] = 4
    goal_selection_strategy: Literal["future", "final", "episode"] = "future"


class DwcConfig(StrictModel):
    enabled: bool = True
    eps: Annotated[float, Field(gt=0)] = 0.2
    alpha_is: Annotated[float, Field(gt=0)] = 1.0
    penalty_target: Annotated[float, Field(gt=0)] = 0.1
    reference: Literal["snapshot", "target"] = "snapshot"
    # gradient steps between refreshes of the snapshot reference; null: at every training round (Algorithm 1)
    reference_refresh: Annotated[int, Field(gt=0)] | None = None


class TrainingConfig(StrictModel):
    steps: Annotated[int, Field(gt=0)] = 200_000
    checkpoint_every: Annotated[int, Field(gt=0)] = 10_000
    eval_every: Annotated[int, Field(gt=0)] = 10_000
    eval_duration_s: Annotated[float, Field(gt=0)] = 8000.0
    action_noise_std: Annotated[float, Field(ge=0)] = 0.1  # TD3 / TD3-HD exploration


class TrainConfig(StrictModel):
    algo: Algo
    source: str = ""  # where the hyperparameters come from
    scenario: str = "scenarios/paper.yaml"
    env: dict[str, Any] = {}
    n_envs: Annotated[int, Field(gt=0)] = 1
    hyperparameters: dict[str, Any] = {}
    policy: PolicyConfig = PolicyConfig()
    her: HerConfig = HerConfig()
    dwc: DwcConfig = DwcConfig()
    training: TrainingConfig = TrainingConfig()


def load_train_config(path: str | Path) -> TrainConfig:
    path = Path(path)
    data = read_yaml(path, "training config")
    if not isinstance(data, dict):
        raise ScenarioError(str(path), [f"the top level must be a mapping of keys, got {type(data).__name__}"])
    try:
        cfg = TrainConfig.model_validate(data)
    except ValidationError as exc:
        raise ScenarioError(str(path), [_describe(e, TrainConfig) for e in exc.errors()]) from None
    # a relative scenario path: from the working directory, else from the config's folder or the one above it
    scenario = Path(cfg.scenario)
    for base in (Path.cwd(), path.parent, path.parent.parent):
        if (base / scenario).exists():
            return cfg.model_copy(update={"scenario": str((base / scenario).resolve())})
    from attitude_rl.resources import SCENARIO_DIR, locate

    if (shipped := locate(scenario, SCENARIO_DIR)).exists():  # a shipped scenario, from any directory
        return cfg.model_copy(update={"scenario": str(shipped)})
    raise ScenarioError(str(path), [f"scenario: file {cfg.scenario} not found"])
