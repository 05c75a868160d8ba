"""Learned controllers as flight software: the policy controller reproduces its env, the action layer
(cubic map, null-space damping), the goal features and the HER-exact fine_pointing reward."""

import json

import numpy as np
import pytest
import torch as th
import yaml
from conftest import ROOT

from attitude_rl.agents.factory import make_env, make_model
from attitude_rl.agents.features import GoalErrorExtractor
from attitude_rl.agents.trusted import TorchActor, load_policy
from attitude_rl.config import load_scenario
from attitude_rl.config.loading import resolve_scenario
from attitude_rl.config.train import TrainConfig
from attitude_rl.control.null_space import NullSpaceDamping, null_space_projector
from attitude_rl.envs import AttitudeEnv, AttitudeGoalEnv
from attitude_rl.envs.episodes import sample_episode
from attitude_rl.experiments.simulate import run_closed_loop
from attitude_rl.policy.action_layer import ActionLayer
from attitude_rl.policy.flight import PolicyController
from attitude_rl.policy.manifest import Ablations, PolicyError

PAPER = ROOT / "scenarios" / "paper.yaml"
SHIPPED_ENV = {"reward": {"kind": "fine_pointing"}, "action_map": "cubic", "null_space_gain_nms": 2e-5,
               "episode": {"max_initial_angle_deg": 60.0, "initial_angle_distribution": "log_uniform"}}


def _cfg(algo: str, **env) -> TrainConfig:
    e = {**SHIPPED_ENV, **env}
    hp = {"learning_starts": 101, "buffer_size": 2000, "batch_size": 16}
    return TrainConfig(algo=algo, scenario=str(PAPER), env=e, hyperparameters=hp,
                       policy={"actor": [16], "critic": [16, 16]})


def _policy(algo, tmp_path, **env):
    cfg = _cfg(algo, **env)
    model = make_model(cfg, make_env(cfg), seed=3)
    model.learn(130)  # weights moved off the initialisation (30 gradient steps)
    path = tmp_path / f"{algo}.zip"
    model.save(path)
    path.with_suffix(".json").write_text(json.dumps({"algo": algo, "config": cfg.model_dump(), "ablations": {},
                                                     "seed": 3}))
    return cfg, path


@pytest.mark.parametrize("algo,env", [("td3", {}), ("td3hd", {"redistribution": True,
                                                              "observation": {"features": ["wheel_availability"]}}),
                                      ("td3hd", {"redistribution": True, "disturbance_rejection_s": 5.0,
                                                 "observation": {"features": ["wheel_availability"]}})])
def test_policy_controller_flies_exactly_as_its_env(tmp_path, algo, env):
    """The same policy in the closed loop (flight-software view: measurement, guidance, own FDIR) and in its
    eval env gives the same pointing errors step for step, through a fault."""
    cfg, path = _policy(algo, tmp_path, **env)
    model, manifest = load_policy(path)
    sc = load_scenario(PAPER)
    sc = sc.model_copy(update={"faults": [sc.faults[0].model_copy(update={"start_s": 5.0})],
                               "simulation": sc.simulation.model_copy(update={"duration_s": 40.0})})
    tr = run_closed_loop(sc, PolicyController(TorchActor(model), manifest, sc))
    file = tmp_path / "early-fault.yaml"
    file.write_text(yaml.safe_dump(sc.model_dump(mode="json")))
    venv = make_env(cfg.model_copy(update={"scenario": str(file)}), Ablations(), evaluation=True, eval_duration_s=40.0)
    obs, errs = venv.reset(), []
    for _ in range(40):
        a, _ = model.predict(obs, deterministic=True)
        obs, _, dones, infos = venv.step(a)
        if dones[0]:
            break
        errs.append(infos[0]["error_deg"])
    assert len(errs) >= 15, "the episode ended before the fault was detected (t = 10 s)"
    np.testing.assert_allclose(tr.err_deg[1:len(errs) + 1], errs, rtol=1e-9, atol=1e-12)


def test_policy_file_errors(tmp_path):
    with pytest.raises(PolicyError, match="no such policy"):
        load_policy(tmp_path / "none.zip")
    (tmp_path / "p.zip").write_bytes(b"")
    with pytest.raises(PolicyError, match="manifest"):
        load_policy(tmp_path / "p.zip")


