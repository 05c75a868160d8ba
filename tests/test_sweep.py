"""``attitude-rl sweep``: Ray tasks, resume logic (nothing finished is trained again), ship at the end."""

import json
from pathlib import Path

import pytest
import yaml
from conftest import ROOT, with_updates
from typer.testing import CliRunner

from attitude_rl.cli import app
from attitude_rl.config import load_scenario
from attitude_rl.experiments.sweep import plan, run_sweep, ship_all, status


@pytest.fixture
def tiny_config(tmp_path):
    cfg = yaml.safe_load((ROOT / "configs" / "td3-paper.yaml").read_text())  # one env: exact step counts
    cfg["scenario"] = str(ROOT / "scenarios" / "paper.yaml")
    cfg["hyperparameters"].update(learning_starts=100, buffer_size=1000, batch_size=32)
    cfg["policy"] = {"actor": [16], "critic": [16, 16]}
    cfg["training"].update(steps=300, checkpoint_every=100, eval_every=100000, eval_duration_s=20)
    path = tmp_path / "tiny-td3.yaml"
    path.write_text(yaml.safe_dump(cfg))
    return path


@pytest.mark.usefixtures("local_ray")
def test_sweep_resumes_and_never_retrains_a_finished_run(tmp_path, tiny_config):
    out = tmp_path / "runs"
    runs = plan(["td3"], [0, 1], out, config=tiny_config)
    assert [status(r) for r in runs] == ["new", "new"]
    final = run_sweep(runs)
    assert [p["state"] for p in final] == ["done", "done"] and all(p["steps"] == 300 for p in final)
    done_mtime = (out / "td3-s0" / "manifest.json").stat().st_mtime_ns
    # run 1 killed before it finished: its manifest and last checkpoint gone, older checkpoints left
    (out / "td3-s1" / "manifest.json").unlink()
    for p in (out / "td3-s1" / "checkpoints").glob("*300_steps*"):
        p.unlink()
    assert [status(r) for r in runs] == ["done", "resume"]
    final = run_sweep(runs)
    assert all(p["state"] == "done" and p["steps"] == 300 for p in final)
    assert (out / "td3-s0" / "manifest.json").stat().st_mtime_ns == done_mtime  # not trained again
    man = json.loads((out / "td3-s1" / "manifest.json").read_text())
    assert man["resumed_from"] is not None and man["num_timesteps"] == 300
    short = with_updates(load_scenario(ROOT / "scenarios" / "paper.yaml"), simulation={"duration_s": 60})
    shipped = ship_all(runs, tmp_path / "policies", scenario=short)
    assert shipped["td3"]["seed"] in (0, 1) and (tmp_path / "policies" / "td3.npz").exists()


def test_sweep_cli_refuses_bad_arguments(tmp_path, tiny_config):
    res = CliRunner().invoke(app, ["sweep", "--algos", "sac"])
    assert res.exit_code == 2 and "allowed" in res.output
    res = CliRunner().invoke(app, ["sweep", "--algos", "td3,ppo", "--config", str(tiny_config)])
    assert res.exit_code == 2 and "one algorithm" in res.output


def test_plan_takes_a_folder_of_configs_one_per_algorithm(tmp_path):
    runs = plan(["td3hd", "td3", "ppo", "a2c"], [0, 2], tmp_path, config=ROOT / "configs" / "direct")
    assert [(r.algo, r.seed) for r in runs] == [(a, s) for a in ("td3hd", "td3", "ppo", "a2c") for s in (0, 2)]
    assert all(Path(r.config).parent.name == "direct" and Path(r.config).stem == r.algo for r in runs)
    with pytest.raises(ValueError, match="no such training config"):
        plan(["td3"], [0], tmp_path, config=tmp_path)  # a folder without td3.yaml
    with pytest.raises(ValueError, match="one algorithm"):
        plan(["td3", "ppo"], [0], tmp_path, config=ROOT / "configs" / "td3.yaml")


def test_progress_shows_the_latest_periodic_evaluation(tmp_path):
    """The live table's validation column comes from the run's own evaluator (a sibling callback)."""
    from stable_baselines3.common.callbacks import CallbackList

    from attitude_rl.agents.callbacks import PointingEvalCallback
    from attitude_rl.experiments.sweep import SweepRun, _progress_callback

    run = SweepRun(algo="td3", seed=0, out=str(tmp_path), steps=10, config=str(ROOT / "configs" / "td3.yaml"))
    progress = _progress_callback(run)
    evaluator = PointingEvalCallback(None, 10, 3000.0)
    progress.locals = {"callback": CallbackList([evaluator, progress])}
    assert progress._latest_eval() is None  # no evaluation yet
    evaluator.last = {"rms_post_fault_deg": 0.0123}
    assert progress._latest_eval() == 0.0123


@pytest.mark.usefixtures("local_ray")
def test_sweep_folder_in_use_is_refused(tmp_path):
    from attitude_rl.experiments.checkpoints import RunLock

    out = tmp_path / "sweep"
    with RunLock(out, "a sweep"):
        res = CliRunner().invoke(app, ["sweep", "--algos", "td3", "--seeds", "0", "--steps", "100", "--out", str(out)])
    assert res.exit_code == 2 and "a sweep is already using" in res.output, res.output
    assert not (out / "td3-s0").exists()  # nothing started
