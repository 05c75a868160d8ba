"""Which of a training run's policies to ship: its final one, or the checkpoint that flies best on validation
episodes of its vehicle (the rule of SB3's ``EvalCallback`` best model, on this project's own metric).

``validation``: every checkpoint of the run (``RUN/checkpoints/ckpt_N_steps.zip``, the last one being the final
policy) is flown on the 16 validation episodes drawn around the run's own scenario
(:func:`~attitude_rl.experiments.validation.validation_scenarios`: its first fault, kind and parameters, on a random
wheel at a random time, initial errors up to 30 deg; seeds ``[7, k]``); the one with the lowest mean
post-fault RMS error over them is chosen, ties to the later checkpoint. The scenario's own case, which ``ship`` and
``evaluate`` report, takes no part in the choice. The weights are read as :func:`~attitude_rl.agents.export.
build_model_from_weights` reads them (no code of the zip runs), and the chosen checkpoint is exported to a data-only
policy with the run's manifest plus a ``checkpoint`` record (its steps, training wall time and every checkpoint's
score), so that the shipped file says which policy of the run it is.
"""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import numpy as np

from attitude_rl.experiments.checkpoints import checkpoint_wall_time_s, list_checkpoints

CHECKPOINT_RULES = {
    "final": "the run's final policy",
    "validation": "the run's checkpoint with the lowest mean post-fault RMS over 16 validation episodes drawn around "
                  "its vehicle (experiments/validation.py, seeds [7, k]; the own case takes no part)",
}
# the validation rule of a fleet-wide run (its config has ``fleet``)
FLEET_VALIDATION_RULE = ("the run's checkpoint with the lowest geometric mean over the vehicles of fleet.vehicles of "
                         "each one's mean post-fault RMS over its 16 validation episodes (experiments/validation.py, "
                         "seeds [7, k]; no vehicle's own case takes part)")


def checkpoint_scores(run: Path, sc) -> list[dict]:
    """Every checkpoint of ``run`` (fewest steps first) with its validation score on ``sc``'s episodes."""
    from attitude_rl.agents.export import build_model_from_weights
    from attitude_rl.config.train import TrainConfig
    from attitude_rl.experiments.validation import validate, validation_scenarios
    from attitude_rl.resources import SCENARIO_DIR, locate

    manifest = json.loads((Path(run) / "manifest.json").read_text())
    cfg = TrainConfig.model_validate(manifest["config"])
    cfg = cfg.model_copy(update={"scenario": str(locate(cfg.scenario, SCENARIO_DIR))})
    if cfg.fleet is not None:
        return _fleet_scores(run, manifest, cfg)
    scs = validation_scenarios(sc)  # the own case first: flown in the batch, not scored (it is what is reported)
    out = []
    for zip_path, steps in reversed(list_checkpoints(Path(run) / "checkpoints")):
        model = build_model_from_weights(zip_path, manifest)
        v = validate(model, cfg, scs, manifest.get("ablations"))
        out.append({"steps": steps, "file": f"checkpoints/{zip_path.name}",
                    "train_wall_time_s": checkpoint_wall_time_s(zip_path),
                    "validation_rms_post_mean_deg": _finite_or_none(v.episodes_rms_post_mean_deg),
                    "validation_rms_post_max_deg": _finite_or_none(v.episodes_rms_post_max_deg)})
    return out


def _fleet_scores(run: Path, manifest: dict, cfg) -> list[dict]:
    """A fleet-wide run's checkpoints scored on every vehicle of ``fleet.vehicles``: the geometric mean over the
    vehicles of each one's validation mean (scale-free: a vehicle that points to 0.03 deg counts as much as one
    that points to 0.3), with the per-vehicle means beside it. Each checkpoint is flown as it would ship, by its
    data-only export (the compiled path)."""
    from attitude_rl.agents.export import arrays_from_model, build_model_from_weights
    from attitude_rl.config import load_scenario
    from attitude_rl.dynamics.plant import SimulationDiverged
    from attitude_rl.experiments.evaluate import summarize_run
    from attitude_rl.experiments.simulate import run_closed_loop_batch
    from attitude_rl.experiments.validation import training_manifest, validation_scenarios
    from attitude_rl.policy.compiled import CompiledPolicy
    from attitude_rl.policy.flight import CompiledActor, PolicyController
    from attitude_rl.resources import SCENARIO_DIR, locate

    batches = {Path(v).stem: validation_scenarios(load_scenario(locate(v, SCENARIO_DIR)))[1:]  # no own case
               for v in cfg.fleet.vehicles}
    flown_as = training_manifest(cfg, manifest.get("ablations"))
    out = []
    for zip_path, steps in reversed(list_checkpoints(Path(run) / "checkpoints")):
        actor = CompiledActor(CompiledPolicy(arrays_from_model(build_model_from_weights(zip_path, manifest))))
        means = {}
        for k, scs in batches.items():
            try:
                trs = run_closed_loop_batch(scs, PolicyController(actor, flown_as, scs))
                means[k] = float(np.mean([summarize_run(tr, sc).rms_post_deg for tr, sc in zip(trs, scs, strict=True)]))
            except SimulationDiverged:
                means[k] = math.inf
        finite = all(math.isfinite(m) and m > 0 for m in means.values())
        geo = math.exp(sum(math.log(m) for m in means.values()) / len(means)) if finite else math.inf
        out.append({"steps": steps, "file": f"checkpoints/{zip_path.name}",
                    "train_wall_time_s": checkpoint_wall_time_s(zip_path),
                    "validation_rms_post_mean_deg": _finite_or_none(geo),
                    "validation_rms_post_mean_deg_by_vehicle": {k: _finite_or_none(m) for k, m in means.items()}})
    return out


def _finite_or_none(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def best_of(scores: list[dict]) -> dict:
    """The checkpoint with the lowest validation mean (a diverged one never), ties to the later one."""
    key = lambda s: (s["validation_rms_post_mean_deg"] is None,  # noqa: E731
                     s["validation_rms_post_mean_deg"] or 0.0, -s["steps"])
    return min(scores, key=key)


def stage_checkpoint(run: Path, sc, dest: Path) -> dict:
    """Export ``run``'s best checkpoint by the ``validation`` rule into folder ``dest`` (``policy.npz``,
    ``policy.json``, ``model.zip``, ``manifest.json``: a run folder whose final policy is that checkpoint); returns
    its ``checkpoint`` record. A run without checkpoints is refused (its final policy is all there is: ship it with
    ``final``)."""
    from attitude_rl.agents.export import export_policy
    from attitude_rl.files import write_atomic
    from attitude_rl.policy.manifest import PolicyError

    run = Path(run)
    scores = checkpoint_scores(run, sc)
    if not scores:
        raise PolicyError(f"{run}: no checkpoints to choose from (checkpoints/ckpt_N_steps.zip); ship its final "
                          "policy with --checkpoint final")
    best = best_of(scores)
    fleet = json.loads((run / "manifest.json").read_text())["config"].get("fleet") is not None
    record = {"rule": FLEET_VALIDATION_RULE if fleet else CHECKPOINT_RULES["validation"], "steps": best["steps"],
              "file": best["file"],
              "train_wall_time_s": best["train_wall_time_s"],
              "validation_rms_post_mean_deg": best["validation_rms_post_mean_deg"], "scores": scores}
    dest.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(run / best["file"], dest / "model.zip")
    manifest = json.loads((run / "manifest.json").read_text())
    manifest["checkpoint"] = record
    write_atomic(dest / "manifest.json", json.dumps(manifest, indent=2, default=str).encode())
    export_policy(dest)
    return record
