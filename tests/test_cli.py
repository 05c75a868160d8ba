"""The CLI end to end: simulate (table, CSV contract, figure) and train (each algorithm, bad config)."""

import csv
import json

import pytest
from conftest import PAPER, ROOT
from typer.testing import CliRunner

from attitude_rl.cli import app
from attitude_rl.config.train import load_train_config


def test_simulate_writes_table_csv_and_plot(tmp_path):
    out_csv, out_png = tmp_path / "run.csv", tmp_path / "run.png"
    res = CliRunner().invoke(app, ["simulate", str(PAPER), "--controller", "pd-fdir", "--csv", str(out_csv),
                                   "--plot", str(out_png)], env={"COLUMNS": "200"})
    assert res.exit_code == 0, res.output
    assert "RMS post" in res.output and "detection delay" in res.output
    with out_csv.open() as fh:
        rows = list(csv.reader(fh))
    header = rows[0]
    want = (["t_s", "sigma_BR_1", "sigma_BR_2", "sigma_BR_3", "omega_BR_1", "omega_BR_2", "omega_BR_3", "err_deg"]
            + [f"u_cmd_{i}" for i in range(4)] + [f"u_app_{i}" for i in range(4)] + [f"Omega_{i}" for i in range(4)])
    assert header == want
    assert len(rows) == 8001 + 1  # t = 0 .. 8000 s every second
    assert float(rows[1][0]) == 0.0 and float(rows[-1][0]) == 8000.0
    # the unresponsive wheel applies nothing after the fault, though commanded
    t = [float(r[0]) for r in rows[1:]]
    i = t.index(3100.0)
    assert float(rows[1 + i][header.index("u_app_0")]) == 0.0
    assert out_png.stat().st_size > 10_000



@pytest.mark.parametrize("algo", ["ppo", "a2c", "td3", "td3hd"])
def test_train_command_each_algo(tmp_path, algo):
    out = tmp_path / algo
    res = CliRunner().invoke(app, ["train", "--algo", algo, "--steps", "2000", "--out", str(out)],
                             env={"COLUMNS": "200"})
    assert res.exit_code == 0, res.output
    manifest = json.loads((out / "manifest.json").read_text())
    # batched configs (td3, td3hd: 64 episodes at once) stop at the last whole batched step within --steps
    n_envs = load_train_config(ROOT / "configs" / f"{algo}.yaml").n_envs
    final = 2000 - 2000 % n_envs
    assert manifest["num_timesteps"] == final and manifest["algo"] == algo and manifest["seed"] == 0
    assert (f"2000 steps asked, {final} in the run" in res.output) == (final != 2000)  # said, when it differs
    assert set(manifest["versions"]) >= {"torch", "stable_baselines3", "python"}
    assert any((out / "tb").rglob("events.out.tfevents.*"))
    assert (out / "checkpoints" / f"ckpt_{final}_steps.zip").exists() and (out / "model.zip").exists()


def test_train_command_bad_config(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("algo: td3\nhyperparameters: {}\ntraining: {stepz: 3}\n")
    res = CliRunner().invoke(app, ["train", "--algo", "td3", "--config", str(bad)])
    assert res.exit_code == 2 and "training.stepz" in res.output
    res = CliRunner().invoke(app, ["train", "--algo", "ppo", "--no-dwc", "--steps", "10", "--out", str(tmp_path)])
    assert res.exit_code == 2


def test_usage_errors_and_help_do_not_depend_on_the_terminal():
    """Typer's rich panels are laid out for the terminal: a usage error read differently at 40 columns (the
    option's name broken across lines, inside a box). Now plain text, the message on one line, every width."""
    paper = str(PAPER)
    cases = [["simulate", paper, "--no-such-option-with-a-rather-long-name"],
             ["simulate", paper, "--controller", "a-controller-that-does-not-exist"],
             ["simulate"], ["campaign", "--help"]]
    for args in cases:
        outs = [CliRunner().invoke(app, args, env={"COLUMNS": c}) for c in ("40", "300")]
        assert outs[0].output == outs[1].output and outs[0].exit_code == outs[1].exit_code, args
        assert "╭" not in outs[0].output and "│" not in outs[0].output
    res = CliRunner().invoke(app, cases[0], env={"COLUMNS": "40"})
    assert res.exit_code == 2 and "Error: No such option: --no-such-option-with-a-rather-long-name\n" in res.output
    res = CliRunner().invoke(app, cases[1], env={"COLUMNS": "40"})
    assert res.exit_code == 2 and "'a-controller-that-does-not-exist' is not one of 'pd', 'pd-fdir'" in res.output
