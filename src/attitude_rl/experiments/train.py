"""``attitude-rl train``: train one algorithm, with TensorBoard logs, periodic evaluation, checkpoints (model,
replay buffer) every K steps, a checkpoint on Ctrl-C, and ``--resume`` from the newest checkpoint that loads.
Checkpoints and outputs are written atomically and the run folder is locked while in use
(:mod:`attitude_rl.experiments.checkpoints`)."""

from __future__ import annotations

import json
import platform
import sys
import time
from importlib.metadata import version
from pathlib import Path

from stable_baselines3.common.callbacks import CallbackList

from attitude_rl.agents.callbacks import PointingEvalCallback, RichProgressCallback, StopAtSteps, evaluate_pointing
from attitude_rl.agents.factory import ALGO_CLASSES, make_env, make_model
from attitude_rl.config.loading import resolve_scenario
from attitude_rl.config.train import TrainConfig
from attitude_rl.experiments.checkpoints import (
    CKPT_PREFIX,
    CheckpointCallback,
    RunLock,
    RunLocked,
    checkpoint_wall_time_s,
    latest_checkpoint,
    list_checkpoints,
    load_latest,
    save_checkpoint,
    write_atomic,
)
from attitude_rl.experiments.validation import as_trained
from attitude_rl.machine import machine_info
from attitude_rl.policy.manifest import Ablations, config_sha256

__all__ = ["CKPT_PREFIX", "RunLocked", "TrainingInterrupted", "latest_checkpoint", "list_checkpoints",
           "run_training", "save_checkpoint"]


class TrainingInterrupted(Exception):
    """Ctrl-C during training; the checkpoint it saved is in ``path``."""

    def __init__(self, path: Path, steps: int):
        super().__init__(f"interrupted at {steps} steps; checkpoint saved to {path}")
        self.path, self.steps = path, steps


def _drop_unstored_step(model) -> None:
    """An interrupt can land between ``env.step`` (counted) and storing its transition: count only what the
    replay buffer holds, so the resumed run redoes that step and ends with every step in its buffer."""
    buf = getattr(model, "replay_buffer", None)
    if buf is not None and not buf.full:
        model.num_timesteps = min(model.num_timesteps, buf.pos * buf.n_envs)


def library_versions() -> dict:
    pkgs = ("attitude_rl", "stable_baselines3", "torch", "gymnasium", "numpy", "numba")
    return {"python": platform.python_version(), **{p: version(p.replace("_", "-")) for p in pkgs}}


def run_training(cfg: TrainConfig, out: Path, seed: int = 0, steps: int | None = None, resume: bool = False,
                 ablations: Ablations = Ablations(), config_file: str | None = None, progress: bool = True,
                 callback=None) -> dict:
    """Train ``cfg.algo`` for ``steps`` (default ``cfg.training.steps``) env steps into ``out``.

    Layout: ``out/tb`` (TensorBoard), ``out/checkpoints`` (``ckpt_<n>_steps.zip`` + replay buffer),
    ``out/model.zip`` (final), ``out/policy.npz`` with ``out/policy.json`` (its data-only export),
    ``out/manifest.json`` (command, config, seed, steps, wall time, versions, eval).
    """
    out = Path(out)
    with RunLock(out):
        if not resume and (found := _previous_run(out)):
            raise ValueError(f"{out} holds a previous run ({found}): --resume continues it, another --out starts a "
                             "new one (a new run here would overwrite its model and mix its checkpoints with "
                             "those of the old one)")
        _check_run_inputs(out, cfg, seed, ablations, resume)
        return _run_training(cfg, out, seed, steps or cfg.training.steps, resume, ablations, config_file, progress,
                             callback)


def _run_inputs(cfg: TrainConfig, seed: int, ablations: Ablations) -> dict:
    """What a run is computed from: its config (by content), seed, ablations and its scenario file's SHA-256."""
    import hashlib

    from attitude_rl.resources import SCENARIO_DIR, locate

    scenario = locate(cfg.scenario, SCENARIO_DIR)
    return {"config": json.loads(json.dumps(cfg.model_dump(), default=str)), "seed": seed,
            "ablations": dict(ablations.__dict__),
            "scenario_sha256": hashlib.sha256(scenario.read_bytes()).hexdigest() if scenario.is_file() else None}


