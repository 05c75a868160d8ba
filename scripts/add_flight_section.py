"""Give finished training runs the ``flight`` section their config file has now: flight software around the policy
(:mod:`attitude_rl.policy.trim`) that training never reads, so a run trained from the file without it has the
weights the file trains today, bit for bit (a run's weights are a function of the rest of its config, seed and
steps).

    .venv/bin/python scripts/add_flight_section.py runs/fleet/*/td3hd-s? runs/direct/td3hd-s?

For each run whose manifest's config is its config file's (by the path the manifest names, with the run's
scenario) in every key but ``flight``: ``config.flight`` from the file, ``config_sha256``, ``flight_as_trained``
(resolved on the run's training vehicle, as ``train`` writes it) and ``flight_section_added`` (what was added, and
from which file). A run whose config differs elsewhere is refused (exit 2): retrain it. ``ship`` then validates and
flies the checkpoints with the flight software the manifest records.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from attitude_rl.config.loading import resolve_scenario
from attitude_rl.config.train import TrainConfig, load_train_config
from attitude_rl.files import write_atomic
from attitude_rl.policy.manifest import Ablations, config_sha256, env_overrides
from attitude_rl.policy.trim import flight_as_trained
from attitude_rl.resources import CONFIG_DIR, SCENARIO_DIR, locate


def add(run: Path) -> str:
    path = run / "manifest.json"
    man = json.loads(path.read_text())
    name = man.get("config_file")
    if not isinstance(name, str) or "configs/" not in name:
        raise SystemExit(f"{path}: no shipped config file named (key 'config_file' is {name!r})")
    rel = name[name.index("configs/"):]
    file_cfg = load_train_config(locate(rel, CONFIG_DIR))
    mine = TrainConfig.model_validate(man["config"]).model_dump()
    theirs = file_cfg.model_dump()
    theirs["scenario"] = mine["scenario"]  # the run's --scenario
    differs = sorted(k for k in set(mine) | set(theirs) if k != "flight" and mine.get(k) != theirs.get(k))
    if differs:
        raise SystemExit(f"{path}: its config differs from {rel} in {', '.join(differs)}: not the training the file "
                         "describes (retrain it)")
    config = json.loads(json.dumps({**man["config"], "flight": theirs["flight"]}, default=str))
    cfg = TrainConfig.model_validate({**config, "scenario": str(locate(config["scenario"], SCENARIO_DIR))})
    trained = resolve_scenario(cfg.scenario, env_overrides(cfg, Ablations(**man.get("ablations", {})), False))
    man.update({"config": config, "config_sha256": config_sha256(config),
                "flight_as_trained": flight_as_trained(cfg, trained),
                "flight_section_added": {"from": rel, "keys": ["config.flight", "flight_as_trained"],
                                         "why": "flight software the training does not read: the weights are "
                                                "those the file trains"}})
    write_atomic(path, json.dumps(man, indent=2, default=str).encode())
    return f"{run}: flight {config['flight']} -> {man['flight_as_trained']}"


def main(argv: list[str]) -> int:
    if not argv:
        print(__doc__)
        return 2
    for run in argv:
        print(add(Path(run)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
