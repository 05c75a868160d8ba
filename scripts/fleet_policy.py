"""The fleet-wide TD3-HD policy (configs/fleet-wide/td3hd.yaml): flown unchanged on every fleet vehicle's own case
and on vehicles drawn outside its training distribution, beside each vehicle's classical controllers.

    .venv/bin/python scripts/fleet_policy.py [--policies policies/fleet-wide] [--out docs/results/fleet-wide]
        [--held-out 2] [--seed 2026]

Flies ``td3hd.npz`` (the shipped seed) and every ``seeds/td3hd-sS.npz`` of ``--policies`` on

- **own**: the own case of each vehicle of the config's ``fleet.vehicles`` (the vehicles it trained around; their
  own cases take no part in its training or in the choice of its checkpoint and seed);
- **held-out**: ``--held-out`` vehicles drawn around each of them *outside* the training spread
  (:func:`attitude_rl.config.vehicle_distribution.draw_vehicle` with every factor beyond 1.6 up to 2.2 and the
  wheel axes turned 12 to 20 deg, where training drew within 1.5 and 10 deg), from ``--seed``; their scenario files
  are written to ``OUT/held-out/`` so that anyone can fly them.

Writes ``OUT/own.csv`` and ``OUT/held-out.csv``: one row per vehicle with the post-fault RMS error (deg) of each
policy and of ``pd``, ``pd-fdir`` and ``pid-fdir``, and for the own cases the per-vehicle recipe's seed mean
(docs/results/fleet/learned.csv and docs/results/direct/direct.csv, TD3-HD); ``OUT/tables.md``: both as tables.
``--tables-only``: the tables again from the CSVs, nothing flown.
"""

from __future__ import annotations

import argparse
import csv
import json
from pathlib import Path

import numpy as np
import yaml

from attitude_rl.config import load_scenario
from attitude_rl.config.train import TrainConfig
from attitude_rl.config.vehicle_distribution import draw_vehicle
from attitude_rl.experiments.evaluate import make_any_controller, summarize_run
from attitude_rl.experiments.simulate import run_closed_loop_batch
from attitude_rl.files import write_csv_atomic
from attitude_rl.resources import SCENARIO_DIR, locate

CLASSICAL = ("pd", "pd-fdir", "pid-fdir")


def rms_post(kind: str, scs: list) -> list[float]:
    """``kind``'s post-fault RMS on each scenario (one vehicle per batch: a batch flies one vehicle)."""
    out = []
    for sc in scs:
        tr = run_closed_loop_batch([sc], make_any_controller(kind, [sc]))[0]
        out.append(float(summarize_run(tr, sc).rms_post_deg))
    return out


def recipe_means(path: Path, paper: Path) -> dict[str, float]:
    """The per-vehicle recipe's TD3-HD seed mean on each vehicle's own case (``path``: the fleet's rows; ``paper``:
    the paper vehicle's, docs/results/direct/direct.csv)."""
    out: dict[str, list[float]] = {}
    if path.is_file():
        for r in csv.DictReader(path.open()):
            if r["algo"] == "td3hd":
                out.setdefault(r["vehicle"], []).append(float(r["rms_post_deg"]))
    if paper.is_file():
        out["paper"] = [float(r["rms_post_deg"]) for r in csv.DictReader(paper.open())
                        if r["controller"] == "td3hd (direct)"]
    return {k: float(np.mean(v)) for k, v in out.items() if v}


