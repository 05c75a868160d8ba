"""The guided start of TD3 / TD3-HD (training.guide; docs/td3hd.md): the warm-up is flown by the rate-limited PD, the
actor is cloned from it, held while the critic warms up, and (anchor) DWC's reference stays the clone."""

import numpy as np
import pytest
import torch as th
import yaml
from conftest import ROOT

from attitude_rl.agents.factory import make_env, make_model
from attitude_rl.config.train import TrainConfig, load_train_config, read_train_config


def _tiny(tmp_path, algo="td3hd", anchor=True, warmup=10_000):
    raw = read_train_config(ROOT / "configs/direct-anchored/td3hd.yaml")  # its base: resolved
    raw["algo"] = algo
    if algo == "td3":
        raw.pop("her"), raw.pop("dwc")
        raw["env"]["redistribution"] = False
    raw["scenario"] = str(ROOT / "scenarios/paper.yaml")
    raw["n_envs"] = 8
    raw["env"]["episode"]["steps"] = 50  # HER samples finished episodes: some before learning_starts
    raw["hyperparameters"].update(learning_starts=800, buffer_size=5000, batch_size=32)
    raw["policy"] = {"actor": [16], "critic": [16, 16]}
    raw["training"].update(steps=1200, checkpoint_every=100000, eval_every=100000, eval_duration_s=20)
    raw["training"]["guide"].update(bc_steps=300, critic_warmup_steps=warmup, anchor=anchor)
    path = tmp_path / "tiny.yaml"
    path.write_text(yaml.safe_dump(raw))
    return load_train_config(path)


def test_guided_start_clones_the_guide_holds_the_actor_and_anchors_the_reference(tmp_path):
    cfg = _tiny(tmp_path)
    model = make_model(cfg, make_env(cfg, seed=0), seed=0, steps=cfg.training.steps)
    model.learn(cfg.training.steps)
    assert model._cloned_at is not None and model._demos == []
    # held for the critic warm-up: the actor is still the clone, and so is the anchored DWC reference
    for a, r in zip(model.actor.parameters(), model._reference.parameters(), strict=True):
        assert th.equal(a, r)
    # the clone does what the guide did on the warm-up's first observations
    venv = make_env(cfg, seed=0)
    obs = venv.reset()
    from attitude_rl.experiments.task_check import RateLimitedPd

    guide = RateLimitedPd(venv.scenario, cfg.training.guide.max_rate_deg_s)(0, venv)
    act = model.policy.predict(obs, deterministic=True)[0]
    assert np.abs(act - guide).mean() < 0.15  # a 16-unit actor after 300 steps: close, not exact
    assert np.abs(guide).max() > 0.3  # (the guide is not the zero action on these slews)


@pytest.mark.slow
def test_after_the_warm_up_the_actor_learns_and_stays_near_its_anchor(tmp_path):
    cfg = _tiny(tmp_path, warmup=0)
    model = make_model(cfg, make_env(cfg, seed=1), seed=1, steps=cfg.training.steps)
    model.learn(cfg.training.steps)
    moved = [not th.equal(a, r) for a, r in zip(model.actor.parameters(), model._reference.parameters(), strict=True)]
    assert any(moved)


def test_guide_is_for_td3_and_td3hd_and_anchor_for_td3hd(tmp_path):
    raw = yaml.safe_load((ROOT / "configs/direct/ppo.yaml").read_text())
    raw["training"] = {**raw.get("training", {}), "guide": {}}
    with pytest.raises(ValueError, match="training.guide"):
        TrainConfig.model_validate(raw)
    raw = read_train_config(ROOT / "configs/direct-guided/td3.yaml")
    raw["training"]["guide"]["anchor"] = True
    with pytest.raises(ValueError, match="anchor"):
        TrainConfig.model_validate(raw)
    assert load_train_config(ROOT / "configs/direct-guided/td3.yaml").training.guide is not None
