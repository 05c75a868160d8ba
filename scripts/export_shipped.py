"""Re-export the shipped SB3 policies (policies/ALGO.zip) as data-only policy files (policies/ALGO.npz) and
recompute their manifests' paper-scenario metrics with the deterministic compiled forward pass.

    .venv/bin/python scripts/export_shipped.py            # the residual policies: re-export and re-fly
    .venv/bin/python scripts/export_shipped.py --hashes   # every shipped manifest: its config and scenario by content

Only the weights of each zip are read (``attitude-rl export``). The other training seeds' metrics in each
manifest (``seeds``) were measured on the training machine with the torch path; their models are not shipped,
so they are kept and marked as such (``metrics_path``); the shipped seed keeps the metrics it was selected on
(``metrics_at_selection``).
"""

from __future__ import annotations

import json

from attitude_rl.agents.export import export_policy
from attitude_rl.analysis.metrics import json_safe
from attitude_rl.experiments.evaluate import LEARNED, summarize_run
from attitude_rl.experiments.paper import paper_scenario
from attitude_rl.experiments.simulate import run_closed_loop
from attitude_rl.policy.flight import PolicyController, load_actor
from attitude_rl.resources import POLICY_DIR


def add_hashes() -> None:
    """``config_sha256`` (the embedded training config by content), ``scenario_sha256`` (the scenario file it
    names, relative to the package) and, where missing, ``env_as_trained`` (the env as its training vehicle derives
    it) in every shipped manifest, beside the relative names it already holds."""
    import hashlib

    from attitude_rl.config.train import TrainConfig
    from attitude_rl.policy.manifest import Ablations, config_sha256, trained_env
    from attitude_rl.resources import SCENARIO_DIR, locate

    for path in sorted(POLICY_DIR.rglob("*.json")):
        man = json.loads(path.read_text())
        if "config" not in man:
            continue
        scenario = locate(man["config"]["scenario"], SCENARIO_DIR)
        man["config_sha256"] = config_sha256(man["config"])
        man["scenario_sha256"] = hashlib.sha256(scenario.read_bytes()).hexdigest()
        if "env_as_trained" not in man:  # as its training vehicle derives it (the rule of its training, kept)
            man["env_as_trained"] = trained_env(man, TrainConfig.model_validate(man["config"]),
                                                Ablations(**man.get("ablations", {})))
        path.write_text(json.dumps(man, indent=2, default=str))
        print(f"{path.relative_to(POLICY_DIR)}: config {man['config_sha256'][:12]}, scenario "
              f"{man['config']['scenario']} {man['scenario_sha256'][:12]}")


def main() -> None:
    import sys

    if "--hashes" in sys.argv[1:]:
        add_hashes()
        return
    sc = paper_scenario()
    for algo in LEARNED:
        man = export_policy(POLICY_DIR / f"{algo}.zip")
        actor, man = load_actor(POLICY_DIR / f"{algo}.npz")
        s = summarize_run(run_closed_loop(sc, PolicyController(actor, man, sc, name=algo)), sc)
        metrics = {k: json_safe(v) for k, v in s.as_dict().items()}
        man["paper_metrics"] = metrics
        man["paper_metrics_path"] = "compiled float64 forward pass of the exported policy file (any x86-64 CPU)"
        for e in man.get("seeds", []):
            if e["seed"] == man["seed"]:
                e.setdefault("metrics_at_selection", e["metrics"])  # what `ship` chose on (torch, training CPU)
                e["metrics"] = metrics
                e["metrics_path"] = man["paper_metrics_path"]
            else:
                e.setdefault("metrics_path", "torch float32 on the training machine (AMD EPYC Zen 1); model not "
                                             "shipped")
        path = POLICY_DIR / f"{algo}.json"
        path.write_text(json.dumps(man, indent=2, default=str))
        print(f"{algo}: rms_pre {metrics['rms_pre_deg']:.6g} rms_post {metrics['rms_post_deg']:.6g} -> {path}")


if __name__ == "__main__":
    main()
