"""Environments: checkers, reward terms, HER relabelling, determinism, pickling, NaN, vec env, redistribution."""

import pickle

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env
from stable_baselines3.common.vec_env import DummyVecEnv, VecCheckNan

import attitude_rl.envs  # noqa: F401  (registers the ids)
from attitude_rl.envs import AttitudeEnv, AttitudeGoalEnv, make_vec, redistribution_weights

ALL_FAULTS = {"fault_probability": 1.0, "fault_kinds": ["unresponsive", "degraded", "stuck_torque", "friction"],
              "fault_time_fraction": [0.0, 0.3]}


@pytest.mark.parametrize("env_id", ["attitude_rl/RWFault-v0", "attitude_rl/RWFaultGoal-v0"])
def test_env_checkers(env_id):
    env = gym.make(env_id)
    check_env(env.unwrapped)
    sb3_check_env(env.unwrapped, warn=True)
    assert env.spec.max_episode_steps is None  # the env truncates its own episodes


@pytest.mark.parametrize("env_id", ["attitude_rl/RWFault-v0", "attitude_rl/RWFaultGoal-v0"])
def test_a_registered_id_runs_the_episodes_its_scenario_derives(env_id):
    """``gym.make`` with a scenario and env of its own runs episodes of that task's length (no 100-step TimeLimit
    of the paper's trajectories), truncated by the env itself."""
    env = gym.make(env_id, env={"episode": {"steps": 130, "fault_probability": 0.0}})
    env.reset(seed=0)
    zero = np.zeros(env.action_space.shape, np.float32)
    steps = 0
    while steps < 200:
        _, _, terminated, truncated, _ = env.step(zero)
        steps += 1
        if terminated or truncated:
            break
    assert truncated and not terminated and steps == 130


def test_extra_features_and_bad_config():
    env = AttitudeEnv(env={"observation": {"features": ["wheel_speeds", "wheel_availability", "previous_action"]}})
    check_env(env)
    assert env.observation_space.shape == (6 + 12,)
    from attitude_rl.config import ScenarioError

    with pytest.raises(ScenarioError, match="env.observation.features.0"):
        AttitudeEnv(env={"observation": {"features": ["temperature"]}})
    with pytest.raises(ScenarioError, match="env.rewrd"):
        AttitudeEnv(env={"rewrd": {}})


@pytest.mark.parametrize("kind", ["paper", "fine_pointing"])
def test_reward_terms_sum_exactly_to_reward(kind):
    env = AttitudeEnv(env={"reward": {"kind": kind}, "episode": ALL_FAULTS})
    env.reset(seed=3)
    names = {"paper": ["r1_error_reduction", "r2_rate_penalty", "r3_accuracy", "r_alive"],
             "fine_pointing": ["r_point", "r_rate", "r_effort", "r_alive"]}[kind]
    seen_penalty = False
    for _ in range(100):
        _, r, term, trunc, info = env.step(env.action_space.sample())
        total = 0.0
        for n in names:
            total += info[n]
        assert total == r
        seen_penalty |= kind == "paper" and info["r2_rate_penalty"] < 0
        if term or trunc:
            env.reset()
    assert kind != "paper" or seen_penalty


def test_action_rate_cost_penalises_changes_of_the_action_only():
    base = {"kind": "fine_pointing", "effort_weight": 0.0}
    a = np.full(4, 0.5, np.float32)
    b = np.array([-0.5, 0.5, 0.25, 0.5], np.float32)
    efforts = {}
    for w in (0.0, 0.2):
        env = AttitudeEnv(env={"reward": {**base, "action_rate_weight": w}, "episode": {"fault_probability": 0.0}})
        env.reset(seed=5)
        efforts[w] = [env.step(x)[4]["r_effort"] for x in (a, a, b)]
    assert efforts[0.0] == [0.0, 0.0, 0.0]
    first, held, changed = efforts[0.2]
    assert first == pytest.approx(-0.2 * np.mean(a.astype(float) ** 2))  # from a_(-1) = 0 at the first step
    assert held == 0.0  # the same action again costs nothing
    assert changed == pytest.approx(-0.2 * np.mean((b.astype(float) - a) ** 2))


