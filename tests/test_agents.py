"""TD3-HD and the training command: DWC gradients, per-wheel actor, save/load, resume, learning."""

import numpy as np
import pytest
import torch as th
from conftest import ROOT

from attitude_rl.agents import TD3HD, dwc_actor_loss
from attitude_rl.agents.factory import make_env, make_model
from attitude_rl.agents.policies import PerWheelActor, PerWheelMLP
from attitude_rl.config.train import TrainConfig, load_train_config
from attitude_rl.policy.manifest import Ablations

EASY = {"episode": {"fault_probability": 0.0, "max_initial_angle_deg": 5.0, "max_initial_rate_deg_s": 0.02},
        "observation": {"features": ["wheel_availability"]}, "redistribution": True}


def small_cfg(**hp) -> TrainConfig:
    base = {"learning_rate": 1e-3, "buffer_size": 20000, "batch_size": 64, "policy_delay": 2, "learning_starts": 200,
            "train_freq": [100, "step"], "gradient_steps": 100, "gamma": 0.95}
    base.update(hp)
    return TrainConfig(algo="td3hd", scenario=str(ROOT / "scenarios" / "paper.yaml"), env=EASY, hyperparameters=base,
                       policy={"actor": [32], "critic": [32, 32]},
                       training={"checkpoint_every": 300, "eval_every": 100000, "eval_duration_s": 50})


class _Quadratic(th.nn.Module):
    """A critic with a known gradient: Q(s, a) = -|a - a_star|^2 (a_star differs per dimension)."""

    def __init__(self, a_star):
        super().__init__()
        self.a_star = a_star

    def forward(self, obs, a):
        return -((a - self.a_star) ** 2).sum(dim=1, keepdim=True)


def _grads_wrt_actions(mu_bar_offset, mask, eps=0.2, alpha=1.0):
    mu = th.tensor([[0.1, -0.2, 0.3, 0.0]], requires_grad=True)
    mu_bar = (mu.detach() - th.tensor(mu_bar_offset)).clone()
    q = _Quadratic(th.tensor([[0.5, 0.5, -0.5, 0.9]]))
    loss, q_term, _, _ = dwc_actor_loss(q, None, mu, mu_bar, th.tensor(mask), th.full((4,), eps), alpha)
    g_total = th.autograd.grad(loss, mu, retain_graph=True)[0][0]
    g_q = th.autograd.grad(q_term, mu)[0][0]
    return g_total, g_q, mu


def test_dwc_inside_threshold_equals_td3_gradient():
    g, _, mu = _grads_wrt_actions([0.0, 0.0, 0.0, 0.0], [1.0, 1, 1, 1])
    td3 = th.autograd.grad(-_Quadratic(th.tensor([[0.5, 0.5, -0.5, 0.9]]))(None, mu).mean(), mu)[0][0]
    th.testing.assert_close(g, td3)


def test_dwc_past_threshold_stops_that_dimension_only():
    _, g_q, _ = _grads_wrt_actions([0.0, 0.3, 0.0, 0.0], [1.0, 1, 1, 1])  # Delta_1 = 0.3 > eps = 0.2
    assert g_q[1] == 0.0
    assert th.all(g_q[[0, 2, 3]] != 0.0)
    # the proximity penalty still pulls dimension 1 back towards the reference
    g, _, _ = _grads_wrt_actions([0.0, 0.3, 0.0, 0.0], [1.0, 1, 1, 1])
    assert g[1] > 0  # d/dmu of alpha/2 (Delta/eps)^2 = alpha Delta / eps^2 > 0


def test_masked_wheel_gets_zero_gradient_in_per_wheel_actor():
    net = PerWheelMLP(in_dim=5, n_heads=4, hidden=[16])
    obs = th.randn(32, 5)
    mu = net(obs)
    mu_bar = mu.detach() + 0.05 * th.randn_like(mu)
    mask = th.tensor([1.0, 0.0, 1.0, 1.0])
    loss, *_ = dwc_actor_loss(_Quadratic(th.tensor([[0.5, 0.5, -0.5, 0.9]])), obs, mu, mu_bar, mask,
                              th.full((4,), 0.2), 1.0)
    loss.backward()
    for w in list(net.weights) + list(net.biases):
        assert th.all(w.grad[1] == 0.0)  # wheel 1's sub-network: no gradient
        assert th.any(w.grad[0] != 0.0) and th.any(w.grad[2] != 0.0)


