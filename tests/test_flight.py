"""Flight mode (residual over ``pid-fdir``), the action layer in ``control/``, and noisy sensors in the training
envs."""

import numpy as np
import pytest
from conftest import PAPER, ROOT

from attitude_rl.config import load_scenario
from attitude_rl.config.env import EnvConfig
from attitude_rl.control.fault_unaware_pd import FaultUnawarePd
from attitude_rl.envs.task import AttitudeTask
from attitude_rl.envs.vec_env import make_vec
from attitude_rl.experiments.simulate import run_closed_loop
from attitude_rl.policy.action_layer import ActionLayer
from attitude_rl.policy.flight import PolicyController

FLIGHT_ENV = {"redistribution": False, "action_mode": "residual", "residual_base": "pid-fdir",
              "residual_scale": 0.1, "observation": {"features": ["wheel_availability", "wheel_speeds"]}}


class ConstantActor:
    """A stand-in policy that always commands ``value`` (no file, no network)."""

    goal = False
    action_dim = 4

    def __init__(self, value=0.0):
        self.value = value

    def act(self, obs):
        return np.full((np.atleast_2d(obs).shape[0], 4), self.value, np.float32)


def _manifest(env):
    return {"algo": "td3", "config": {"algo": "td3", "env": env}}


def _short(path, duration_s):
    sc = load_scenario(path)
    return sc.model_copy(update={"simulation": sc.simulation.model_copy(update={"duration_s": duration_s})})


@pytest.mark.parametrize("scenario", ["rw0-stuck-torque.yaml", "sensor-noise.yaml"])
def test_zero_residual_is_pid_fdir_to_the_last_bit(scenario):
    sc = _short(ROOT / "scenarios" / scenario, 3300.0)
    pid = run_closed_loop(sc, "pid-fdir")
    flight = run_closed_loop(sc, PolicyController(ConstantActor(0.0), _manifest(FLIGHT_ENV), sc))
    assert np.array_equal(pid.u_cmd, flight.u_cmd)
    assert np.array_equal(pid.sigma_BR, flight.sigma_BR)
    assert pid.events == flight.events
    assert pid.events or "noise" in scenario  # the stuck wheel was found


def test_a_residual_changes_the_torques_on_the_wheels_in_use_only():
    sc = _short(PAPER, 3300.0)
    pid = run_closed_loop(sc, "pid-fdir")
    flight = run_closed_loop(sc, PolicyController(ConstantActor(0.5), _manifest(FLIGHT_ENV), sc))
    assert not np.array_equal(pid.u_cmd, flight.u_cmd)
    after = flight.t_s > 3100.0  # RW0 (unresponsive at 3000 s) dropped: no residual goes to it
    assert np.all(flight.u_cmd[after, 0] == 0.0)


def test_flight_env_with_zero_actions_flies_the_pid_fdir_closed_loop():
    """The env's eval episode, zero residual: the truth model follows the closed loop of pid-fdir step by step."""
    sc = _short(ROOT / "scenarios" / "rw0-stuck-torque.yaml", 3100.0)
    ref = run_closed_loop(sc, "pid-fdir")
    task = AttitudeTask(sc.model_copy(update={"env": EnvConfig.model_validate(
        {**FLIGHT_ENV, "episode": {"mode": "eval"}})}))
    task.reset(np.array([0]), [np.random.default_rng(0)])
    per_log = round(sc.simulation.control_period_s / sc.simulation.log_period_s)
    for k in range(1, 3101):
        task.step(np.zeros((1, 4), np.float32))
        np.testing.assert_array_equal(task._sigma_BN[0], ref.sigma_BN[k * per_log])


def test_action_layer_over_pid_fdir_credits_the_residual():
    sc = load_scenario(PAPER)
    w = sc.wheels
    lay = ActionLayer(w.gs_B, w.per_wheel("max_torque_nm"), [], False, 0.0, "linear", "pid-fdir", 0.1)
    base = np.array([[1e-3, -2e-3, 0.0, 4.9e-3]])
    active = np.array([[True, True, False, True]])
    a, u = lay(np.array([[0.5, -1.0, 1.0, 1.0]], np.float32), None, np.zeros((1, 4)), pid_u_nm=base,
               pid_active=active)
    np.testing.assert_allclose(a, [[0.5, -1.0, 0.0, 1.0]])
    np.testing.assert_allclose(u, [[1e-3 + 2.5e-4, -2e-3 - 5e-4, 0.0, 5e-3]])  # the last one saturated
    a0, u0 = lay(np.zeros((1, 4), np.float32), None, np.zeros((1, 4)), pid_u_nm=base, pid_active=active)
    assert np.array_equal(u0, base) and not a0.any()
    with pytest.raises(ValueError, match="redistribution"):
        ActionLayer(w.gs_B, w.per_wheel("max_torque_nm"), [], True, 0.0, "linear", "pid-fdir")


