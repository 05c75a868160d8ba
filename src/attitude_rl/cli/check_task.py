"""``attitude-rl check-task``: does the task reward control? (and did a trained policy learn it?)"""

from __future__ import annotations

from enum import Enum
from pathlib import Path

import typer
from rich.table import Table
from rich.text import Text

from attitude_rl.cli.common import (
    MAX_SEED,
    _fail,
    _load,
    _same_file_twice,
    _scenario_option,
    app,
    console,
)
from attitude_rl.config import ScenarioError

TaskReward = Enum("TaskReward", {"own": "own", "paper": "paper", "fine_pointing": "fine_pointing", "both": "both"},
                  type=str)


TaskReference = Enum("TaskReference", {r.replace("-", "_"): r for r in ("best", "pd", "pid-fdir", "pd-rate-limited")},
                     type=str)


def _trained_policies(paths: list[Path], sc) -> dict:
    """``--policy`` of check-task: name -> actor of each policy, refused (exit 2) when it is not a policy file or
    was trained on another observation or action than the task's."""
    from attitude_rl.experiments.task_check import load_policy
    from attitude_rl.policy.manifest import PolicyError

    trained = {}
    _same_file_twice(paths, "--policy", "it would be flown twice")
    for p in paths:
        try:
            actor, mismatch = load_policy(p, sc)
        except PolicyError as exc:
            _fail(f"--policy: {exc}")
        if mismatch:
            _fail(f"--policy {p}: not trained on this task's observation and action ({'; '.join(mismatch)}); fly "
                  "it on the config it was trained with")
        trained[str(p)] = actor
    return trained


def _task_scenario(config: Path, is_train: bool, override: str | None, kind: str | None):
    """The scenario whose task is checked: a training config's (its scenario, or ``override``), or a scenario
    file's own env section; with the reward ``kind`` when given."""
    if is_train or not config.is_file():
        from attitude_rl.config.train import load_train_config
        from attitude_rl.experiments.sweep import with_scenario
        from attitude_rl.experiments.task_check import train_config_scenario

        return train_config_scenario(with_scenario(load_train_config(config), override), reward=kind)
    sc = _load(config)
    if kind is not None:
        sc = sc.model_copy(update={"env": sc.env.model_validate({**sc.env.model_dump(), "reward": {"kind": kind}})})
    return sc


def _fleet_vehicles(config: Path) -> list[str]:
    """The vehicles of a fleet-wide training config (``fleet.vehicles``), else none; an invalid config: none here
    (its error is reported where it is read)."""
    from attitude_rl.config.train import load_train_config

    try:
        cfg = load_train_config(config)
    except (ScenarioError, ValueError):
        return []
    from attitude_rl.resources import SCENARIO_DIR, locate

    return [] if cfg.fleet is None else [str(locate(v, SCENARIO_DIR)) for v in cfg.fleet.vehicles]


def _gamma(config: Path, is_train: bool) -> float:
    """The learner's discount of a training config (0.99 for a scenario file: Stable-Baselines3's default)."""
    if not is_train:
        return 0.99
    from attitude_rl.config.train import load_train_config
    from attitude_rl.experiments.task_check import learner_gamma

    return learner_gamma(load_train_config(config))


@app.command("check-task")
def check_task(
    config: Path = typer.Option(..., "--config", help="training config YAML (or a scenario file: its env section)"),
    reward: TaskReward = typer.Option(TaskReward.own, "--reward",
                                      help="the reward to fly: the config's own, paper, fine_pointing or both"),
    episodes: int = typer.Option(64, "--episodes", min=1, max=4096, help="sampled training episodes"),
    seed: int = typer.Option(0, "--seed", min=0, max=MAX_SEED, help="seed of the episodes"),
    reference: TaskReference = typer.Option(TaskReference.best, "--reference",
                                            help="controller the degenerate policies are held against (best: the "
                                                 "best of pd, pid-fdir and, for direct torque, pd-rate-limited)"),
    policy: list[Path] = typer.Option([], "--policy",
                                      help="a trained policy (NAME.npz with NAME.json, or a training run folder) "
                                           "to fly on the same episodes beside them, deterministically: how much "
                                           "of the reference's margin it captured; repeatable; not part of the "
                                           "verdict"),
    scenario: Path | None = typer.Option(None, "--scenario",
                                         help="check the training config's task on this scenario's vehicle instead "
                                              "of the config's (as train --scenario trains it)"),
) -> None:
    """Does the task reward control? Fly a reference controller and degenerate policies (zero action, full torque
    in every sign pattern, null-space spin-up, uniform random) over the same training episodes; exit 2 if any
    degenerate policy earns at least the reference's return. With --policy, trained policies beside them."""

    from attitude_rl.config.loading import read_yaml
    from attitude_rl.dynamics.plant import SimulationDiverged
    from attitude_rl.experiments.task_check import check_scenario

    try:  # the one bounded reader: size, encoding, duplicate keys, aliases (a 50 MB file is refused at once)
        raw = read_yaml(config, "training config") if config.is_file() else None
    except ScenarioError as exc:
        _fail(str(exc))
    is_train = isinstance(raw, dict) and ("algo" in raw or "base" in raw)
    override = _scenario_option(scenario)
    if override is not None and not is_train:
        _fail(f"--scenario {scenario}: replaces a training config's scenario; {config} is a scenario file")
    kinds = ["paper", "fine_pointing"] if reward.value == "both" else [None if reward.value == "own" else
                                                                        reward.value]
    failed = False
    # a fleet-wide config (its `fleet:` section) trains on every vehicle of its fleet: each one's task is checked
    vehicles = _fleet_vehicles(config) if is_train and override is None else []
    for kind, vehicle in [(k, v) for k in kinds for v in (vehicles or [override])]:
        source = str(config) if vehicle is None or not vehicles else f"{config} on {vehicle}"
        try:
            sc = _task_scenario(config, is_train, vehicle, kind)
            check = check_scenario(sc, episodes, seed, source=source, reference=reference.value,
                                   policies=_trained_policies(policy, sc), gamma=_gamma(config, is_train))
        except ScenarioError as exc:  # a training config's env section is checked on its scenario: name the config
            _fail(f"{config}: {exc}" if is_train else str(exc))
        except SimulationDiverged as exc:
            _fail(f"{config}: the task's simulation diverged: {exc}")
        except ValueError as exc:
            _fail(f"{config}: {exc}")
        t = Table(title=f"task check: {source} ({check.reward} reward, {episodes} episodes, seed {seed})")
        cols = ("policy", "role", "mean return", f"discounted ({check.gamma:g})", "median steps", "lost control") + (
            ("captured",) if check.trained else ())
        for col in cols:
            t.add_column(col, justify="right")
        ref = check.reference.mean_return
        for r in sorted(check.returns, key=lambda r: -r.mean_return):
            style = "red" if r.role == "degenerate" and r.mean_return >= ref else "cyan" if r.role == "trained" \
                else None
            row = [Text(r.name), r.role, f"{r.mean_return:.5g}", f"{r.discounted_return:.5g}", f"{r.median_steps:g}",
                   f"{r.lost_fraction:.0%}"]
            if check.trained:  # of the reference's margin over the best degenerate policy
                row.append(f"{check.captured(r):.0%}" if r.role != "degenerate" else "")
            t.add_row(*row, style=style)
        console.print(t)
        console.print(check.message(), highlight=False, markup=False)
        failed |= not check.passed
    if failed:
        raise typer.Exit(code=2)