def test_null_space_damping_makes_no_body_torque_and_damps_wheels():
    sc = load_scenario(PAPER)
    G = sc.wheels.gs_B.T
    ns = NullSpaceDamping(sc.wheels.gs_B, 1e-4)
    Omega = np.array([[100.0, -50.0, 20.0, 7.0]])
    u = ns.torque(Omega, np.ones(4, bool))
    np.testing.assert_allclose(G @ u[0], 0.0, atol=1e-18)
    N = null_space_projector(sc.wheels.gs_B, np.ones(4, bool))
    assert u[0] @ (N @ Omega[0]) < 0  # opposes the null-space part of the speeds
    assert np.allclose(ns.torque(Omega, np.array([False, True, True, True])), 0.0)  # 3 wheels: no null space


def test_action_layer_cubic_map_redistribution_and_limits():
    sc = load_scenario(PAPER)
    lay = ActionLayer(sc.wheels.gs_B, np.full(4, 0.005), [], True, 0.0, "cubic")
    a, u = lay(np.array([[0.5, -1.0, 0.1, 0.0]], np.float32), np.array([[False, False, True, False]]),
               np.zeros((1, 4)))
    np.testing.assert_allclose(a, [[0.125 * 4 / 3, -1.0, 0.0, 0.0]], rtol=1e-6)
    np.testing.assert_allclose(u, a * 0.005, rtol=1e-6)
    with pytest.raises(ValueError, match="action_map"):
        ActionLayer(sc.wheels.gs_B, np.full(4, 0.005), [], True, 0.0, "square")


def test_a_switched_in_backup_carries_the_flagged_wheels_body_torque():
    """3U: three orthogonal wheels and a skewed backup. With RW0 flagged the action's body torque is the one it
    commanded before the fault (the backup's own action unused); ``own_action`` drives the backup by its own
    action (eq. 7 read literally); the inverse takes wanted fractions back to the action that commands them."""
    sc = load_scenario(ROOT / "scenarios/fleet/cubesat-3u-orthogonal-backup.yaml")
    gs, T = sc.wheels.gs_B, sc.wheels.per_wheel("max_torque_nm")
    a = np.array([[0.3, 0.1, -0.2, 0.9]], np.float32)
    flagged = np.array([[True, False, False, False]])
    lay = ActionLayer(gs, T, [3], True, 0.0, "linear")
    out, u = lay(a, flagged, np.zeros((1, 4)))
    np.testing.assert_allclose(gs.T @ u[0], gs.T @ (np.array([0.3, 0.1, -0.2, 0.0]) * T), rtol=1e-6)
    assert u[0, 0] == 0.0 and u[0, 3] > 0
    out_n, _ = lay(a, np.zeros((1, 4), bool), np.zeros((1, 4)))  # no flag: eq. 7, the backup idle
    np.testing.assert_allclose(out_n, [[0.3, 0.1, -0.2, 0.0]], rtol=1e-6)
    literal = ActionLayer(gs, T, [3], True, 0.0, "linear", backup_handover="own_action")
    np.testing.assert_allclose(literal(a, flagged, np.zeros((1, 4)))[0], [[0.0, 0.1, -0.2, 0.9]], rtol=1e-6)
    back = lay.redistribution_inverse(out.astype(float), flagged)
    np.testing.assert_allclose(lay(back.astype(np.float32), flagged, np.zeros((1, 4)))[0], out, atol=1e-6)
    with pytest.raises(ValueError, match="backup_handover"):
        ActionLayer(gs, T, [3], True, 0.0, "linear", backup_handover="literal")
    from attitude_rl.control.redistribution import action_mask_table

    table = action_mask_table([3], gs, T)  # DWC's mask follows the actions in use: RW0's in, the backup's own out
    assert table[0] == [1, 1, 1, 1] and table[1] == [1, 1, 1, 0] and table[8] == [1, 1, 1, 0]
    # check-task's references through the recipe's own layer (cubic map, authority, hand-over): the torques come back
    from types import SimpleNamespace

    from attitude_rl.config.loading import resolve_scenario
    from attitude_rl.control.rate_limited_pd import task_action

    env = yaml.safe_load((ROOT / "configs/direct/td3hd.yaml").read_text())["env"]
    env["disturbance_rejection_s"], env["null_space_gain_nms"] = None, 0.0
    three_u = ROOT / "scenarios/fleet/cubesat-3u-orthogonal-backup.yaml"
    recipe = ActionLayer.from_scenario(resolve_scenario(three_u, env))
    u = np.array([[0.0, 0.2, -0.1, 0.15]]) * recipe.action_torque_nm  # pid-fdir's kind of torques, RW0 out
    task = SimpleNamespace(action_layer=recipe, measurement=None, fsw_failed=flagged[0])
    np.testing.assert_allclose(recipe(task_action(u, task).astype(np.float32), flagged, np.zeros((1, 4)))[1], u,
                               rtol=1e-5, atol=1e-12)
    plain = ActionLayer(gs, T, [3], False, 0.0, "linear")  # no FDIR under the policy: the backup stays idle
    for flags in (np.zeros((1, 4), bool), flagged):
        credited, u = plain(a, flags, np.zeros((1, 4)))
        np.testing.assert_allclose(u, [[0.3 * T[0], 0.1 * T[1], -0.2 * T[2], 0.0]], rtol=1e-6)
        assert credited[0, 3] == 0.0


