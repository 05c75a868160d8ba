"""The direct task in the vehicle's units beyond TASK_KEYS: the initial wheel speeds about the scenario's own, the
training episodes covering the scenario's own case, each the paper's exactly on the paper vehicle (docs/envs.md,
"Task quantities in vehicle units"); the cubic map's exponent as a key; and a policy flown on another vehicle keeps
the env it was trained with."""

from __future__ import annotations

import json
from pathlib import Path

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


def task(vehicle: str | None, config: Path = DIRECT):
    cfg = with_scenario(load_train_config(config), None if vehicle is None else str(FLEET / f"{vehicle}.yaml"))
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
    assert paper_policy.sc.env.torque_authority == 1.0 != six_task.env.torque_authority  # as trained, not the 6U's
    file = ROOT / "policies" / "fleet" / "cubesat-6u-pyramid30" / "td3hd.npz"
    own = make_any_controller(file, [six])
    as_trained = json.loads(file.with_suffix(".json").read_text())["env_as_trained"]
    assert own.sc.env.observation.omega_resolution_rads == as_trained["observation"]["omega_resolution_rads"]
    assert own.sc.env.torque_authority == as_trained.get("torque_authority", 1.0)  # a manifest without it: 1


def test_a_direct_action_commands_the_papers_acceleration_per_period_at_most():
    """The torque authority: 1 on the paper vehicle and on every vehicle whose wheels do not out-accelerate the body
    beyond the paper vehicle's per control period; below 1 (the classical gains' torque bound) where they do, and
    the resolution-scaled numbers follow the commanded envelope. A residual's base keeps the whole limit."""
    from attitude_rl.config import load_scenario
    from attitude_rl.config.vehicle import task_scales

    _, paper = task(None)
    assert paper.env.torque_authority == 1.0
    for vehicle, capped in (("cubesat-1u-three-wheels", True), ("cubesat-6u-pyramid30", True),
                            ("hr16-750kg-near-limit", False), ("smallsat-150kg-six-wheels", False)):
        _, sc = task(vehicle)
        raw = load_scenario(FLEET / f"{vehicle}.yaml")
        s = task_scales(raw.spacecraft, raw.wheels, raw.simulation, raw.controller.pid)
        assert (sc.env.torque_authority < 1.0) == capped
        assert sc.env.torque_authority == pytest.approx(s.authority)
        if capped:  # the commanded envelope per period is the paper vehicle's: the paper's rate resolutions
            assert sc.env.observation.omega_resolution_rads == pytest.approx(1e-3)
            assert sc.env.reward.rate_resolution_deg_s == pytest.approx(0.01)
        layer = ActionLayer.from_scenario(sc)
        n = sc.wheels.n_wheels
        _, u = layer(np.ones((1, n), np.float32), np.zeros((1, n), bool), np.zeros((1, n)))
        active = ~np.isin(np.arange(n), list(sc.wheels.backup))
        np.testing.assert_allclose(u[0, active], (sc.wheels.per_wheel("max_torque_nm") * sc.env.torque_authority)[
            active], rtol=1e-6, atol=1e-3 * float(np.max(np.abs(u))))  # null-space damping of resting wheels: 0
    residual = resolve_scenario(FLEET / "cubesat-1u-three-wheels.yaml",
                                {"action_mode": "residual", "residual_base": "pd", "in_reference_units": True})
    assert residual.env.torque_authority == 1.0