def test_log_rate_term_charges_the_rate_on_the_error_scale():
    from attitude_rl.config.env import RewardConfig, TerminationConfig, alive_bonus, worst_step_charge
    from attitude_rl.envs.rewards import compute_reward

    rates = np.array([0.0, 0.01, 1.0, 10.0])
    lin = RewardConfig(kind="fine_pointing")
    log = RewardConfig(kind="fine_pointing", rate_term="log")
    _, t_lin = compute_reward(np.zeros(4), np.zeros(4), rates, None, lin)
    _, t_log = compute_reward(np.zeros(4), np.zeros(4), rates, None, log)
    np.testing.assert_allclose(t_lin["r_rate"], -0.1 * rates)  # the default is unchanged
    np.testing.assert_allclose(t_log["r_rate"], -np.log10(1.0 + rates / 0.01) / 4.0)
    assert t_log["r_rate"][2] == pytest.approx(-np.log10(101.0) / 4.0)  # 1 deg/s costs what a 1 deg error does
    _, t_point = compute_reward(np.ones(1), np.ones(1), np.zeros(1), None, log)
    assert t_log["r_rate"][2] == pytest.approx(t_point["r_point"][0])
    # the alive bonus covers the log term's worst charge (10 deg/s, the loss-of-control rate)
    worst = worst_step_charge(log, TerminationConfig())
    assert worst == pytest.approx(np.log10(18001.0) / 4 + np.log10(1001.0) / 4 + log.effort_weight)
    assert alive_bonus(log) > worst
    # in the env, the step's info carries the same term
    env = AttitudeEnv(env={"reward": {"kind": "fine_pointing", "rate_term": "log"},
                           "episode": {"fault_probability": 0.0}})
    env.reset(seed=2)
    _, r, _, _, info = env.step(np.zeros(4, np.float32))
    rate = np.degrees(np.linalg.norm(env.task.plant.X[3:6, 0]))
    assert info["r_rate"] == pytest.approx(-np.log10(1.0 + rate / 0.01) / 4.0)
    assert info["r_point"] + info["r_rate"] + info["r_effort"] + info["r_alive"] == r


def test_paper_reward_units():
    env = AttitudeEnv(env={"episode": {"fault_probability": 0.0}})
    _, info0 = env.reset(seed=0)
    _, r, _, _, info = env.step(np.zeros(4, np.float32))
    assert info["r1_error_reduction"] == pytest.approx(info0["error_deg"] - info["error_deg"], abs=1e-12)
    assert info["r3_accuracy"] == (0.01 if info["error_deg"] < 0.25 else -0.01)


def test_reset_seed_gives_identical_rollouts():
    env = AttitudeEnv(env={"episode": ALL_FAULTS})
    actions = np.random.default_rng(0).uniform(-1, 1, (60, 4)).astype(np.float32)
    runs = []
    for _ in range(2):
        obs, _ = env.reset(seed=42)
        traj = [obs]
        for a in actions:
            obs, r, term, trunc, _ = env.step(a)
            traj.append(np.append(obs, r))
            if term or trunc:
                break
        runs.append(traj)
    assert len(runs[0]) == len(runs[1])
    for a, b in zip(*runs, strict=True):
        np.testing.assert_array_equal(a, b)
    env.reset(seed=43)
    assert not np.array_equal(env.task.observation()[0], runs[0][0])


@pytest.mark.parametrize("cls", [AttitudeEnv, AttitudeGoalEnv])
def test_pickling(cls):
    env = cls()
    env.reset(seed=1)
    env.step(env.action_space.sample())
    clone = pickle.loads(pickle.dumps(env))
    a = np.full(4, 0.3, np.float32)
    o1 = env.step(a)[0]
    o2 = clone.step(a)[0]
    if isinstance(o1, dict):
        for k in o1:
            np.testing.assert_array_equal(o1[k], o2[k])
    else:
        np.testing.assert_array_equal(o1, o2)


def test_goal_env_observation_holds_no_goal_information():
    env = AttitudeGoalEnv()
    obs, _ = env.reset(seed=0)
    env.task.sigma_RN[0] = [0.2, -0.1, 0.05]  # another target: the observation part must not change
    assert np.array_equal(env._obs()["observation"], obs["observation"])


ALIVE_PAPER = 1.1 * (10.0 + 0.01)  # the paper reward's default alive bonus (docs/envs.md, "Termination")


