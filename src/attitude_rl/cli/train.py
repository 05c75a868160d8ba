"""``attitude-rl train``: one training run, checked first (``check-task``), resumable."""

from __future__ import annotations

from pathlib import Path

import typer

from attitude_rl.cli.common import (
    MAX_SEED,
    Algo,
    _fail,
    _interrupted_code,
    _say,
    _scenario_option,
    _task_check_or_fail,
    _writable,
    app,
    console,
)
from attitude_rl.config import ScenarioError
from attitude_rl.config.train import MAX_STEPS
from attitude_rl.resources import CONFIG_DIR


@app.command()
def train(
    algo: Algo = typer.Option(..., "--algo", help="algorithm"),
    config: Path | None = typer.Option(None, "--config", help="training config YAML (default configs/ALGO.yaml)"),
    seed: int = typer.Option(0, "--seed", min=0, max=MAX_SEED),
    steps: int | None = typer.Option(None, "--steps", min=1, max=MAX_STEPS, help="total env steps (default: the "
                                                                                 "config's)"),
    out: Path | None = typer.Option(None, "--out", help="output folder (default runs/ALGO-sSEED)"),
    resume: bool = typer.Option(False, "--resume", help="continue from the latest checkpoint in OUT"),
    no_her: bool = typer.Option(False, "--no-her", help="TD3-HD ablation: no HER (plain env)"),
    no_dwc: bool = typer.Option(False, "--no-dwc", help="TD3-HD ablation: TD3's actor loss"),
    shared_actor: bool = typer.Option(False, "--shared-actor", help="TD3-HD ablation: one actor network"),
    no_redistribution: bool = typer.Option(False, "--no-redistribution", help="TD3-HD ablation: no eq. 7 layer"),
    scenario: Path | None = typer.Option(None, "--scenario", help="train for this scenario instead of the config's "
                                                                  "(the config otherwise as it is)"),
) -> None:
    """Train ALGO with TensorBoard logs, periodic evaluation on the config's own scenario and checkpoints."""
    from attitude_rl.config.train import load_train_config
    from attitude_rl.dynamics.plant import SimulationDiverged
    from attitude_rl.experiments.checkpoints import RunLocked
    from attitude_rl.experiments.train import TrainingInterrupted, run_training
    from attitude_rl.policy.manifest import Ablations

    config = config or CONFIG_DIR / f"{algo.value}.yaml"
    try:
        cfg = load_train_config(config)
    except ScenarioError as exc:
        _fail(str(exc))
    if cfg.algo != algo.value:
        _fail(f"{config}: algo is {cfg.algo!r} but --algo {algo.value} was given")
    if scenario is not None:
        from attitude_rl.experiments.sweep import with_scenario

        cfg = with_scenario(cfg, _scenario_option(scenario))
    out = out or Path("runs") / f"{algo.value}-s{seed}"
    _writable(out, "--out", folder=True)
    ablations = Ablations(no_her=no_her, no_dwc=no_dwc, shared_actor=shared_actor,
                          no_redistribution=no_redistribution)
    if algo.value != "td3hd" and any(ablations.__dict__.values()):
        _fail("--no-her, --no-dwc, --shared-actor and --no-redistribution apply to --algo td3hd only")
    _task_check_or_fail(cfg, config, ablations)
    try:
        manifest = run_training(cfg, out, seed=seed, steps=steps, resume=resume, ablations=ablations,
                                config_file=str(config))
    except TrainingInterrupted as exc:
        _say("interrupted", "yellow", f"{exc}; continue with --resume")
        raise typer.Exit(code=_interrupted_code()) from None
    except SimulationDiverged as exc:
        _fail(f"the training simulation diverged: {exc}; the checkpoints in {out} are kept (--resume)")
    except (FileNotFoundError, ScenarioError, TypeError, ValueError, RunLocked) as exc:
        _fail(str(exc))
    for skipped in manifest.get("skipped_checkpoints", []):
        _say("warning", "yellow", f"--resume skipped {skipped['file']}: {skipped['reason']}")
    ev = manifest["eval"]
    console.print(f"{algo.value}: {manifest['num_timesteps']} steps in {manifest['wall_time_s']:.1f} s -> {out}")
    asked = steps or cfg.training.steps
    if manifest["num_timesteps"] != asked:  # said, not silently: steps come in batches of the parallel episodes
        _say("note", "yellow", f"{asked} steps asked, {manifest['num_timesteps']} in the run (steps come in "
                               f"batches of the config's {cfg.n_envs} parallel episodes)")
    console.print("evaluation on the fault case: " + ", ".join(f"{k} = {v:.4g}" for k, v in ev.items()))
