"""Re-export the shipped SB3 policies (policies/ALGO.zip) as data-only policy files (policies/ALGO.npz) and
recompute their manifests' paper-scenario metrics with the deterministic compiled forward pass.

    .venv/bin/python scripts/export_shipped.py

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


def main() -> None:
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