def test_her_relabelled_rewards_equal_recomputed_rewards():
    """Relabel with future achieved goals (HER 'future'), then recompute from scratch for that goal."""
    env = AttitudeGoalEnv(env={"episode": {"fault_probability": 0.0, "max_initial_angle_deg": 5.0}})
    obs, _ = env.reset(seed=5)
    rng = np.random.default_rng(0)
    ach, rewards = [], []
    states = [env.task._sigma_BN[0].copy()]
    for _ in range(50):
        obs, r, term, trunc, info = env.step(rng.uniform(-0.2, 0.2, 4).astype(np.float32))
        ach.append(obs["achieved_goal"])
        rewards.append(r)
        states.append(env.task._sigma_BN[0].copy())
        assert r == env.compute_reward(obs["achieved_goal"], obs["desired_goal"], info)
    ach = np.array(ach)
    for t in range(0, 45, 5):
        future = rng.integers(t + 1, 50)
        goal = ach[future]
        relabelled = env.compute_reward(ach[t][None], goal[None], [{}])[0]
        # from scratch: the error of the true attitudes before and after step t to the new target
        from attitude_rl.dynamics.mrp import mrp_sub, principal_angle

        target = goal[3:6].astype(float)
        e_prev = np.degrees(principal_angle(mrp_sub(states[t].astype(np.float32).astype(float), target)))
        e = np.degrees(principal_angle(mrp_sub(states[t + 1].astype(np.float32).astype(float), target)))
        rate = np.degrees(np.linalg.norm(ach[t][6:9].astype(float)))
        want = (e_prev - e) + (-10.0 if rate > 1.0 else 0.0) + (0.01 if e < 0.25 else -0.01) + ALIVE_PAPER
        assert relabelled == pytest.approx(want, abs=1e-9)
    # a batch call gives the same as one-by-one calls
    batch = env.compute_reward(ach[:-1], ach[1:], [{}] * 49)
    one = [env.compute_reward(ach[i][None], ach[i + 1][None], [{}])[0] for i in range(49)]
    np.testing.assert_array_equal(batch, one)


def test_no_nan_over_random_actions_and_every_fault_kind():
    venv = VecCheckNan(make_vec(8, env={"episode": ALL_FAULTS}, seed=0), raise_exception=True)
    venv.reset()
    for _ in range(300):
        venv.step(np.random.default_rng().uniform(-1, 1, (8, 4)).astype(np.float32))
    dummy = VecCheckNan(DummyVecEnv([lambda: AttitudeEnv(env={"episode": ALL_FAULTS})]), raise_exception=True)
    dummy.reset()
    for _ in range(200):
        dummy.step(np.random.default_rng().uniform(-1, 1, (1, 4)).astype(np.float32))


