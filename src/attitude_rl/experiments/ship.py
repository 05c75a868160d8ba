"""``attitude-rl ship``: evaluate every seed's training run of one algorithm on the runs' own scenario, copy the best
one's data-only policy file to ``policies/ALGO.npz`` (its SB3 zip to ``policies/ALGO.zip``, the training
artefact) and write ``policies/ALGO.json``: the training manifest of that run (its
exact ``attitude-rl train`` command, config, seed, steps, wall time, library versions) plus every seed's
evaluation (the spread that ``attitude-rl paper`` reports) and the commands that retrain all seeds.

Selection (``selection``): ``paper``, the lowest post-fault RMS pointing error on the scenario the runs trained for
(their config's ``scenario``, flown whole: the paper scenario for the shipped configs; choosing on the scenario that
is also reported favours the shipped seed; the seeds' mean and spread, reported next to it, are not selected); or
``validation``, the highest success rate over tuning cases drawn around that vehicle (seeds 100-102, never reported:
for the paper vehicle the campaign's nine scenario files, :func:`~attitude_rl.experiments.campaign.tuning_spec`;
for any other the runs' scenario file with the campaign's case generator), ties broken by the mean post-fault RMS
over the cases every seed solves, as the gains were tuned. The second is for policies whose paper-case numbers cannot
tell seeds apart (flight mode: after the fault its residual is gated off, and the seeds' post-fault RMS on the
paper case differs in the seventh digit).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from attitude_rl.agents.export import export_policy
from attitude_rl.analysis.metrics import json_safe
from attitude_rl.experiments.evaluate import POLICY_DIR, summarize_run
from attitude_rl.experiments.simulate import run_closed_loop
from attitude_rl.files import write_atomic
from attitude_rl.policy.flight import PolicyController, load_actor
from attitude_rl.policy.manifest import PolicyError, manifest_path, read_manifest

SELECTIONS = {
    "paper": "lowest rms_post_deg on the runs' own scenario (the paper's for the shipped configs)",
    "validation": "highest success rate on tuning cases drawn around the runs' vehicle (seeds 100-102, 1500 s; never "
                  "reported), ties: lowest mean rms_post_deg over the cases every seed solves",
}
VALIDATION_RUNS = 54


def evaluate_run(run: Path, sc) -> dict:
    """Paper-scenario metrics of the final policy of training run folder ``run`` (flown from its exported
    ``policy.npz``; a run without one is exported first, reading only the weights of its ``model.zip``)."""
    run = Path(run)
    if not (run / "policy.npz").exists():
        export_policy(run)
    actor, manifest = load_actor(run)
    tr = run_closed_loop(sc, PolicyController(actor, manifest, sc, name=manifest["algo"]))
    s = summarize_run(tr, sc)
    return {"run": str(run), "seed": manifest["seed"], "command": retrain_command(manifest, run),
            "steps": manifest["steps"],
            "wall_time_s": manifest["wall_time_s"], "metrics": {k: json_safe(v) for k, v in s.as_dict().items()}}


def retrain_command(manifest: dict, run: Path) -> str:
    """The ``attitude-rl train`` command that retrains run ``run`` (from its manifest's algorithm, seed, steps,
    config file and ablations; a shipped config named as ``configs/...``, not by a machine's path)."""
    from attitude_rl.experiments.train import train_command
    from attitude_rl.policy.manifest import Ablations

    return train_command(manifest["algo"], manifest["seed"], manifest["steps"], Path(run),
                         manifest.get("config_file"), Ablations(**manifest.get("ablations", {})),
                         _scenario_option(manifest))


def _scenario_option(manifest: dict) -> str | None:
    """The ``--scenario`` a run was trained with: its config's scenario where it is not its config file's own."""
    from attitude_rl.config.train import load_train_config
    from attitude_rl.experiments.train import _package_name
    from attitude_rl.resources import CONFIG_DIR

    theirs, file = (manifest.get("config") or {}).get("scenario"), manifest.get("config_file")
    if not isinstance(theirs, str) or not isinstance(file, str):
        return None
    path = _shipped_file(file, "configs", CONFIG_DIR)
    if not path.is_file():
        return None
    try:
        own = load_train_config(path).scenario
    except ValueError:
        return None
    mine = _package_name(Path(theirs), "scenarios")
    return None if _package_name(Path(own), "scenarios") == mine else mine


RUN_KEYS = {"seed": int, "steps": int, "wall_time_s": (int, float)}


def read_run_manifest(run: Path) -> dict:
    """The manifest ``attitude-rl train`` writes into a finished run folder, validated as a policy manifest
    (:func:`~attitude_rl.policy.manifest.read_manifest`) plus the run's own keys; else :class:`PolicyError`
    naming the file and the key."""
    path = manifest_path(run)
    if not path.is_file():
        raise PolicyError(f"{run}: not a finished training run (no {path.name}: `attitude-rl train` writes it at "
                          "the end)")
    man = read_manifest(path)
    for key, kind in RUN_KEYS.items():
        if not isinstance(man.get(key), kind) or isinstance(man.get(key), bool):
            raise PolicyError(f"{path}: key {key!r} is {man.get(key)!r}: not the manifest of a training run "
                              "(`attitude-rl train` writes it)")
    return man


def _key(m: dict) -> float:
    v = m["metrics"].get("rms_post_deg")
    return float("inf") if v in (None, "inf") else float(v)


def run_scenario_file(run: Path) -> Path:
    """The scenario file run ``run`` trained for (its manifest's ``config.scenario``; a path of the machine that
    trained it, or a shipped name, finds the shipped file of that name)."""
    from attitude_rl.resources import SCENARIO_DIR, locate

    man = read_run_manifest(run)
    scenario = (man.get("config") or {}).get("scenario")
    if not isinstance(scenario, str):
        raise PolicyError(f"{manifest_path(run)}: key 'config.scenario' is {scenario!r}: no scenario to judge it on")
    path = _shipped_file(scenario, "scenarios", SCENARIO_DIR)
    path = locate(path, SCENARIO_DIR) if not path.is_file() else path
    if not path.is_file():
        raise PolicyError(f"{manifest_path(run)}: its scenario {scenario} (key 'config.scenario') is not here")
    return path


def _shipped_file(name: str, folder: str, data_dir: Path) -> Path:
    """``name`` if it is a file here, else for a portable ``FOLDER/...`` name the package's file of that path."""
    path = Path(name)
    if not path.is_file() and path.parts[:1] == (folder,):
        path = data_dir.joinpath(*path.parts[1:])
    return path


def shipped_from(run: Path, policies: Path) -> tuple[Path, dict] | None:
    """The policy file that :func:`ship` wrote into ``policies`` from ``run`` and its manifest: the seed's file
    (``seeds/ALGO-sSEED.npz``, or ``ALGO.npz`` for an algorithm shipped from one seed) whose seed and config are the
    run's; None where there is none."""
    man = read_run_manifest(run)
    for path in (policies / "seeds" / f"{man['algo']}-s{man['seed']}.npz", policies / f"{man['algo']}.npz"):
        record = json.loads(path.with_suffix(".json").read_text()) if path.exists() else {}
        if record.get("seed") == man["seed"] and record.get("config_sha256") == man.get("config_sha256"):
            return path, record
    return None


def runs_scenario(runs: list[Path]):
    """``(scenario, file)`` the runs trained for; :class:`PolicyError` if they trained for different vehicles."""
    from attitude_rl.config import load_scenario

    files = [run_scenario_file(Path(r)) for r in runs]
    scs = [load_scenario(f) for f in files]
    for r, f, sc in zip(runs, files, scs, strict=True):
        if sc.model_dump(exclude={"env"}) != scs[0].model_dump(exclude={"env"}):
            raise PolicyError(f"{r} trained for {f}, {runs[0]} for {files[0]}: ship the runs of one scenario at a "
                              "time")
    return scs[0], files[0]


def validation_spec(scenario_file: Path | None, runs: int = VALIDATION_RUNS):
    """The tuning cases drawn around the vehicle of ``scenario_file`` (None or the paper's: the campaign's nine
    files of the paper vehicle)."""
    from attitude_rl.experiments.campaign import TUNING_SEEDS, CampaignSpec, tuning_spec
    from attitude_rl.resources import PAPER_SCENARIO

    if scenario_file is None or Path(scenario_file).resolve() == PAPER_SCENARIO.resolve():
        return tuning_spec(runs)
    return CampaignSpec(controllers=(), seeds=TUNING_SEEDS, runs=runs, duration_s=1500.0,
                        scenarios=(str(scenario_file),))


def validation_rows(run: Path, runs: int = VALIDATION_RUNS, scenario_file: Path | None = None) -> list[dict]:
    """The campaign rows of run ``run``'s exported policy over the first ``runs`` tuning cases of its vehicle."""
    from attitude_rl.experiments.campaign import fly_cases

    return fly_cases(validation_spec(scenario_file, runs), str(Path(run) / "policy.npz"))


def _finite_mean(rows: list[dict], key: str) -> float | None:
    """Mean of ``key`` over the rows that have a finite value (a diverged case has no metrics)."""
    xs = [float(r[key]) for r in rows if r.get(key) not in (None, "") and np.isfinite(float(r[key]))]
    return float(np.mean(xs)) if xs else None


def select_on_validation(rows_by_seed: list[list[dict]]) -> tuple[int, list[dict]]:
    """The index of the best seed by the ``validation`` rule, and each seed's summary (cases, success rate, mean
    post-fault RMS over the cases every seed solves, mean effort and torque total variation)."""
    solved = set.intersection(*({r["case"] for r in rows if r["success"]} for rows in rows_by_seed))
    summaries = []
    for rows in rows_by_seed:
        common = [float(r["rms_post_deg"]) for r in rows if r["case"] in solved]
        summaries.append({"cases": len(rows), "success_rate": float(np.mean([bool(r["success"]) for r in rows])),
                          "cases_solved_by_every_seed": len(solved),
                          "rms_post_mean_deg_solved_by_every_seed": float(np.mean(common)) if common else None,
                          "effort_mean_nms": _finite_mean(rows, "effort_nms"),
                          "torque_tv_mean_nm_per_s": _finite_mean(rows, "torque_tv_nm_per_s"),
                          "diverged": sum(bool(r.get("error")) for r in rows)})
    best = min(range(len(summaries)), key=lambda i: (-summaries[i]["success_rate"],
                                                     summaries[i]["rms_post_mean_deg_solved_by_every_seed"] or 0.0))
    return best, summaries


def ship(algo: str, runs: list[Path], sc=None, policies: Path = POLICY_DIR, selection: str = "paper",
         validation_runs: int = VALIDATION_RUNS, with_seeds: bool = False, checkpoint: str = "final") -> dict:
    """Ship the best of ``runs`` as ``policies/ALGO.npz`` + ``.json`` (+ its SB3 ``.zip``); ``with_seeds``: also
    every seed's exported policy as ``policies/seeds/ALGO-sSEED.npz`` + ``.json`` (its own manifest, retrain command
    and paper-case metrics), so that each seed can be flown. ``sc``: the scenario to judge on (None: the one the
    runs trained for, :func:`runs_scenario`). ``checkpoint``: which policy of each run is its seed's
    (:data:`~attitude_rl.experiments.best_checkpoint.CHECKPOINT_RULES`): the final one, or its best checkpoint on
    validation episodes of the vehicle."""
    import tempfile

    from attitude_rl.experiments.best_checkpoint import CHECKPOINT_RULES

    if selection not in SELECTIONS:
        raise ValueError(f"selection {selection!r}; allowed: {', '.join(SELECTIONS)}")
    if checkpoint not in CHECKPOINT_RULES:
        raise ValueError(f"checkpoint {checkpoint!r}; allowed: {', '.join(CHECKPOINT_RULES)}")
    with tempfile.TemporaryDirectory(prefix="attitude-rl-ship-") as tmp:
        return _ship(algo, runs, sc, Path(policies), selection, validation_runs, with_seeds, checkpoint, Path(tmp))


def _seed_policies(runs: list[Path], sc, checkpoint: str, tmp: Path) -> tuple[list[Path], list[dict]]:
    """Each run's policy to ship (its own folder for its final policy; for ``validation`` its best checkpoint
    staged as a run folder under ``tmp``) and its evaluation on ``sc``, under the run's name and retrain command."""
    from attitude_rl.experiments.best_checkpoint import stage_checkpoint

    src, evals = [], []
    for i, r in enumerate(runs):
        record = None
        src.append(Path(r))
        if checkpoint == "validation":
            src[i] = tmp / f"run-{i}"
            record = stage_checkpoint(Path(r), sc, src[i])
        e = evaluate_run(src[i], sc)
        e.update({"run": str(r), "command": retrain_command(read_run_manifest(Path(r)), Path(r))})
        if record is not None:
            e["checkpoint"] = {k: v for k, v in record.items() if k != "rule"}
        evals.append(e)
    return src, evals


def _ship(algo, runs, sc, policies: Path, selection, validation_runs, with_seeds, checkpoint, tmp: Path) -> dict:
    from attitude_rl.experiments.best_checkpoint import CHECKPOINT_RULES, FLEET_VALIDATION_RULE

    for r in runs:
        man = read_run_manifest(Path(r))
        if man["algo"] != algo:
            raise ValueError(f"{r}: a {man['algo']} run, not {algo}")
    file = None
    if sc is None:
        sc, file = runs_scenario(runs)
    src, evals = _seed_policies(runs, sc, checkpoint, tmp)
    fleet = read_run_manifest(Path(runs[0]))["config"].get("fleet") is not None
    rule = CHECKPOINT_RULES[checkpoint]
    if fleet and selection == "validation":  # the seed whose chosen checkpoint flies the fleet's validation best
        if checkpoint != "validation":
            raise ValueError("a fleet-wide policy's seeds are compared on the fleet's validation episodes: ship with "
                             "--checkpoint validation")
        best_i = int(np.argmin([e["checkpoint"]["validation_rms_post_mean_deg"] or np.inf for e in evals]))
        rule = FLEET_VALIDATION_RULE
    elif selection == "validation":
        best_i, summaries = select_on_validation([validation_rows(p, validation_runs, file) for p in src])
        for e, v in zip(evals, summaries, strict=True):
            e["validation"] = v
    else:
        best_i = int(np.argmin([_key(e) for e in evals]))
    best = src[best_i]
    manifest = json.loads((best / "policy.json").read_text())
    manifest["command"] = evals[best_i]["command"]
    manifest.update({"name": algo, "selection": SELECTIONS[selection], "checkpoint_rule": rule,
                     "paper_metrics": evals[best_i]["metrics"], "seeds": evals,
                     "retrain": [e["command"] for e in evals]})
    policies.mkdir(parents=True, exist_ok=True)
    # each file written atomically (a kill leaves the old file or the new one), the manifest last: it names the
    # policy file's SHA-256, so a kill between them leaves a pair that the loader refuses, never a torn file
    write_atomic(policies / f"{algo}.npz", (best / "policy.npz").read_bytes())
    manifest["policy_file"]["file"] = f"{algo}.npz"
    if (best / "model.zip").exists():
        write_atomic(policies / f"{algo}.zip", (best / "model.zip").read_bytes())
        manifest["policy_file"]["exported_from"] = f"{algo}.zip"
    write_atomic(policies / f"{algo}.json", json.dumps(manifest, indent=2, default=str).encode())
    if with_seeds:
        seeds_dir = policies / "seeds"
        seeds_dir.mkdir(parents=True, exist_ok=True)
        for i, e in enumerate(evals):
            name = f"{algo}-s{e['seed']}"
            man = json.loads((src[i] / "policy.json").read_text())
            man.update({"name": name, "command": e["command"], "paper_metrics": e["metrics"],
                        "checkpoint_rule": rule, "shipped_as_best": i == best_i})
            if "validation" in e:
                man["validation"] = e["validation"]
            write_atomic(seeds_dir / f"{name}.npz", (src[i] / "policy.npz").read_bytes())
            man["policy_file"]["file"] = f"{name}.npz"
            write_atomic(seeds_dir / f"{name}.json", json.dumps(man, indent=2, default=str).encode())
    return manifest