def test_fault_unaware_pd_base_is_mrp_feedback_with_minimum_norm_allocation():
    sc = load_scenario(PAPER)
    base = FaultUnawarePd(sc)
    sigma, omega = np.array([[0.01, -0.02, 0.005]]), np.array([[1e-3, 0.0, -2e-3]])
    Lr = -(sc.controller.K_nm * sigma + sc.controller.P_nms * omega)
    u = base.torque(0.0, sigma, omega)
    np.testing.assert_allclose(-(sc.wheels.gs_B.T @ u[0]), Lr[0], rtol=1e-12)  # the body feels Lr


@pytest.mark.parametrize("bad, key", [({"residual_base": "pid-fdir", "redistribution": True}, "redistribution"),
                                      ({"residual_base": "pid-fdir"}, "action_mode")])
def test_flight_mode_settings_that_cannot_work_are_refused(bad, key):
    with pytest.raises(ValueError, match=key):
        EnvConfig.model_validate(bad)


def test_training_envs_see_noisy_sensors_and_are_rewarded_on_the_truth():
    noise = {"max_star_tracker_noise_arcsec": 10.0, "max_gyro_noise_rad_s": 1e-5, "max_gyro_bias_rad_s": 2e-5}
    ideal = make_vec(8, env={**FLIGHT_ENV, "episode": {"steps": 50}}, seed=3)
    noisy = make_vec(8, env={**FLIGHT_ENV, "episode": {"steps": 50, **noise}}, seed=3)
    ideal.reset(), noisy.reset()
    assert ideal.task.measurement.sigma_BN is ideal.task._sigma_BN  # ideal: the truth, no copy, no draws
    for _ in range(30):
        ideal.step(np.zeros((8, 4), np.float32))
        noisy.step(np.zeros((8, 4), np.float32))
    m, truth = noisy.task.measurement, noisy.task
    d_omega = m.omega_BN_B - truth._omega
    assert np.all(np.abs(d_omega) < 2e-5 + 6e-5) and np.any(d_omega != 0.0)
    angle = 4 * np.arctan(np.linalg.norm(m.sigma_BN - truth._sigma_BN, axis=1))  # small: ~ the angle between them
    assert np.all(angle < 6 * 10.0 * np.pi / 180 / 3600 * np.sqrt(3)) and np.any(angle > 0)
    # the episodes themselves (initial states, faults) are the same draws as with ideal sensors
    np.testing.assert_array_equal(ideal.task.sigma_RN, noisy.task.sigma_RN)
    assert noisy.task._st_arcsec.max() <= 10.0 and noisy.task._st_arcsec.min() >= 0.0


def test_residual_gate_leaves_fine_pointing_to_pid_fdir():
    sc = load_scenario(PAPER)
    w = sc.wheels
    lay = ActionLayer(w.gs_B, w.per_wheel("max_torque_nm"), [], False, 0.0, "linear", "pid-fdir", 0.25, (0.02, 0.2))
    base, active = np.full((3, 4), 1e-4), np.ones((3, 4), bool)
    errors_deg = np.array([0.019, 0.11, 5.0])
    sigma_BR = np.zeros((3, 3))
    sigma_BR[:, 0] = np.tan(np.radians(errors_deg) / 4.0)  # those pointing errors about x
    a, u = lay(np.ones((3, 4), np.float32), None, np.zeros((3, 4)), sigma_BR, pid_u_nm=base, pid_active=active)
    np.testing.assert_allclose(a[:, 0], [0.0, 0.5, 1.0], rtol=1e-6)
    assert np.array_equal(u[0], base[0])  # below the gate: pid-fdir's torques exactly
    # starting on target, pid-fdir keeps the error below the gate through the fault: a policy that always asks for
    # 0.7 of its authority changes nothing
    sc = _short(PAPER, 3300.0)
    sc = sc.model_copy(update={"initial": sc.initial.model_copy(update={"sigma_BN": [0.0, 0.0, 0.0],
                                                                        "omega_BN_B_rads": [0.0, 0.0, 0.0]})})
    env = {**FLIGHT_ENV, "residual_gate_deg": [0.02, 0.2]}
    pid = run_closed_loop(sc, "pid-fdir")
    gated = run_closed_loop(sc, PolicyController(ConstantActor(0.7), _manifest(env), sc))
    assert np.all(pid.err_deg < 0.02) and pid.events
    assert np.array_equal(pid.u_cmd, gated.u_cmd)