def test_per_wheel_actor_shapes_and_independence():
    cfg = small_cfg()
    env = make_env(cfg)
    model = make_model(cfg, env, seed=0)
    actor = model.actor
    assert isinstance(model, TD3HD) and isinstance(actor, PerWheelActor)
    net = actor.mu
    assert net.n_heads == 4 and [tuple(w.shape) for w in net.weights] == [(4, actor.features_dim, 32), (4, 32, 1)]
    obs = {k: th.as_tensor(v) for k, v in env.reset().items()}
    assert actor(obs).shape == (1, 4)
    # wheel 2's output does not depend on wheel 0's parameters
    out = actor(obs)
    out[0, 2].backward()
    assert th.all(net.weights[0].grad[0] == 0) and th.any(net.weights[0].grad[2] != 0)


def test_paper_config_defaults():
    cfg = load_train_config(ROOT / "configs" / "td3hd-paper.yaml")
    hp = cfg.hyperparameters
    assert (hp["learning_rate"], hp["buffer_size"], hp["batch_size"], hp["policy_delay"]) == (3e-4, 1_000_000, 128, 2)
    assert cfg.dwc.eps == 0.2 and cfg.dwc.alpha_is == 1.0 and cfg.policy.actor == [256]
    assert cfg.her.n_sampled_goal == 4 and cfg.her.goal_selection_strategy == "future"
    assert cfg.env["redistribution"] is True


def test_dwc_acts_during_training_and_logs_clip_fractions():
    model = make_model(small_cfg(learning_starts=100), make_env(small_cfg()), seed=0)
    model.learn(600)
    alpha = model.alpha_is
    model.train(gradient_steps=40, batch_size=64)  # one round against its snapshot reference
    logged = model.logger.name_to_value
    fracs = [logged[f"dwc/clip_frac_rw{d}"] for d in range(4)]
    assert all(0.0 <= f <= 1.0 for f in fracs)
    assert logged["dwc/penalty"] > 0.0  # the actor moved away from the round's snapshot: DWC is active
    assert model.alpha_is in (alpha * 2, alpha / 2, alpha) and 2.0**-10 <= model.alpha_is <= 64.0


def test_save_load_round_trip(tmp_path):
    cfg = small_cfg()
    model = make_model(cfg, make_env(cfg), seed=0)
    model.learn(400)
    model.save(tmp_path / "m.zip")
    env = make_env(cfg)
    loaded = TD3HD.load(tmp_path / "m.zip", env=env)
    for (k, a), (_, b) in zip(model.policy.state_dict().items(), loaded.policy.state_dict().items(), strict=True):
        assert th.equal(a, b), k
    obs = env.reset()
    np.testing.assert_allclose(model.predict(obs, deterministic=True)[0], loaded.predict(obs, deterministic=True)[0],
                               atol=1e-6)
    assert loaded.dwc == model.dwc and loaded.alpha_is == model.alpha_is
    loaded.learn(200, reset_num_timesteps=False)
    assert loaded.num_timesteps == 600


def test_dwc_mask_follows_the_backups_hand_over(tmp_path):
    """3U (skewed backup RW3): with RW0 flagged the hand-over drives the wheels in use from RW0's action, so DWC
    keeps RW0's dimension and leaves out the backup's own; no flag: the availability flags. The table survives a
    save and load (what --resume does); the paper vehicle (no backup) masks by availability alone."""
    cfg = small_cfg().model_copy(update={"scenario": str(ROOT / "scenarios/fleet/cubesat-3u-orthogonal-backup.yaml")})
    model = make_model(cfg, make_env(cfg), seed=0)
    i = model.availability_index
    obs = th.zeros((3, i + 4))
    obs[:, i:] = th.tensor([[1.0, 1, 1, 1], [0.0, 1, 1, 1], [1.0, 1, 1, 0]])
    expect = th.tensor([[1.0, 1, 1, 1], [1.0, 1, 1, 0], [1.0, 1, 1, 0]])
    assert th.equal(model._mask(obs), expect)
    model.save(tmp_path / "m.zip")
    assert th.equal(TD3HD.load(tmp_path / "m.zip", env=make_env(cfg))._mask(obs), expect)
    paper = make_model(small_cfg(), make_env(small_cfg()), seed=0)
    assert paper.action_mask_table is None and th.equal(paper._mask(obs), obs[:, i:])


