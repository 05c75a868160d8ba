"""Off-policy training on parallel episodes: the goal-conditioned vec env, the cheaper update, DWC's reference
schedule."""

import sys

import numpy as np
import pytest
import torch as th
from conftest import ROOT

from attitude_rl.agents.factory import make_env, make_model
from attitude_rl.envs import AttitudeGoalEnv
from attitude_rl.envs.vec_env import AttitudeGoalVecEnv, make_vec

sys.path.insert(0, str(ROOT / "tests"))
from test_agents import small_cfg  # noqa: E402

FINE = {"reward": {"kind": "fine_pointing"}, "episode": {"steps": 20, "fault_probability": 0.5}}


def test_goal_vec_env_matches_single_goal_envs_and_relabels_exactly():
    """Env i of the goal vec env (seed + i) follows a goal env seeded the same way, autoreset included; and
    ``compute_reward`` through ``env_method`` (as SB3's HER calls it) equals the step reward."""
    n, seed = 3, 5
    venv = make_vec(n, env=FINE, seed=seed, goal=True)
    assert isinstance(venv, AttitudeGoalVecEnv)
    obs = venv.reset()
    singles = []
    for i in range(n):
        e = AttitudeGoalEnv(env=FINE)
        o, _ = e.reset(seed=seed + i)
        for k in o:
            np.testing.assert_array_equal(o[k], obs[k][i])
        singles.append(e)
    actions = np.random.default_rng(2).uniform(-0.5, 0.5, (45, n, 4)).astype(np.float32)
    n_done = 0
    for a in actions:
        obs, rew, dones, infos = venv.step(a)
        for i, e in enumerate(singles):
            o, r, term, trunc, info = e.step(a[i])
            assert rew[i] == pytest.approx(r, abs=1e-6)
            if term or trunc:
                assert dones[i] and infos[i]["TimeLimit.truncated"] == trunc
                for k in o:
                    np.testing.assert_array_equal(infos[i]["terminal_observation"][k], o[k])
                o, _ = e.reset()
                n_done += 1
            for k in o:
                np.testing.assert_array_equal(obs[k][i], o[k])
        nxt = {k: v.copy() for k, v in obs.items()}  # the step's next observation (the terminal one if done)
        for i in np.flatnonzero(dones):
            for k in nxt:
                nxt[k][i] = infos[i]["terminal_observation"][k]
        relabelled = venv.env_method("compute_reward", nxt["achieved_goal"], nxt["desired_goal"], infos,
                                     indices=[0])[0]
        np.testing.assert_allclose(relabelled, rew, rtol=1e-6, atol=1e-6)
    assert n_done >= n


def test_fast_update_equals_sb3s_td3_update():
    """FastTD3.train (fused Polyak, no per-step sync, foreach Adam) takes the same steps as SB3's TD3.train."""
    from stable_baselines3 import TD3

    cfg = small_cfg(learning_starts=300)
    c = cfg.model_copy(update={"algo": "td3", "env": {}})
    models = []
    for _ in range(2):
        th.manual_seed(0)
        m = make_model(c, make_env(c, seed=0), seed=0, steps=2000)
        m.learn(400)
        models.append(m)
    fast, ref = models
    th.manual_seed(1)
    fast.replay_buffer.sample = _fixed_sampler(fast.replay_buffer)
    ref.replay_buffer.sample = _fixed_sampler(ref.replay_buffer)
    th.manual_seed(7)
    fast.train(40, 64)
    th.manual_seed(7)
    TD3.train(ref, 40, 64)
    for (k, a), (_, b) in zip(fast.policy.state_dict().items(), ref.policy.state_dict().items(), strict=True):
        np.testing.assert_allclose(a.numpy(), b.numpy(), rtol=1e-5, atol=1e-6, err_msg=k)
    assert fast._n_updates == ref._n_updates


def _fixed_sampler(buf):
    """The same batches for both models (their replay buffers hold the same transitions)."""
    rng = np.random.default_rng(0)
    original = buf.sample

    def sample(batch_size, env=None):
        np.random.seed(int(rng.integers(2**31)))
        return original(batch_size, env=env)

    return sample


class _WatchClip:
    """An SB3 callback recording TD3-HD's DWC clip fraction after every step."""

    def __new__(cls):
        from stable_baselines3.common.callbacks import BaseCallback

        class Watch(BaseCallback):
            def __init__(self):
                super().__init__()
                self.fracs = []

            def _on_step(self):
                if getattr(self.model, "clip_fraction", None) is not None:
                    self.fracs.append(float(np.mean(self.model.clip_fraction)))
                return True

        return Watch()