def test_domain_randomised_truth_differs_per_episode_and_flight_software_keeps_the_data_sheet():
    dr = {"inertia_variation": 0.2, "inertia_axis_deg": 10.0, "torque_limit_variation": 0.1,
          "disturbance_scale": [0.0, 3.0]}
    venv = make_vec(6, env={**FLIGHT_ENV, "episode": {"steps": 20, **dr}}, seed=5)
    venv.reset()
    plant = venv.task.plant
    P = np.stack([plant.params_of(k) for k in range(6)], axis=1)
    assert len({tuple(P[:9, k]) for k in range(6)}) == 6  # six inertias
    for k in range(6):
        J = P[:9, k].reshape(3, 3)
        m = np.linalg.eigvalsh(J)
        assert np.allclose(J, J.T) and np.all(m > 0) and np.all(2 * m <= m.sum() + 1e-15)
        nominal = np.linalg.eigvalsh(np.asarray(load_scenario(PAPER).spacecraft.inertia_kgm2))
        assert np.all(np.abs(m / nominal - 1) <= 0.2 + 1e-9) and np.any(J[~np.eye(3, dtype=bool)] != 0)
    # the flight software (the pid-fdir base's law) still uses the scenario's inertia
    np.testing.assert_array_equal(venv.task.pid.law.inertia, np.asarray(load_scenario(PAPER).spacecraft.inertia_kgm2))
    first = P.copy()
    for _ in range(25):  # through an autoreset: new episodes, new parameters
        venv.step(np.zeros((6, 4), np.float32))
    assert not np.array_equal(first, np.stack([plant.params_of(k) for k in range(6)], axis=1))
    with pytest.raises(ValueError, match="disturbance_scale"):
        EnvConfig.model_validate({"episode": {"disturbance_scale": [2.0, 1.0]}})


def test_spacecraft_with_their_own_parameters_fly_as_they_would_alone():
    """Per-spacecraft parameters (one kernel call each) give the batched kernel's numbers, to the last bit."""
    from dataclasses import replace

    from attitude_rl.dynamics.plant import PlantParams, SpacecraftPlant

    sc = load_scenario(PAPER)
    shared, own = SpacecraftPlant.from_scenario(sc, n=3), SpacecraftPlant.from_scenario(sc, n=3)
    for p in (shared, own):
        p.set_state([[0.1, 0.0, 0.0], [0.0, -0.2, 0.05], [0.0, 0.0, 0.3]], np.zeros((3, 3)), np.zeros((3, 4)),
                    *_rv(sc))
    nominal = PlantParams.from_scenario(sc)
    own.set_params(nominal)
    u = np.random.default_rng(0).uniform(-1e-3, 1e-3, (3, 4))
    for _ in range(20):
        shared.advance(u)
        own.advance(u)
    assert np.array_equal(shared.X, own.X) and np.array_equal(shared.u_applied_nm, own.u_applied_nm)
    heavier = replace(nominal, inertia_kgm2=1.2 * np.asarray(nominal.inertia_kgm2))
    own.set_params(heavier, index=slice(1, 2))
    for _ in range(20):
        shared.advance(u)
        own.advance(u)
    assert np.array_equal(shared.X[:, [0, 2]], own.X[:, [0, 2]]) and not np.array_equal(shared.X[:, 1], own.X[:, 1])


def _rv(sc):
    from attitude_rl.dynamics.orbit import elements_to_rv

    return elements_to_rv(sc.orbit)


class AlternatingActor(ConstantActor):
    """A stand-in policy whose command flips sign every step: the oscillation the residual monitor is for."""

    def act(self, obs):
        self.value = -self.value
        return super().act(obs)