def test_interrupted_run_resumes_to_the_same_step_count(tmp_path):
    from stable_baselines3.common.callbacks import BaseCallback

    from attitude_rl.experiments.train import TrainingInterrupted, latest_checkpoint, run_training

    class Interrupt(BaseCallback):
        def _on_step(self):
            if self.num_timesteps == 700:
                raise KeyboardInterrupt
            return True

    cfg = small_cfg()
    with pytest.raises(TrainingInterrupted):
        run_training(cfg, tmp_path, seed=0, steps=1000, progress=False, callback=Interrupt())
    path, n = latest_checkpoint(tmp_path / "checkpoints")
    assert n in (699, 700)  # the step in flight when interrupted is not stored, so not counted
    before = TD3HD.load(path, env=make_env(cfg))
    before.load_replay_buffer(tmp_path / "checkpoints" / f"ckpt_replay_buffer_{n}_steps.pkl")
    assert before.replay_buffer.size() == n
    saved_obs = before.replay_buffer.observations["achieved_goal"][:n].copy()
    manifest = run_training(cfg, tmp_path, seed=0, steps=1000, resume=True, progress=False)
    assert manifest["num_timesteps"] == 1000 and manifest["resumed_from"].endswith(f"ckpt_{n}_steps.zip")
    final, n_final = latest_checkpoint(tmp_path / "checkpoints")
    assert n_final == 1000
    after = TD3HD.load(final, env=make_env(cfg))
    after.load_replay_buffer(tmp_path / "checkpoints" / "ckpt_replay_buffer_1000_steps.pkl")
    assert after.replay_buffer.size() == 1000  # every counted step is stored (see StopAtSteps)
    np.testing.assert_array_equal(after.replay_buffer.observations["achieved_goal"][:n], saved_obs)
    assert (tmp_path / "tb").is_dir() and any((tmp_path / "tb").rglob("events.out.tfevents.*"))
    # the wall time counts both sessions (the first recorded beside its checkpoint), the command retrains it
    from attitude_rl.experiments.checkpoints import checkpoint_wall_time_s

    first = checkpoint_wall_time_s(path)
    assert first is not None and first > 0
    assert manifest["wall_time_s"] == pytest.approx(first + manifest["wall_time_this_session_s"])
    assert manifest["command"] == f"attitude-rl train --algo td3hd --seed 0 --steps 1000 --out {tmp_path}"


def _buffer_size(path, steps, cfg):
    m = TD3HD.load(path, env=make_env(cfg))
    m.load_replay_buffer(path.parent / f"ckpt_replay_buffer_{steps}_steps.pkl")
    return m.num_timesteps, m.replay_buffer.size()


