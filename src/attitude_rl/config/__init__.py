"""Scenario schema (pydantic), YAML loading with clear errors, and wheel presets."""

from attitude_rl.config.env import EnvConfig
from attitude_rl.config.loading import ScenarioError, load_scenario, scenario_from_dict
from attitude_rl.config.presets import WHEEL_PRESETS
from attitude_rl.config.scenario import (
    ControllerConfig,
    FaultConfig,
    FdirConfig,
    Scenario,
    WheelsConfig,
)

__all__ = [
    "ControllerConfig",
    "EnvConfig",
    "FaultConfig",
    "FdirConfig",
    "Scenario",
    "ScenarioError",
    "WHEEL_PRESETS",
    "WheelsConfig",
    "load_scenario",
    "scenario_from_dict",
]