def test_td3hd_trains_on_parallel_episodes_and_dwc_still_binds():
    """With one gradient step per call (the vectorised setting), a snapshot refreshed every K gradient steps
    keeps DWC binding (a reference re-taken at every call would give Delta = 0: nothing ever clipped)."""
    n = 8
    base = small_cfg(train_freq=1, gradient_steps=1, batch_size=64, learning_starts=n * 110)
    clip = {}
    for refresh in (None, 25):
        cfg = base.model_copy(update={"n_envs": n, "dwc": base.dwc.model_copy(update={"eps": 0.002,
                                                                                     "reference_refresh": refresh})})
        env = make_env(cfg, seed=0)
        assert isinstance(env, AttitudeGoalVecEnv) and env.num_envs == n
        model = make_model(cfg, env, seed=0, steps=20000)
        watch = _WatchClip()
        model.learn(n * 110 + 400, callback=watch)
        assert model.num_timesteps >= n * 110 + 400
        clip[refresh] = max(watch.fracs) if watch.fracs else 0.0
    assert clip[None] == 0.0  # Delta = 0 at the only gradient step after each refresh
    assert clip[25] > 0.0


def test_shared_info_her_buffer_samples_what_sb3s_does():
    from stable_baselines3 import HerReplayBuffer

    from attitude_rl.agents.her import SharedInfoHerReplayBuffer

    cfg = small_cfg(learning_starts=250)
    cfg = cfg.model_copy(update={"env": {**cfg.env, "reward": {"kind": "fine_pointing"}}})
    model = make_model(cfg, make_env(cfg, seed=0), seed=0, steps=2000)
    model.learn(300)
    buf = model.replay_buffer
    assert isinstance(buf, SharedInfoHerReplayBuffer) and buf.copy_info_dict
    idx = np.arange(0, 200, 3)
    env_idx = np.zeros_like(idx)
    np.random.seed(4)
    ours = buf._get_virtual_samples(idx, env_idx)
    np.random.seed(4)
    theirs = HerReplayBuffer._get_virtual_samples(buf, idx, env_idx)
    for k in ours.observations:
        assert th.equal(ours.observations[k], theirs.observations[k])
    assert th.equal(ours.rewards, theirs.rewards) and th.equal(ours.dones, theirs.dones)
    assert ours.rewards.std() > 0


@pytest.mark.parametrize("name", ["td3hd", "td3", "direct/td3hd", "direct/td3"])
def test_vectorised_configs_build_their_parallel_env(name):
    from attitude_rl.config.train import load_train_config
    from attitude_rl.envs.vec_env import AttitudeVecEnv

    cfg = load_train_config(ROOT / "configs" / f"{name}.yaml")
    env = make_env(cfg, seed=0)
    assert isinstance(env, AttitudeVecEnv) and env.num_envs == cfg.n_envs == 64
    assert isinstance(env, AttitudeGoalVecEnv) == (cfg.algo == "td3hd")
    if cfg.algo == "td3hd":
        steps = cfg.env["episode"].get("steps", 100)
        assert cfg.dwc.reference_refresh and cfg.hyperparameters["learning_starts"] > 64 * steps
    assert cfg.env["action_mode"] == ("direct" if name.startswith("direct/") else "residual")


def test_goal_feature_cache_returns_the_same_features_only_for_the_same_tensors():
    from gymnasium import spaces

    from attitude_rl.agents.features import GoalErrorExtractor

    space = spaces.Dict({"observation": spaces.Box(-1, 1, (7,)), "achieved_goal": spaces.Box(-1, 1, (9,)),
                         "desired_goal": spaces.Box(-1, 1, (9,))})
    a, b = GoalErrorExtractor(space), GoalErrorExtractor(space)
    gen = th.Generator().manual_seed(0)
    obs = {k: th.rand((5, s.shape[0]), generator=gen) * 0.5 for k, s in space.spaces.items()}
    first = a(obs)
    assert b(obs) is first  # another extractor, the very same tensors: reused
    copy = {k: v.clone() for k, v in obs.items()}
    again = b(copy)
    assert again is not first and th.equal(again, first)  # equal values, other tensors: computed, same result
    other = {**obs, "desired_goal": th.zeros_like(obs["desired_goal"])}
    assert not th.equal(a(other)[:, :3], first[:, :3])
