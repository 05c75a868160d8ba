"""``check-task``: a task that pays a degenerate policy (tumbling, spinning the wheels up, doing nothing) at least as
much as a controller is refused (a direct-torque task with an unpriced end is such a task)."""

import json
from functools import cache

import numpy as np
import pytest
import yaml
from conftest import ROOT
from typer.testing import CliRunner

from attitude_rl.cli import app
from attitude_rl.config.env import EnvConfig, alive_bonus, worst_step_charge
from attitude_rl.config.train import load_train_config
from attitude_rl.experiments.task_check import check_train_config, degenerate_policies, null_space_direction

CONFIGS = sorted(p.relative_to(ROOT).as_posix() for p in (ROOT / "configs").rglob("*.yaml"))
DIRECT = [c for c in CONFIGS if c.startswith("configs/direct/")]
# the task as it landed (27e560c): no price on ending the episode, and an end at the wheel-speed limit
LANDED = {"reward": {"alive_bonus": 0.0}, "termination": {"wheel_speed_fraction": 0.999}}
# committed config x reward that fail, as measured (docs/envs.md, "Termination"): none. The closest is the flight task
# under the paper's reward, which passes by 0.6 of 2036 (the rate-limited PD against a constant residual): the
# paper's reward charges no effort, so over pid-fdir every residual nearly ties
KNOWN_FAILURES: set[tuple[str, str]] = set()


def _with_env(cfg, update: dict, reward: str):
    env = json.loads(json.dumps(cfg.env))
    env["reward"] = {**(env.get("reward", {}) if env.get("reward", {}).get("kind", "paper") == reward else {}),
                     "kind": reward, **update.get("reward", {})}
    env["termination"] = {**env.get("termination", {}), **update.get("termination", {})}
    return cfg.model_copy(update={"env": env})


def _check(config: str, reward: str, landed: bool, reference: str = "best"):
    """The check of ``config``'s task; configs with the same task (scenario and env) are flown once."""
    cfg = _with_env(load_train_config(ROOT / config), LANDED if landed else {}, reward)
    return _check_task(cfg.scenario, json.dumps(cfg.env, sort_keys=True), reference)


@cache
def _check_task(scenario: str, env: str, reference: str):
    cfg = load_train_config(ROOT / "configs/direct/td3.yaml").model_copy(update={"scenario": scenario,
                                                                                 "env": json.loads(env)})
    return check_train_config(cfg, source=scenario, reference=reference)


FAST = ("configs/direct/td3hd.yaml", "configs/td3hd.yaml")  # in CI: the direct task and a residual one; the rest slow


@pytest.mark.parametrize("config", [c if c in FAST else pytest.param(c, marks=pytest.mark.slow) for c in DIRECT])
def test_the_landed_direct_task_pays_for_losing_control(config):
    """Both rewards, as the issue measured them: the fine_pointing reward against every reference; the paper's
    against the scenario's PD (a rate-limited PD, which the paper's r2 asks for, beats the degenerate policies even
    in the landed task: docs/envs.md)."""
    fine = _check(config, "fine_pointing", True)
    assert not fine.passed and fine.best_degenerate.lost_fraction == 1.0, fine.message()
    paper = _check(config, "paper", True, "pd")
    assert not paper.passed and paper.best_degenerate.lost_fraction == 1.0, paper.message()


@pytest.mark.parametrize("reward", ["paper", "fine_pointing"])
@pytest.mark.parametrize("config", [c if c in FAST else pytest.param(c, marks=pytest.mark.slow) for c in CONFIGS])
def test_every_committed_config_passes_after_the_fix(config, reward):
    check = _check(config, reward, False)
    if (config, reward) in KNOWN_FAILURES:
        assert not check.passed, f"{config} with the {reward} reward now passes: update KNOWN_FAILURES and the docs"
        return
    assert check.passed, check.message()
    assert all(r.lost_fraction == 0.0 for r in check.returns if r.role == "reference" and "pd" == r.name[:2]
               and "flight" not in config)


def test_registered_ids_pass_for_both_rewards():
    from attitude_rl.config.loading import resolve_scenario
    from attitude_rl.experiments.task_check import check_scenario

    for reward in ("paper", "fine_pointing"):
        check = check_scenario(resolve_scenario(None, {"reward": {"kind": reward}}), n_episodes=32)
        assert check.passed, check.message()