def _check_run_inputs(out: Path, cfg: TrainConfig, seed: int, ablations: Ablations, resume: bool) -> None:
    """A fresh run records its inputs in ``out/inputs.json``; ``--resume`` refuses (``ValueError`` naming what
    changed) to continue a run from other inputs: an edited config or scenario would mix two trainings."""
    path = out / "inputs.json"
    mine = _run_inputs(cfg, seed, ablations)
    if resume and path.is_file():
        try:
            old = json.loads(path.read_bytes().decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError, RecursionError):
            old = None
        if old != mine:
            keys = ["unreadable"] if not isinstance(old, dict) else sorted(
                k for k in mine if old.get(k) != mine[k])
            if "config" in keys and isinstance(old, dict) and isinstance(old.get("config"), dict):
                keys = [f"config.{k}" for k in sorted(mine["config"]) if old["config"].get(k) != mine["config"][k]] + [
                    k for k in keys if k != "config"]
            raise ValueError(f"{out} was trained from other inputs ({', '.join(keys)} differ from its "
                             f"{path.name}): --resume continues a run with the config, scenario and seed it started "
                             "with; use another --out for the new ones")
    out.mkdir(parents=True, exist_ok=True)
    write_atomic(path, json.dumps(mine, indent=2).encode())


def _previous_run(out: Path) -> str:
    """What of an earlier run ``out`` holds (its final model, manifest, checkpoints), or ``""``."""
    found = [p.name for p in (out / "manifest.json", out / "model.zip", out / "policy.npz") if p.exists()]
    ckpts = list((out / "checkpoints").glob("ckpt_*_steps.zip")) if (out / "checkpoints").is_dir() else []
    if ckpts:
        found.append(f"{len(ckpts)} checkpoint{'s' if len(ckpts) > 1 else ''}")
    return ", ".join(found)


def _package_name(path: Path, folder: str) -> str:
    """``FOLDER/...`` for a file of the package's ``data/FOLDER`` (wherever it is installed or checked out), else the
    path as given (relative to here when inside)."""
    p, here = path.resolve(), Path.cwd().resolve()
    for i in range(len(p.parts) - 2):
        if p.parts[i:i + 3] == ("attitude_rl", "data", folder):
            return str(Path(folder, *p.parts[i + 3:]))
    return str(p.relative_to(here)) if p.is_relative_to(here) else str(path)


def _file_sha256(path: Path) -> str | None:
    import hashlib

    from attitude_rl.resources import SCENARIO_DIR, locate

    f = locate(path, SCENARIO_DIR)
    return hashlib.sha256(f.read_bytes()).hexdigest() if f.is_file() else None


def _shipped_config_name(path: Path) -> str:
    """``configs/...`` for a config of the package, else the path as given (relative to here when inside)."""
    return _package_name(path, "configs")


def train_command(algo: str, seed: int, steps: int, out: Path, config_file: str | None,
                  ablations: Ablations, scenario: str | None = None) -> str:
    """The ``attitude-rl train`` command that makes this run (also when a sweep ran it), resumed or not."""
    parts = ["attitude-rl", "train", "--algo", algo, "--seed", str(seed), "--steps", str(steps)]
    if config_file is not None:
        cfg = _shipped_config_name(Path(config_file))
        if cfg != f"configs/{algo}.yaml":  # the default
            parts += ["--config", cfg]
    if scenario is not None:
        parts += ["--scenario", _package_name(Path(scenario), "scenarios")]
    parts += ["--out", str(out)]
    flags = {"no_her": "--no-her", "no_dwc": "--no-dwc", "shared_actor": "--shared-actor",
             "no_redistribution": "--no-redistribution"}
    parts += [flag for key, flag in flags.items() if getattr(ablations, key)]
    return " ".join(parts)


