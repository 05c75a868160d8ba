"""Validation of a policy while it trains, with the project's own metrics (what ``evaluate`` prints).

The validation set: the scenario's own case (the paper case by default) and ``n`` fixed episodes of it with its
first fault (kind and parameters; the paper case's: unresponsive) on a random wheel at a random time in [1/8, 5/8]
of the horizon (1000-5000 s of the paper case)
and an initial attitude error up to 30 deg about a random axis (``default_rng([seed, k])``), flown as one batch by
the batched closed loop with the policy as flight software (:class:`~attitude_rl.policy.flight.PolicyController`).
The bar of ``benchmarks/bench_learn.py``: post-fault RMS error <= 0.1 deg (or the PD's own) on the own case and in
the mean over the episodes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from attitude_rl.config.scenario import Scenario
from attitude_rl.experiments.ensemble import random_rotation


def validation_scenarios(sc: Scenario, n: int = 16, seed: int = 7, max_angle_deg: float = 30.0) -> list[Scenario]:
    """The paper case followed by ``n`` validation episodes (see the module docstring)."""
    out = [sc]
    d = sc.simulation.duration_s  # the faults between 1/8 and 5/8 of the horizon (1000-5000 s of the paper's 8000)
    for k in range(n):
        rng = np.random.default_rng([seed, k])
        sigma = random_rotation(sc.target.sigma_RN, rng, max_angle_deg)
        fault = sc.faults[0].model_copy(update={"wheel": int(rng.integers(sc.wheels.n_wheels)),
                                                "start_s": float(rng.uniform(0.125 * d, 0.625 * d))})
        out.append(sc.model_copy(update={"name": f"{sc.name}-validation-{k}", "faults": [fault],
                                         "initial": sc.initial.model_copy(update={"sigma_BN": sigma.tolist()})}))
    return out


@dataclass(frozen=True)
class Validation:
    paper_rms_post_deg: float
    episodes_rms_post_mean_deg: float
    episodes_rms_post_max_deg: float

    def reaches(self, bar_deg: float) -> bool:
        return self.paper_rms_post_deg <= bar_deg and self.episodes_rms_post_mean_deg <= bar_deg


def validate(model, cfg, scs: list[Scenario], ablations: dict | None = None) -> Validation:
    """Fly the SB3 ``model`` (trained with config ``cfg``) on the validation batch ``scs``."""
    from attitude_rl.agents.trusted import TorchActor
    from attitude_rl.dynamics.plant import SimulationDiverged
    from attitude_rl.experiments.evaluate import summarize_run
    from attitude_rl.experiments.simulate import run_closed_loop_batch
    from attitude_rl.policy.flight import PolicyController

    manifest = training_manifest(cfg, ablations)
    was_training = model.policy.training
    model.policy.set_training_mode(False)
    try:
        trs = run_closed_loop_batch(scs, PolicyController(TorchActor(model), manifest, scs))
    except SimulationDiverged:  # a policy that makes the truth model diverge fails its validation
        return Validation(math.inf, math.inf, math.inf)
    finally:
        model.policy.set_training_mode(was_training)
    rms = [summarize_run(tr, s).rms_post_deg for tr, s in zip(trs, scs, strict=True)]
    ep = np.asarray(rms[1:], float)
    return Validation(float(rms[0]), float(np.mean(ep)) if len(ep) else math.nan,
                      float(np.max(ep)) if len(ep) else math.nan)


def training_manifest(cfg, ablations: dict | None = None) -> dict:
    """The manifest a model in training flies under: its config, ablations, ``env_as_trained`` (the env it
    trains in, every vehicle-sized key as its vehicle derives it, as ``train`` writes it) and ``flight_as_trained``
    (the flight software around it, :mod:`attitude_rl.policy.trim`)."""
    from attitude_rl.policy.manifest import Ablations

    abl = dict(ablations or {})
    return {"algo": cfg.algo, "config": cfg.model_dump(), "ablations": abl, **as_trained(cfg, Ablations(**abl))}


def as_trained(cfg, ablations) -> dict:
    """The manifest's ``env_as_trained`` and ``flight_as_trained`` of training config ``cfg`` with ``ablations``
    (an :class:`~attitude_rl.policy.manifest.Ablations`), resolved on its training vehicle: what ``train`` writes
    and what a model in training flies under."""
    from attitude_rl.config.loading import resolve_scenario
    from attitude_rl.policy.manifest import env_overrides, explicit_env
    from attitude_rl.policy.trim import flight_as_trained

    trained = resolve_scenario(cfg.scenario, env_overrides(cfg, ablations, False))
    return {"env_as_trained": explicit_env(trained), "flight_as_trained": flight_as_trained(cfg, trained)}


def pd_bar_deg(scenario=None) -> float:
    """The PD's own post-fault RMS error on the paper case (0.267 deg), or on the own case of ``scenario`` (a file):
    the bar of the direct-torque path (``bench_learn.py --bar pd``), flown."""
    from attitude_rl.config import load_scenario
    from attitude_rl.experiments.evaluate import summarize_run
    from attitude_rl.experiments.paper import paper_scenario
    from attitude_rl.experiments.simulate import run_closed_loop

    sc = paper_scenario() if scenario is None else load_scenario(scenario)
    return float(summarize_run(run_closed_loop(sc, "pd"), sc).rms_post_deg)