def test_a_residual_task_refuses_a_torque_authority(tmp_path):
    import subprocess
    import sys

    cfg = tmp_path / "c.yaml"
    cfg.write_text("algo: td3hd\nscenario: scenarios/paper.yaml\nenv: {action_mode: residual, torque_authority: 0.5}\n")
    r = subprocess.run([sys.executable, "-m", "attitude_rl.cli", "check-task", "--config", str(cfg), "--episodes", "2"],
                       capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert "torque_authority" in r.stderr + r.stdout and "direct" in r.stderr + r.stdout


def test_check_task_flies_the_pd_as_the_direct_tasks_own_action_where_the_authority_is_capped():
    """Where a direct action commands less than the whole limit, the pd reference is the PD's torques given to the
    task's action layer: the torques the wheels then get are the PD's, up to the task's authority. The layer is
    called here outside the env's steps, so on the recipe without the disturbance observer (whose state those steps
    own)."""
    from attitude_rl.control.rate_limited_pd import FaultUnawarePdActions
    from attitude_rl.envs import make_vec
    from attitude_rl.experiments.task_check import check_scenario

    _, sc = task("cubesat-1u-three-wheels", ROOT / "configs/direct-ablation/td3hd-no-disturbance-rejection.yaml")
    assert sc.env.disturbance_rejection_s is None
    ref = FaultUnawarePdActions(sc)
    venv = make_vec(4, scenario=sc)
    venv.seed(0)
    venv.reset()
    for k in range(5):
        m = venv.task.measurement
        want = np.clip(ref.pd.torque(m.t_s, venv.task.measured_sigma_BR, m.omega_BN_B),
                       -venv.task.action_layer.action_torque_nm, venv.task.action_layer.action_torque_nm)
        failed = venv.task.fsw_failed.copy()
        a = ref(k, venv)
        got = venv.task.action_layer(np.asarray(a, np.float32), failed, np.zeros((4, sc.wheels.n_wheels)))[1]
        null_free = venv.task.action_layer.action_torque_nm * venv.task.action_layer.mapped(
            np.clip(np.asarray(a, np.float32), -1, 1))
        np.testing.assert_allclose(null_free, want, rtol=1e-4, atol=1e-9)
        assert got.shape == want.shape
        venv.step(np.asarray(a, np.float32))
    names = [r.name for r in check_scenario(sc, n_episodes=4).returns]
    assert "pd (as the task's action)" in names and "pd (zero residual)" not in names


def test_the_training_episodes_meet_the_scenarios_own_fault_kinds():
    """A task in reference units trains on the scenario's own fault kinds beside the config's; the paper vehicle's
    (unresponsive, as configured) is unchanged, and a task in the vehicle's own units is used as given."""
    _, paper = task(None)
    assert paper.env.episode.fault_kinds == ["unresponsive"]
    _, sc = task("smallsat-150kg-six-wheels")
    assert sc.env.episode.fault_kinds == ["unresponsive", "friction"]
    assert "env.episode.fault_kinds" in sc.derived_keys
    rng = np.random.default_rng(0)
    kinds = {f.kind for _ in range(200) for f in sample_episode(sc, rng).faults}
    assert kinds == {"unresponsive", "friction"}
    own = resolve_scenario(FLEET / "smallsat-150kg-six-wheels.yaml", {"episode": {"fault_kinds": ["unresponsive"]}})
    assert own.env.episode.fault_kinds == ["unresponsive"]


def test_a_slow_vehicle_decides_on_its_own_time_scale(tmp_path):
    """The decision interval: a direct task on a vehicle whose time scale holds k whole paper-vehicle periods holds
    each action for k control periods (the HR16 vehicle: 5; the paper vehicle and every vehicle up to twice its
    time scale: 1); a residual task decides every period, and refuses another value (exit 2, the key named)."""
    import subprocess
    import sys

    from attitude_rl.config.vehicle import task_scales

    for vehicle in (None, "cubesat-1u-three-wheels", "cubesat-3u-orthogonal-backup", "cubesat-6u-pyramid30",
                    "microsat-50kg-five-wheels-mtb", "smallsat-150kg-six-wheels", "hr16-750kg-near-limit"):
        _, sc = task(vehicle)
        s = task_scales(sc.spacecraft, sc.wheels, sc.simulation, sc.controller.pid)
        assert sc.env.action_hold_steps == max(1, int(np.floor(s.time)))
        assert (sc.env.action_hold_steps > 1) == (vehicle == "hr16-750kg-near-limit"), vehicle
    residual = resolve_scenario(FLEET / "hr16-750kg-near-limit.yaml",
                                {"action_mode": "residual", "residual_base": "pd", "in_reference_units": True})
    assert residual.env.action_hold_steps == 1
    cfg = tmp_path / "c.yaml"
    cfg.write_text("algo: td3hd\nscenario: scenarios/paper.yaml\nenv: {action_mode: residual, action_hold_steps: 2}\n")
    r = subprocess.run([sys.executable, "-m", "attitude_rl.cli", "check-task", "--config", str(cfg), "--episodes", "2"],
                       capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 2 and "Traceback" not in r.stderr and "action_hold_steps" in r.stderr + r.stdout
    cfg.write_text("algo: td3hd\nscenario: scenarios/paper.yaml\nenv: {action_hold_steps: 0}\n")
    r = subprocess.run([sys.executable, "-m", "attitude_rl.cli", "check-task", "--config", str(cfg), "--episodes", "2"],
                       capture_output=True, text=True, cwd=ROOT)
    out = r.stderr + r.stdout
    assert r.returncode == 2 and "Traceback" not in out and str(cfg) in out and "action_hold_steps" in out
    assert "greater than or equal to 1" in out


def test_a_held_action_flies_the_same_in_training_and_in_flight():
    """One env step of a task that holds actions for k periods advances k control periods; flown as flight
    software, the policy is asked once per k periods (its action held between), as in its training env."""
    from attitude_rl.config import load_scenario
    from attitude_rl.envs import make_vec
    from attitude_rl.experiments.simulate import run_closed_loop
    from attitude_rl.policy.flight import PolicyController, load_actor

    _, sc = task("hr16-750kg-near-limit")
    k = sc.env.action_hold_steps
    venv = make_vec(2, scenario=sc)
    venv.seed(0)
    venv.reset()
    t0 = venv.task.t_s
    venv.step(np.full((2, sc.wheels.n_wheels), 0.3, np.float32))
    assert venv.task.t_s == pytest.approx(t0 + k * sc.simulation.control_period_s)
    assert (venv.task.steps == k).all()

    class Counting:
        def __init__(self, actor):
            self.actor, self.goal, self.action_dim, self.calls = actor, actor.goal, actor.action_dim, 0

        def act(self, obs):
            self.calls += 1
            return self.actor.act(obs)

    actor, manifest = load_actor(ROOT / "policies" / "fleet" / "hr16-750kg-near-limit" / "td3hd.npz")
    own = load_scenario(FLEET / "hr16-750kg-near-limit.yaml")
    short = own.model_copy(update={"simulation": own.simulation.model_copy(update={"duration_s": 30.0})})
    calls = {}
    for hold in (1, k):
        man = {**manifest, "env_as_trained": {**manifest["env_as_trained"], "action_hold_steps": hold}}
        counting = Counting(actor)
        run_closed_loop(short, PolicyController(counting, man, short))
        calls[hold] = counting.calls
    assert calls[1] >= 30 and calls[k] == -(-calls[1] // k)  # a decision every k control periods from t = 0


def test_a_policy_decides_as_often_as_it_was_trained_to():
    """A manifest without ``env_as_trained`` (a run older than the key) decided every control period and flies so
    on the HR16 vehicle, whose direct task now derives a 5-period interval; a model validated while it trains
    flies with the interval its task derives (its manifest carries the env it trains in)."""
    from attitude_rl.config import load_scenario
    from attitude_rl.experiments.validation import training_manifest
    from attitude_rl.policy.manifest import policy_scenario

    cfg, sc = task("hr16-750kg-near-limit")
    own = load_scenario(FLEET / "hr16-750kg-near-limit.yaml")
    shipped = json.loads((ROOT / "policies" / "fleet" / "hr16-750kg-near-limit" / "td3hd.json").read_text())
    old = {k: v for k, v in shipped.items() if k != "env_as_trained"}
    assert sc.env.action_hold_steps == 5
    assert policy_scenario(shipped, own).env.action_hold_steps == 5  # as trained
    assert policy_scenario(old, own).env.action_hold_steps == 1
    assert policy_scenario(training_manifest(cfg), own).env.action_hold_steps == 5
    elsewhere = {**old, "config": {**old["config"], "scenario": "no-such-vehicle.yaml"}}  # its vehicle not at hand
    assert policy_scenario(elsewhere, own).env.action_hold_steps == 1
