"""Disturbance rejection under a direct policy (control/torque_observer.py): the observer estimates the torque the
body feels beyond the command from the measurements alone, and the feedforward cancels it; off, the task is the
paper's to the last bit."""

import numpy as np
import pytest
from conftest import ROOT

from attitude_rl.config import ScenarioError, load_scenario
from attitude_rl.envs import AttitudeEnv

SIX = ROOT / "scenarios" / "fleet" / "cubesat-6u-pyramid30.yaml"


def _six(gravity_gradient: bool):
    sc = load_scenario(SIX)
    return sc.model_copy(update={"disturbances": sc.disturbances.model_copy(
        update={"gravity_gradient": gravity_gradient})})


def _fly(sc, env: dict, steps: int, action=None):
    episode = {"fault_probability": 0.0, "steps": steps, **env.get("episode", {})}
    e = AttitudeEnv(scenario=sc, env={**env, "episode": episode})
    e.reset(seed=0)
    a = np.zeros(e.action_space.shape, np.float32) if action is None else action
    out = [e.step(a) for _ in range(steps)]
    return e, out


def test_the_observer_estimates_a_constant_torque_from_the_measurements():
    """Zero actions on the 6U (constant torque, no gravity gradient): the estimate converges to the constant torque
    in body axes (the wheels deliver what is commanded; what the body feels beyond it is the disturbance)."""
    sc = _six(False)
    e, _ = _fly(sc, {"disturbance_rejection_s": 20.0}, 300)
    r_hat = e.unwrapped.task.action_layer.observer.r_hat[0]
    L = np.asarray(sc.disturbances.constant_torque_nm)
    assert np.linalg.norm(r_hat - L) < 0.1 * np.linalg.norm(L), (r_hat, L)


def test_the_feedforward_cancels_a_constant_torque_and_is_not_credited():
    """Zero actions with the feedforward: the body's rate stays far below its drift without it (the torque is
    cancelled); the agent's credited action stays zero (the effort term charges nothing)."""
    sc = _six(False)
    rates = {}
    for tau in (None, 5.0):
        env = {} if tau is None else {"disturbance_rejection_s": tau}
        e, _ = _fly(sc, {**env, "episode": {"max_initial_rate_deg_s": 0.0}}, 400)
        task = e.unwrapped.task
        rates[tau] = np.linalg.norm(task._omega[0])
        assert not task.prev_action.any()  # zero actions credited, whatever the layer added
    assert rates[5.0] < 0.05 * rates[None], rates


def test_a_residual_task_refuses_disturbance_rejection():
    with pytest.raises(ScenarioError, match="disturbance_rejection_s"):
        AttitudeEnv(env={"action_mode": "residual", "disturbance_rejection_s": 10.0})
    with pytest.raises(ScenarioError, match="disturbance_rejection_s"):
        AttitudeEnv(env={"disturbance_rejection_s": -1.0})


def test_off_it_is_the_task_without_it():
    """Unset (the default): the same rewards, bit for bit, as the task with no such key."""
    sc = _six(True)
    a = np.full(4, 0.3, np.float32)
    _, with_key = _fly(sc, {"disturbance_rejection_s": None}, 50, a)
    _, without = _fly(sc, {}, 50, a)
    assert [r for _, r, *_ in with_key] == [r for _, r, *_ in without]


def test_check_task_flies_the_pd_under_the_tasks_own_layer():
    """A direct task with disturbance rejection is checked with its PD flown as the task's own action (the
    feedforward added, as for any policy of the task) and `pid-fdir` as a zero residual without it; it passes."""
    from attitude_rl.config.loading import resolve_scenario
    from attitude_rl.config.train import load_train_config
    from attitude_rl.experiments.task_check import check_scenario
    from attitude_rl.policy.manifest import Ablations, env_overrides

    cfg = load_train_config(ROOT / "configs" / "direct" / "td3hd.yaml")
    sc = resolve_scenario(cfg.scenario, env_overrides(cfg, Ablations(), False))
    assert sc.env.disturbance_rejection_s == 10.0
    check = check_scenario(sc, n_episodes=4)
    names = [r.name for r in check.returns if r.role == "reference"]
    assert "pd (as the task's action)" in names and "pid-fdir (zero residual)" in names, names
    assert check.passed, check.message()


@pytest.mark.parametrize(("period_s", "reference_units", "tau_s"), [(1.0, True, 10.0), (0.5, True, 5.0),
                                                                     (0.5, False, 10.0)])
def test_the_observers_time_constant_is_a_number_of_control_periods(period_s, reference_units, tau_s):
    """In a task given in reference units the observer's time constant is the paper vehicle's number of control
    periods (10 s = 10 periods of 1 s): a vehicle flown at 0.5 s filters over 5 s; a number given outside reference
    units is used as given."""
    from attitude_rl.config.loading import resolve_scenario
    from attitude_rl.config.train import load_train_config
    from attitude_rl.policy.manifest import Ablations, env_overrides
    from attitude_rl.resources import PAPER_SCENARIO

    cfg = load_train_config(ROOT / "configs" / "direct" / "td3hd.yaml")
    data = resolve_scenario(PAPER_SCENARIO).model_dump()
    data["simulation"]["control_period_s"] = period_s
    env = {**env_overrides(cfg, Ablations(), False), "in_reference_units": reference_units}
    sc = resolve_scenario(data, env)
    assert sc.env.disturbance_rejection_s == pytest.approx(tau_s)