def test_alive_bonus_exceeds_every_charge_of_a_step_that_keeps_control():
    for kind in ("paper", "fine_pointing"):
        env = EnvConfig.model_validate({"reward": {"kind": kind, "action_rate_weight": 0.5}})
        worst = worst_step_charge(env.reward, env.termination)
        assert alive_bonus(env.reward, env.termination) == pytest.approx(1.1 * worst) and worst > 0
    from attitude_rl.envs.rewards import compute_reward

    env = EnvConfig.model_validate({"reward": {"kind": "fine_pointing"}})
    # the worst state of a step that keeps control: 180 deg off, at the rate limit, full action
    from attitude_rl.config.env import filled

    r, terms = compute_reward(170.0, 180.0, filled(env.termination).max_rate_deg_s, np.ones((1, 4)), env.reward,
                              env.termination)
    assert float(terms["r_effort"]) == -env.reward.effort_weight and float(r) > 0


def test_null_space_spin_up_applies_no_body_torque():
    sc = load_train_config(ROOT / "configs/direct/td3hd.yaml")
    from attitude_rl.config import load_scenario

    w = load_scenario(sc.scenario).wheels
    axes = np.asarray(w.gs_B, float) * np.asarray(w.per_wheel("max_torque_nm"))[:, None]
    v = null_space_direction(axes)
    assert np.abs(v).max() == pytest.approx(1.0)
    np.testing.assert_allclose(axes.T @ v, 0.0, atol=1e-15)
    assert null_space_direction(axes[:3]) is None  # three independent wheels: no null space
    names = list(degenerate_policies(4, axes))
    assert len([n for n in names if n.startswith("full torque")]) == 16 and "uniform random" in names


def _landed_config(tmp_path):
    raw = yaml.safe_load((ROOT / "configs/direct/td3.yaml").read_text())
    raw["scenario"] = str(ROOT / "scenarios/paper.yaml")
    raw["env"]["reward"] = {**raw["env"]["reward"], **LANDED["reward"]}
    raw["env"]["termination"] = LANDED["termination"]
    path = tmp_path / "landed-td3.yaml"
    path.write_text(yaml.safe_dump(raw))
    return path


def test_train_sweep_and_check_task_refuse_a_task_that_pays_for_losing_control(tmp_path):
    bad = _landed_config(tmp_path)
    res = CliRunner().invoke(app, ["check-task", "--config", str(bad)])
    assert res.exit_code == 2 and "task check FAILS" in res.output and "full torque" in res.output, res.output
    out = tmp_path / "run"
    res = CliRunner().invoke(app, ["train", "--algo", "td3", "--config", str(bad), "--steps", "64", "--out",
                                   str(out)])
    assert res.exit_code == 2 and "task check FAILS" in res.output and "nothing was trained" in res.output
    assert "reference" in res.output and "Traceback" not in res.output
    assert not (out / "checkpoints").exists() and not (out / "manifest.json").exists()
    res = CliRunner().invoke(app, ["sweep", "--algos", "td3", "--seeds", "0", "--config", str(bad), "--out",
                                   str(tmp_path / "sweep"), "--no-ship"])
    assert res.exit_code == 2 and "task check FAILS" in res.output, res.output
    assert not list((tmp_path / "sweep").glob("td3-s0/*"))
    good = ROOT / "configs/direct/td3.yaml"
    res = CliRunner().invoke(app, ["check-task", "--config", str(good), "--reward", "both", "--episodes", "16"])
    assert res.exit_code == 0 and res.output.count("task check passes") == 2, res.output


def test_a_trained_policy_is_flown_beside_the_references_and_shows_what_it_captured():
    """The shipped direct TD3-HD on its own task earns most of the reference's margin over doing nothing (measured:
    348.7 against the reference's 377.1 and the zero action's 287.8 on 16 episodes, 68 %); a policy is flown as it was
    trained or not at all."""
    from attitude_rl.experiments.task_check import load_policy, train_config_scenario

    cfg = load_train_config(ROOT / "configs/direct/td3hd.yaml")
    sc = train_config_scenario(cfg)
    actor, mismatch = load_policy(ROOT / "policies/direct/td3hd.npz", sc)
    assert mismatch == []
    check = check_train_config(cfg, n_episodes=16, policies={"td3hd-direct": actor})
    trained, = check.trained
    assert check.passed and trained.lost_fraction == 0.0
    assert check.captured(trained) > 0.5, check.message()
    assert "trained td3hd-direct" in check.message()
    # the residual flight policy reads another observation scale and commands a residual: refused, keys named
    _, mismatch = load_policy(ROOT / "policies/td3hd.npz", sc)
    assert [m.split(":")[0] for m in mismatch] == ["observation", "action_mode"]
    res = CliRunner().invoke(app, ["check-task", "--config", str(ROOT / "configs/direct/td3hd.yaml"), "--policy",
                                   str(ROOT / "policies/td3hd.npz")])
    assert res.exit_code == 2 and "action_mode: the policy's 'residual', the task's 'direct'" in res.output
    assert "Traceback" not in res.output
    res = CliRunner().invoke(app, ["check-task", "--config", str(ROOT / "configs/direct/td3hd.yaml"), "--policy",
                                   str(ROOT / "configs/direct/td3hd.yaml")])
    assert res.exit_code == 2 and "--policy" in res.output and "Traceback" not in res.output, res.output
    res = CliRunner().invoke(app, ["check-task", "--config", str(ROOT / "configs/direct/td3hd.yaml"), "--episodes", "4",
                                   "--policy", str(ROOT / "policies/direct/td3hd.npz")])
    assert res.exit_code == 0 and "trained" in res.output and "captured" in res.output, res.output