def test_env_applies_the_cubic_map():
    env = AttitudeEnv(scenario=str(PAPER), env={"action_map": "cubic"})
    env.reset(seed=0)
    env.step(np.array([0.5, 0.5, -0.2, 1.0], np.float32))
    np.testing.assert_allclose(env.task.plant.u_applied_nm[0], [0.125 * 0.005, 0.125 * 0.005, -0.008 * 0.005,
                                                                  0.005], rtol=1e-5)


def test_goal_env_fine_pointing_reward_is_her_exact():
    env = AttitudeGoalEnv(scenario=str(PAPER), env={"reward": {"kind": "fine_pointing"}})
    obs, _ = env.reset(seed=1)
    rng = np.random.default_rng(0)
    for _ in range(5):
        obs, r, _, _, info = env.step(rng.uniform(-1, 1, 4).astype(np.float32))
        assert r == env.compute_reward(obs["achieved_goal"], obs["desired_goal"], info)
        assert r == info["r_point"] + info["r_rate"] + info["r_effort"] + info["r_alive"] and info["r_effort"] < 0
    batch = env.compute_reward(np.stack([obs["achieved_goal"]] * 3), np.stack([obs["desired_goal"]] * 3),
                               np.array([info] * 3))
    np.testing.assert_array_equal(batch, [r] * 3)
    with pytest.raises(ValueError, match="copy_info_dict"):
        env.compute_reward(obs["achieved_goal"], obs["desired_goal"], {})


def test_goal_error_features_equal_the_plain_env_observation():
    """The extractor recomputes the plain env's scaled attitude error from the goal vectors."""
    genv = AttitudeGoalEnv(scenario=str(PAPER))
    obs, _ = genv.reset(seed=4)
    for _ in range(3):
        obs, *_ = genv.step(np.full(4, 0.3, np.float32))
    ext = GoalErrorExtractor(genv.observation_space)
    feats = ext({k: th.as_tensor(v)[None] for k, v in obs.items()})[0].numpy()
    plain = genv.task.observation()[0]
    np.testing.assert_allclose(feats[:3], plain[:3], atol=2e-4)  # float32 goal vectors
    np.testing.assert_array_equal(feats[3:], plain[3:])
    relabelled = dict(obs, desired_goal=obs["achieved_goal"])
    np.testing.assert_allclose(ext({k: th.as_tensor(v)[None] for k, v in relabelled.items()})[0, :3].numpy(), 0.0,
                               atol=1e-6)


def test_log_uniform_initial_errors_and_rates():
    sc = resolve_scenario(str(PAPER), {"episode": {"max_initial_angle_deg": 60.0,
                                                   "initial_angle_distribution": "log_uniform"}})
    rng = np.random.default_rng(0)
    eps = [sample_episode(sc, rng) for _ in range(2000)]
    ang = np.degrees(4 * np.arctan(np.linalg.norm([e.sigma_BN for e in eps], axis=1)))
    assert ang.min() >= 0.0099 and ang.max() <= 60.0 + 1e-9
    assert abs(np.median(np.log(ang)) - 0.5 * (np.log(0.01) + np.log(60.0))) < 0.3  # log-uniform median
    rate = np.degrees(np.abs([e.omega_BN_B for e in eps])).max(axis=1)
    assert np.all(rate <= 0.2 * ang / 60.0 + 1e-12)


def test_residual_mode_with_zero_action_is_the_fault_unaware_pd():
    sc = load_scenario(PAPER)
    sc = sc.model_copy(update={"faults": [sc.faults[0].model_copy(update={"start_s": 200.0})],
                               "simulation": sc.simulation.model_copy(update={"duration_s": 400.0})})
    pd = run_closed_loop(sc, "pd")
    env = AttitudeEnv(scenario=sc, env={"action_mode": "residual", "episode": {"mode": "eval"},
                                        "termination": {"max_rate_deg_s": 100.0}})
    env.reset(seed=0)
    e = [env.step(np.zeros(4, np.float32))[4]["error_deg"] for _ in range(400)]
    np.testing.assert_allclose(e, pd.err_deg[1:], rtol=1e-6)  # the PD torque passes through float32 actions
    assert pd.err_deg[300] > 2 * pd.err_deg[150]  # the fault at 200 s is in the compared window