def markdown(rows: list[dict], title: str) -> str:
    """A table of ``rows``: every post-fault RMS to three significant digits, the seeds below the PD counted."""
    seeds = [k for k in rows[0] if k.startswith("fleet_td3hd-")]
    head = ["vehicle", "wheels", "fleet policy (shipped)", *(k.removeprefix("fleet_td3hd-") for k in seeds),
            "seeds below pd", "pd", "pd-fdir", "pid-fdir"] + (["per-vehicle recipe (mean)"] if "recipe_td3hd_mean"
                                                              in rows[0] else [])
    lines = [f"### {title}", "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        below = sum(float(r[k]) < float(r["pd"]) for k in seeds)
        cells = [r["vehicle"], str(r["wheels"]), f"{float(r['fleet_td3hd']):.3g}",
                 *(f"{float(r[k]):.3g}" for k in seeds), f"{below} of {len(seeds)}",
                 *(f"{float(r[k]):.3g}" for k in CLASSICAL)]
        if "recipe_td3hd_mean" in r:
            cells.append(f"{float(r['recipe_td3hd_mean']):.3g}" if r["recipe_td3hd_mean"] != "" else "")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def fly_table(vehicles: list[tuple[str, object]], policies: dict[str, Path]) -> list[dict]:
    scs = [sc for _, sc in vehicles]
    cols = {name: rms_post(str(p), scs) for name, p in policies.items()}
    cols.update({k: rms_post(k, scs) for k in CLASSICAL})
    return [{"vehicle": name, "wheels": sc.wheels.n_wheels, **{k: v[i] for k, v in cols.items()}}
            for i, (name, sc) in enumerate(vehicles)]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--policies", type=Path, default=Path("policies/fleet-wide"))
    ap.add_argument("--out", type=Path, default=Path("docs/results/fleet-wide"))
    ap.add_argument("--held-out", type=int, default=2, help="vehicles drawn outside the training spread, per vehicle")
    ap.add_argument("--seed", type=int, default=2026)
    ap.add_argument("--recipe", type=Path, default=Path("docs/results/fleet/learned.csv"))
    ap.add_argument("--tables-only", action="store_true")
    args = ap.parse_args()
    if args.tables_only:
        own_rows = list(csv.DictReader((args.out / "own.csv").open()))
        held_rows = list(csv.DictReader((args.out / "held-out.csv").open()))
        (args.out / "tables.md").write_text(
            "# Post-fault RMS error (deg), written by scripts/fleet_policy.py\n\n"
            + markdown(own_rows, "Own cases of the fleet's vehicles") + "\n"
            + markdown(held_rows, "Vehicles drawn outside the training spread (held-out/)"))
        return
    shipped = args.policies / "td3hd.npz"
    manifest = json.loads(shipped.with_suffix(".json").read_text())
    cfg = TrainConfig.model_validate(manifest["config"])
    policies = {"fleet_td3hd": shipped}
    policies.update({f"fleet_{p.stem}": p for p in sorted((args.policies / "seeds").glob("td3hd-s*.npz"))})

    own = [(Path(v).stem, load_scenario(locate(v, SCENARIO_DIR))) for v in cfg.fleet.vehicles]
    rows = fly_table(own, policies)
    recipe = recipe_means(args.recipe, Path("docs/results/direct/direct.csv"))
    for r in rows:
        r["recipe_td3hd_mean"] = recipe.get(r["vehicle"], "")
    write_csv_atomic(args.out / "own.csv", rows)
    for r in rows:
        print(f"own {r['vehicle']:34s} fleet {r['fleet_td3hd']:.4g} pd {r['pd']:.4g} pd-fdir {r['pd-fdir']:.4g}",
              flush=True)

    rng = np.random.default_rng(args.seed)
    held, folder = [], args.out / "held-out"
    folder.mkdir(parents=True, exist_ok=True)
    for name, sc in own:
        for k in range(args.held_out):
            v = draw_vehicle(sc, rng, (1.6, 2.2), (12.0, 20.0), name=f"{name}-held-out-{k}")
            f = folder / f"{v.name}.yaml"
            data = v.model_dump(mode="json")
            data.pop("env", None)  # the scenario as a user writes it: the policy brings its own task settings
            f.write_text(f"# drawn outside the fleet-wide policy's training spread (scripts/fleet_policy.py --seed "
                         f"{args.seed}) around {name}\n" + yaml.safe_dump(data, sort_keys=False))
            held.append((v.name, load_scenario(f)))
    held_rows = fly_table(held, policies)
    write_csv_atomic(args.out / "held-out.csv", held_rows)
    (args.out / "tables.md").write_text(
        "# Post-fault RMS error (deg), written by scripts/fleet_policy.py\n\n"
        + markdown(rows, "Own cases of the fleet's vehicles") + "\n"
        + markdown(held_rows, "Vehicles drawn outside the training spread (held-out/)"))
    rows = held_rows
    for r in rows:
        print(f"held-out {r['vehicle']:44s} fleet {r['fleet_td3hd']:.4g} pd {r['pd']:.4g} "
              f"pd-fdir {r['pd-fdir']:.4g}", flush=True)


if __name__ == "__main__":
    main()