def test_references_pay_the_tasks_action_charge(tmp_path):
    """A direct task whose effort charge makes doing nothing its optimum (effort_weight 1e6) fails: pid-fdir's zero
    residual credits nothing, so the check charges its torques as the task would a direct policy commanding them;
    train and sweep refuse it."""
    raw = yaml.safe_load((ROOT / "configs/direct/td3.yaml").read_text())
    raw["env"]["reward"]["effort_weight"] = 1.0e6
    bad = tmp_path / "effort.yaml"
    bad.write_text(yaml.safe_dump(raw))
    check = check_train_config(load_train_config(bad), n_episodes=8)
    assert not check.passed and check.best_degenerate.name == "zero action", check.message()
    ref = {r.name: r.mean_return for r in check.returns}
    assert ref["pid-fdir (zero residual)"] < ref["zero action"]


@pytest.mark.slow
def test_train_and_sweep_refuse_a_task_whose_optimum_is_doing_nothing(tmp_path):
    raw = yaml.safe_load((ROOT / "configs/direct/td3.yaml").read_text())
    raw["env"]["reward"]["effort_weight"] = 1.0e6
    bad = tmp_path / "effort.yaml"
    bad.write_text(yaml.safe_dump(raw))
    res = CliRunner().invoke(app, ["train", "--algo", "td3", "--config", str(bad), "--steps", "64", "--out",
                                   str(tmp_path / "run")])
    assert res.exit_code == 2 and "task check FAILS" in res.output
    res = CliRunner().invoke(app, ["sweep", "--algos", "td3", "--seeds", "0", "--config", str(bad), "--out",
                                   str(tmp_path / "sweep"), "--no-ship"])
    assert res.exit_code == 2 and "task check FAILS" in res.output


def test_the_check_reports_the_discounted_signal_a_learner_sees():
    """Each policy's return discounted at the learner's gamma from the episodes' start, and the reference's
    discounted margin over the best degenerate policy: at gamma 1 the undiscounted return; a longer horizon
    (gamma nearer 1) sees more of the margin on the slow HR16 vehicle, and so does its decision interval
    (docs/envs.md)."""
    from attitude_rl.experiments.sweep import with_scenario
    from attitude_rl.experiments.task_check import check_scenario, learner_gamma, train_config_scenario

    cfg = load_train_config(ROOT / "configs/direct/td3hd.yaml")
    assert learner_gamma(cfg) == 0.99
    sc = train_config_scenario(cfg)
    whole = check_scenario(sc, 4, gamma=1.0)
    for r in whole.returns:
        assert r.discounted_return == pytest.approx(r.mean_return, rel=1e-12)
    hr16 = train_config_scenario(with_scenario(cfg, str(ROOT / "scenarios/fleet/hr16-750kg-near-limit.yaml")))
    hr16 = hr16.model_copy(update={"env": hr16.env.model_copy(update={"episode": hr16.env.episode.model_copy(
        update={"steps": 400})})})
    short, long = check_scenario(hr16, 2, gamma=0.99), check_scenario(hr16, 2, gamma=0.998)
    assert short.discounted_margin < long.discounted_margin
    # its derived decision interval (5 periods) is what makes the slew audible at gamma 0.99: deciding every period,
    # the margin of the same reference (pd: pid-fdir, which decides every period, is a reference only there) at the
    # same gamma is smaller
    assert hr16.env.action_hold_steps == 5
    every = hr16.model_copy(update={"env": hr16.env.model_copy(update={"action_hold_steps": 1})})
    assert check_scenario(every, 2, gamma=0.99, reference="pd").discounted_margin < check_scenario(
        hr16, 2, gamma=0.99, reference="pd").discounted_margin
    assert "discounted at gamma 0.99" in short.message()
    assert json.loads(json.dumps(short.as_dict()))["gamma"] == 0.99
