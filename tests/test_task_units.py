"""The direct task in the vehicle's units beyond TASK_KEYS: the initial wheel speeds about the scenario's own, the
training episodes covering the scenario's own case, each the paper's exactly on the paper vehicle (docs/envs.md,
"Task quantities in vehicle units"); the cubic map's exponent as a key; and a policy flown on another vehicle keeps
the env it was trained with."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ROOT

from attitude_rl.config.loading import resolve_scenario
from attitude_rl.config.train import load_train_config
from attitude_rl.envs.episodes import sample_episode
from attitude_rl.experiments.sweep import with_scenario
from attitude_rl.policy.action_layer import ActionLayer
from attitude_rl.policy.manifest import Ablations, env_overrides
from attitude_rl.units import RPM

DIRECT = ROOT / "configs" / "direct" / "td3hd.yaml"
FLEET = ROOT / "scenarios" / "fleet"


def task(vehicle: str | None):
    cfg = with_scenario(load_train_config(DIRECT), None if vehicle is None else str(FLEET / f"{vehicle}.yaml"))
    return cfg, resolve_scenario(cfg.scenario, env_overrides(cfg, Ablations(), False))


def test_the_paper_vehicle_keeps_the_papers_task():
    _, sc = task(None)
    assert sc.env.episode.max_initial_angle_deg == 60.0 and sc.env.episode.max_initial_rate_deg_s == 0.2
    assert "env.episode.max_initial_angle_deg" not in sc.derived_keys


def test_the_cubic_maps_exponent_is_a_key_and_the_layer_inverts_it():
    _, sc = task("cubesat-1u-three-wheels")
    assert sc.env.action_map_exponent is None and ActionLayer.from_scenario(sc).exponent == 3.0  # the cubic
    for p in (3.0, 4.5):
        env = sc.env.model_copy(update={"action_map_exponent": p})
        layer = ActionLayer.from_scenario(sc.model_copy(update={"env": env}))
        a = np.linspace(-1, 1, 41, dtype=np.float32)
        f = layer.mapped(a)
        assert np.all(np.diff(f) >= 0) and f[0] == -1.0 and f[-1] == 1.0
        assert abs(float(layer.mapped(np.float32([0.1]))[0]) - 0.1 ** p) < 1e-7  # a noise-sized action: 10^-p
        np.testing.assert_allclose(layer.unmapped(f.astype(float)), a, atol=1e-5)


def test_episodes_start_about_the_scenarios_own_wheel_speeds_and_reach_its_own_case():
    _, sc = task("hr16-750kg-near-limit")
    own = np.asarray(sc.wheels.initial_speed_rpm, float)
    spread = sc.env.episode.max_initial_wheel_speed_rpm
    rng = np.random.default_rng(0)
    speeds = np.array([sample_episode(sc, rng).Omega / RPM for _ in range(200)])
    assert np.all(np.abs(speeds - own) <= spread + 1e-6)
    assert np.all(np.abs(speeds) <= sc.wheels.per_wheel("max_speed_rpm") + 1e-6)
    assert abs(float(np.mean(speeds[:, 0])) - own[0]) < 0.2 * spread  # centred on the operating point
    # the own case starts 83 deg out at up to 0.115 deg/s: the training distribution reaches it
    assert sc.env.episode.max_initial_angle_deg == 83.0
    assert sc.env.episode.max_initial_rate_deg_s == pytest.approx(np.degrees(0.002))


def test_a_policy_flies_another_vehicle_with_the_env_it_learned():
    """The paper vehicle's direct TD3-HD flown on the 6U keeps the observation scale and action map it was trained
    with (not the 6U's derived ones); the 6U's own policy flies with the 6U's."""
    from attitude_rl.config import load_scenario
    from attitude_rl.experiments.registry import make_any_controller

    six = load_scenario(FLEET / "cubesat-6u-pyramid30.yaml")
    _, six_task = task("cubesat-6u-pyramid30")
    paper_policy = make_any_controller("td3hd-direct", [six])
    assert paper_policy.sc.env.observation.omega_resolution_rads == 1e-3
    assert paper_policy.sc.env.null_space_gain_nms == 2e-5
    own = make_any_controller(ROOT / "policies" / "fleet" / "cubesat-6u-pyramid30" / "td3hd.npz", [six])
    assert own.sc.env.observation.omega_resolution_rads == six_task.env.observation.omega_resolution_rads != 1e-3