def _run_training(cfg, out: Path, seed: int, steps: int, resume: bool, ablations: Ablations,
                  config_file: str | None, progress: bool, callback) -> dict:
    import io

    ckpt_dir = out / "checkpoints"
    env = make_env(cfg, ablations, seed=seed)
    t_fault = _fault_time(cfg)
    eval_env = make_env(cfg, ablations, seed=seed + 1000, evaluation=True,
                        eval_duration_s=cfg.training.eval_duration_s)
    tb = str(out / "tb")
    off_policy = cfg.algo in ("td3", "td3hd")
    start, skipped = None, []
    if resume:
        model, start, skipped = load_latest(ALGO_CLASSES[cfg.algo], ckpt_dir, off_policy, env=env,
                                            tensorboard_log=tb)
    else:
        model = make_model(cfg, env, seed, ablations, tensorboard_log=tb, steps=steps)
    evaluator = PointingEvalCallback(eval_env, cfg.training.eval_every, t_fault)
    # every checkpoint_every steps, but at least four times per run so that a short run can be resumed too
    every = min(cfg.training.checkpoint_every, max(steps // 4, 100))
    stop = StopAtSteps(steps, store_last=off_policy)
    # training wall time over all of the run's sessions: what the checkpoint resumed from had recorded, plus this one
    prior = checkpoint_wall_time_s(start[0]) if start else 0.0
    t0 = time.perf_counter()
    clock = (lambda: prior + time.perf_counter() - t0) if prior is not None else None  # noqa: E731
    callbacks = [CheckpointCallback(ckpt_dir, every, clock), evaluator, stop]
    if progress:
        callbacks.append(RichProgressCallback(steps, evaluator))
    if callback is not None:
        callbacks.append(callback)
    remaining = steps - model.num_timesteps
    try:
        if remaining > 0:
            model.learn(total_timesteps=remaining, callback=CallbackList(callbacks),
                        reset_num_timesteps=start is None, tb_log_name=cfg.algo)
    except KeyboardInterrupt:
        _drop_unstored_step(model)
        raise TrainingInterrupted(save_checkpoint(model, ckpt_dir, clock() if clock else None),
                                  model.num_timesteps) from None
    model.num_timesteps -= stop.refused  # the step beyond ``steps`` was counted, not stored
    wall = time.perf_counter() - t0
    save_checkpoint(model, ckpt_dir, clock() if clock else None)
    buf = io.BytesIO()
    model.save(buf)
    write_atomic(out / "model.zip", buf.getvalue())
    final_eval = evaluate_pointing(model, eval_env, t_fault)
    config = json.loads(json.dumps({**cfg.model_dump(), "scenario": _package_name(Path(cfg.scenario), "scenarios")},
                                   default=str))
    manifest = {
        "command": train_command(cfg.algo, seed, steps, out, config_file, ablations,
                                 _scenario_override(cfg, config_file)),
        "invoked_as": " ".join(["attitude-rl", *sys.argv[1:]]) if sys.argv[0].endswith("attitude-rl") else None,
        "algo": cfg.algo, "config_file": None if config_file is None else _shipped_config_name(Path(config_file)),
        "config": config,
        "config_sha256": config_sha256(config),
        # the env as flown in training, every vehicle-sized key as its vehicle derived it (what flight uses), and
        # the flight software around the policy that training does not see, resolved on the training vehicle
        **as_trained(cfg, ablations),
        "scenario_sha256": _file_sha256(Path(cfg.scenario)),
        "seed": seed, "steps": steps,
        "num_timesteps": int(model.num_timesteps), "resumed_from": str(start[0]) if start else None,
        "skipped_checkpoints": [{"file": str(p), "reason": r} for p, r in skipped],
        # over every session of the run (None when a checkpoint it resumed from recorded none)
        "wall_time_s": prior + wall if prior is not None else None, "wall_time_this_session_s": wall,
        "ablations": ablations.__dict__, "versions": library_versions(), "machine": machine_info(),
        "eval": final_eval,
    }
    write_atomic(out / "manifest.json", json.dumps(manifest, indent=2, default=str).encode())
    from attitude_rl.agents.export import export_policy

    export_policy(out)  # policy.npz + policy.json: what evaluate, paper, campaign and ship fly
    return manifest


def _scenario_override(cfg: TrainConfig, config_file: str | None) -> str | None:
    """``cfg.scenario`` when it is not the config file's own (``--scenario``), else None."""
    if config_file is None or not Path(config_file).is_file():
        return None
    from attitude_rl.config.train import load_train_config

    own = load_train_config(config_file).scenario
    return None if Path(own).resolve() == Path(cfg.scenario).resolve() else cfg.scenario


def _fault_time(cfg: TrainConfig) -> float | None:

    faults = resolve_scenario(cfg.scenario).faults
    return min(f.start_s for f in faults) if faults else None