def test_checkpoints_hold_every_transition_and_resume_skips_a_broken_one(tmp_path):
    """Periodic checkpoints at N steps hold N transitions; a checkpoint left truncated by a kill mid-write
    (imitated: a 0-byte model, a cut pickle) is skipped by --resume, which says so and resumes from the newest
    one that loads."""
    from attitude_rl.experiments.train import list_checkpoints, run_training

    cfg = small_cfg()
    run_training(cfg, tmp_path, seed=0, steps=600, progress=False)
    ckpts = list_checkpoints(tmp_path / "checkpoints")
    assert ckpts[0][1] == 600 and len(ckpts) >= 3
    for path, n in ckpts:
        assert _buffer_size(path, n, cfg) == (n, n)
    d = tmp_path / "checkpoints"
    (d / "ckpt_900_steps.zip").write_bytes(b"")  # killed while writing the model
    good = (d / "ckpt_replay_buffer_600_steps.pkl").read_bytes()
    (d / "ckpt_1200_steps.zip").write_bytes((d / "ckpt_600_steps.zip").read_bytes())
    (d / "ckpt_replay_buffer_1200_steps.pkl").write_bytes(good[: len(good) // 3])  # killed mid-buffer
    man = run_training(cfg, tmp_path, seed=0, steps=900, resume=True, progress=False)
    assert man["resumed_from"].endswith("ckpt_600_steps.zip") and man["num_timesteps"] == 900
    assert {p.rsplit("/", 1)[-1] for p in (s["file"] for s in man["skipped_checkpoints"])} == {
        "ckpt_1200_steps.zip", "ckpt_900_steps.zip"}


def test_a_run_folder_is_locked_while_in_use(tmp_path):
    import subprocess
    import sys

    from attitude_rl.experiments.checkpoints import RunLock, RunLocked
    from attitude_rl.experiments.train import run_training

    with RunLock(tmp_path):
        with pytest.raises(RunLocked, match="already using this folder"):
            run_training(small_cfg(), tmp_path, seed=0, steps=200, progress=False)
        proc = subprocess.run([sys.executable, "-m", "attitude_rl.cli", "train", "--algo", "td3hd", "--steps", "200",
                               "--out", str(tmp_path)], capture_output=True, text=True, timeout=300)
        assert proc.returncode == 2 and "already using this folder" in proc.stderr, proc.stderr
        assert "Traceback" not in proc.stderr
    assert not (tmp_path / "model.zip").exists()


def test_a_new_run_never_overwrites_a_previous_one(tmp_path):
    """Without --resume, a folder holding a run is refused (its model would be overwritten and its checkpoints
    mixed with the new run's, so that a later --resume could continue the wrong one); --resume continues it."""
    from typer.testing import CliRunner

    from attitude_rl.cli import app
    from attitude_rl.experiments.train import run_training

    run_training(small_cfg(), tmp_path, seed=0, steps=200, progress=False)
    before = (tmp_path / "model.zip").read_bytes()
    with pytest.raises(ValueError, match="holds a previous run .*checkpoint.*--resume continues it"):
        run_training(small_cfg(), tmp_path, seed=1, steps=200, progress=False)
    res = CliRunner().invoke(app, ["train", "--algo", "td3hd", "--steps", "200", "--out", str(tmp_path)])
    assert res.exit_code == 2 and "previous run" in res.output, res.output
    assert (tmp_path / "model.zip").read_bytes() == before
    assert run_training(small_cfg(), tmp_path, seed=0, steps=300, resume=True, progress=False)["num_timesteps"] == 300


@pytest.mark.parametrize("ablation", ["no_her", "no_dwc", "shared_actor", "no_redistribution"])
def test_ablation_switches_build_and_train(ablation):
    cfg = small_cfg(learning_starts=100)
    ab = Ablations(**{ablation: True})
    model = make_model(cfg, make_env(cfg, ab), seed=0, ablations=ab)
    model.learn(300)
    assert model.num_timesteps == 300
    if ablation == "no_dwc":
        assert model.dwc is False
    if ablation == "shared_actor":
        assert not isinstance(model.actor, PerWheelActor)


def _final_errors(model, cfg, n=8):
    env = make_env(cfg, seed=123)
    errors = []
    for _ in range(n):
        obs = env.reset()
        for _ in range(100):
            action, _ = model.predict(obs, deterministic=True)
            obs, _, dones, infos = env.step(action)
            if dones[0]:
                break
        errors.append(infos[0]["error_deg"])
    return np.array(errors)


def test_short_td3hd_training_learns_easy_pointing():
    """Small slews, no fault: after 8000 steps the pointing error is one the untrained policy never reaches."""
    cfg = small_cfg(buffer_size=100000, batch_size=128, learning_starts=500)
    cfg = cfg.model_copy(update={"policy": cfg.policy.model_copy(update={"actor": [64], "critic": [64, 64]}),
                                 "training": cfg.training.model_copy(update={"action_noise_std": 0.2})})
    model = make_model(cfg, make_env(cfg, seed=0), seed=0)
    untrained = _final_errors(model, cfg)
    model.learn(8000)
    trained = _final_errors(model, cfg)
    assert trained.mean() < 25.0 and trained.mean() < 0.25 * untrained.mean(), (untrained, trained)
    assert trained.max() < untrained.min(), (untrained, trained)