def test_residual_monitor_trips_on_an_oscillating_residual_and_rearms_near_the_target():
    from attitude_rl.policy.monitor import ResidualMonitor

    mon = ResidualMonitor(2, max_action_rate=0.15, time_s=10.0, control_period_s=1.0, rearm_deg=0.02)
    for k in range(30):  # spacecraft 0: +-0.5 every step (rate 1.0); 1: a steady 0.5 (rate 0)
        mon.update(float(k), np.array([[0.5 * (-1) ** k] * 4, [0.5] * 4]), np.array([1.0, 1.0]))
    assert mon.tripped.tolist() == [True, False] and len(mon.trips[0]) == 1 and mon.trips[1] == []
    assert 1.0 <= mon.trips[0][0] <= 3.0  # filter 1 - 0.9^k of the rate 1.0 crosses 0.15 at the second step
    mon.update(30.0, np.zeros((2, 4)), np.array([0.5, 0.01]))  # far from the target: stays off
    assert mon.tripped.tolist() == [True, False]
    mon.update(31.0, np.zeros((2, 4)), np.array([0.01, 0.01]))  # back below the gate: re-armed, filter cleared
    assert mon.tripped.tolist() == [False, False] and mon.level[0] == 0.0


def _torque_tv(tr, t0, t1):
    w = (tr.t_s >= t0) & (tr.t_s <= t1)
    return float(np.abs(np.diff(tr.u_cmd[w], axis=0)).sum() / (t1 - t0))


def test_tripped_monitor_withdraws_the_residual_in_the_closed_loop():
    """An alternating +-1 residual over pid-fdir: with the monitor (the scenario's default) it trips within
    seconds and the wheel commands are as smooth as pid-fdir's from then on; without it they chatter."""
    sc = _short(PAPER, 300.0)
    off = sc.model_copy(update={"controller": sc.controller.model_copy(update={
        "residual_monitor": sc.controller.residual_monitor.model_copy(update={"max_action_rate": None})})})
    on_ctl = PolicyController(AlternatingActor(1.0), _manifest(FLIGHT_ENV), sc)
    on = run_closed_loop(sc, on_ctl)
    chatter = run_closed_loop(off, PolicyController(AlternatingActor(1.0), _manifest(FLIGHT_ENV), off))
    pid = run_closed_loop(sc, "pid-fdir")
    assert len(on_ctl.monitor.trips[0]) == 1 and on_ctl.monitor.trips[0][0] < 5.0
    assert _torque_tv(chatter, 10.0, 300.0) > 100 * _torque_tv(pid, 10.0, 300.0)
    assert _torque_tv(on, 10.0, 300.0) < 2 * _torque_tv(pid, 10.0, 300.0)


def test_shipped_flight_policy_is_quiet_after_a_stuck_wheel_saturates():
    """rw0-stuck-torque: after the fault (the stuck wheel reaches its speed limit ~70 s later and its torque stops)
    the shipped flight residual swings the wheel torques in a cycle unless the monitor withdraws it."""
    from attitude_rl.experiments.evaluate import make_any_controller

    sc = _short(ROOT / "scenarios" / "rw0-stuck-torque.yaml", 4000.0)
    off = sc.model_copy(update={"controller": sc.controller.model_copy(update={
        "residual_monitor": sc.controller.residual_monitor.model_copy(update={"max_action_rate": None})})})
    ctl = make_any_controller("td3hd-flight", [sc])
    on = run_closed_loop(sc, ctl)
    cycling = run_closed_loop(off, make_any_controller("td3hd-flight", [off]))
    pid = run_closed_loop(sc, "pid-fdir")
    from attitude_rl.dynamics.mrp import error_angle_deg

    assert any(3000.0 < t < 3200.0 for t in ctl.monitor.trips[0])
    assert _torque_tv(cycling, 3200.0, 4000.0) > 1e3 * _torque_tv(pid, 3200.0, 4000.0)
    assert _torque_tv(on, 3200.0, 4000.0) < 1e-3 * _torque_tv(cycling, 3200.0, 4000.0)
    late = on.t_s >= 3500.0  # fine pointing back (pid-fdir: 7e-05 deg; the shipped seed's cycle: 0.04 deg)
    assert float(np.max(error_angle_deg(on.sigma_BR[late]))) < 1e-3
    assert float(np.max(error_angle_deg(cycling.sigma_BR[late]))) > 0.01