def test_non_finite_or_misshapen_actions_are_refused_by_name():
    """A NaN action (a diverged network) is refused at the step with the time, before it reaches a wheel as a NaN
    torque (the truth model would then diverge and blame the simulation); a wrong-sized one names both sizes."""
    env = gym.make("attitude_rl/RWFault-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"spacecraft 0 at t = 0.000 s is not finite"):
        env.step(np.array([0.0, np.nan, 0.0, 0.0], np.float32))
    with pytest.raises(ValueError, match=r"one entry per wheel \(4\).*shape \(3,\)"):
        env.step(np.zeros(3, np.float32))
    venv = make_vec(3)
    venv.reset()
    bad = np.zeros((3, 4), np.float32)
    bad[2, 1] = np.inf
    venv.step_async(bad)
    with pytest.raises(ValueError, match="spacecraft 2"):
        venv.step_wait()
    env.reset(seed=0)
    assert np.isfinite(env.step(np.zeros(4, np.float32))[0]).all()  # and the env is usable after a refusal


def test_reset_options_are_refused_not_ignored():
    """The envs take no reset options (the episode distribution is the config's): one given is refused by name
    rather than ignored (``options={"initial_angle_deg": 5}`` drew the usual random episode)."""
    for env_id in ("attitude_rl/RWFault-v0", "attitude_rl/RWFaultGoal-v0"):
        env = gym.make(env_id)
        with pytest.raises(ValueError, match=r"reset options \['initial_angle_deg'\]: this environment takes none"):
            env.reset(seed=0, options={"initial_angle_deg": 5})
        env.reset(seed=0, options={})  # none given: fine
    venv = make_vec(2)
    venv.set_options({"fault_wheel": 1})
    with pytest.raises(ValueError, match="fault_wheel"):
        venv.reset()
    venv.set_options(None)
    assert venv.reset().shape[0] == 2


def test_vec_env_matches_single_env_and_autoresets():
    """Env i of the vec env, seeded seed + i, follows the single env seeded the same way, reset included."""
    n, seed = 4, 10
    venv = make_vec(n, env={"episode": {**ALL_FAULTS, "steps": 20}}, seed=seed)
    obs = venv.reset()
    singles = [AttitudeEnv(env={"episode": {**ALL_FAULTS, "steps": 20}}) for _ in range(n)]
    rngs = [np.random.default_rng(seed + i) for i in range(n)]
    for i, e in enumerate(singles):
        e.np_random = rngs[i]
        e.task.reset(np.array([0]), [e.np_random])
        np.testing.assert_allclose(e.task.observation()[0], obs[i], atol=1e-6)
    actions = np.random.default_rng(1).uniform(-0.3, 0.3, (45, n, 4)).astype(np.float32)
    n_done = 0
    for a in actions:
        obs, rew, dones, infos = venv.step(a)
        for i, e in enumerate(singles):
            o, r, term, trunc, _ = e.step(a[i])
            assert rew[i] == pytest.approx(r, abs=1e-5)
            if term or trunc:
                assert dones[i] and "terminal_observation" in infos[i]
                np.testing.assert_allclose(infos[i]["terminal_observation"], o, atol=1e-6)
                assert infos[i]["TimeLimit.truncated"] == trunc
                e.task.reset(np.array([0]), [e.np_random])
                o = e.task.observation()[0]
                n_done += 1
            np.testing.assert_allclose(obs[i], o, atol=1e-6)
    assert n_done >= n  # every env went through at least one autoreset


@pytest.mark.parametrize("wheel", [0, 1, 2, 3])
def test_redistribution_drops_renormalises_and_activates_backup(wheel):
    failed = np.zeros(4, bool)
    lam0 = redistribution_weights(failed, backup=[])
    np.testing.assert_array_equal(lam0, [1, 1, 1, 1])
    failed[wheel] = True
    lam = redistribution_weights(failed, backup=[])
    assert lam[wheel] == 0 and lam.sum() == pytest.approx(4.0)
    np.testing.assert_allclose(lam[~failed], 4 / 3)
    # with a backup: the backup is idle until a failure, then takes the failed wheel's share
    five = np.zeros(5, bool)
    np.testing.assert_array_equal(redistribution_weights(five, backup=[4]), [1, 1, 1, 1, 0])
    five[wheel] = True
    lam5 = redistribution_weights(five, backup=[4])
    want = np.ones(5)
    want[wheel] = 0
    np.testing.assert_array_equal(lam5, want)


def test_redistribution_in_env_uses_fdir_belief_only(paper):
    """In the env, the layer acts only once the flight software has flagged the wheel (not at the truth's time)."""
    env = AttitudeEnv(env={"redistribution": True, "episode": {"mode": "eval"}})
    env.reset(seed=0)
    applied = []
    for _ in range(3010):
        _, _, term, trunc, info = env.step(np.full(4, 0.001, np.float32))
        applied.append(info["fsw_failed"].copy())
    flags = np.array(applied)
    assert not flags[:2999].any()  # no flag before the fault at 3000 s
    first = np.argmax(flags[:, 0])
    assert flags[-1, 0] and 3000 <= first + 1 <= 3010


def test_render_rgb_array():
    env = AttitudeEnv(render_mode="rgb_array")
    env.reset(seed=0)
    for _ in range(5):
        env.step(env.action_space.sample())
    frame = env.render()
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.dtype == np.uint8


@pytest.mark.slow  # 143 s on a 2-core Zen 2 (one env stepped by gym); HER on the goal env is trained in CI by the
def test_td3_her_trains_on_goal_env():  # TD3-HD tests (test_agents.py, test_cli.py: SB3's HerReplayBuffer subclass)
    from stable_baselines3 import TD3, HerReplayBuffer

    env = gym.make("attitude_rl/RWFaultGoal-v0")
    model = TD3("MultiInputPolicy", env, replay_buffer_class=HerReplayBuffer,
                replay_buffer_kwargs={"n_sampled_goal": 4, "goal_selection_strategy": "future"},
                learning_starts=200, batch_size=64, policy_kwargs={"net_arch": [64, 64]}, seed=0, verbose=0)
    model.learn(total_timesteps=2000)
    assert model.num_timesteps == 2000


@pytest.mark.parametrize("goal", [False, True])
def test_batched_env_builds_without_warnings(goal):
    """SB3's VecEnv asks every env for ``render_mode``; the batched env answers (None) instead of a warning
    printed on every training run."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        venv = make_vec(2, goal=goal)
        venv.reset()
    assert venv.render_mode is None
