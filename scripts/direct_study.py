"""The paper's direct-torque MDP, reproduced: every seed of every algorithm trained with
``configs/direct/`` flown on the paper case with the deterministic path, beside the classical controllers.

    .venv/bin/python scripts/direct_study.py [runs/direct] [--out docs/results/direct] [--label direct]

(``--label residual --out docs/results/retrain`` reports a sweep of the residual configs the same way.)

Writes ``direct.csv`` (one row per run and per classical controller) and prints, per algorithm, every seed's
post-fault RMS, their mean and standard deviation, and whether TD3-HD beats the PD after the fault on every
seed and beats each baseline's seed mean (the paper's claim).

Each run flies the policy that was shipped from it (``--policies``' ``seeds/ALGO-sSEED.npz`` with the same seed and
config, so a checkpoint that ``attitude-rl ship --checkpoint validation`` chose), else its final policy; the
``steps`` column is the flown policy's. An algorithm with no run folder keeps its rows of the existing ``direct.csv``
(``--keep``), so one algorithm can be retrained and reported alone.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
from pathlib import Path

import numpy as np

from attitude_rl.experiments.evaluate import make_any_controller, summarize_run
from attitude_rl.experiments.paper import paper_scenario
from attitude_rl.experiments.ship import evaluate_run, shipped_from
from attitude_rl.experiments.simulate import run_closed_loop

ALGOS = ("td3hd", "td3", "ppo", "a2c")
CLASSICAL = ("pd", "pd-fdir", "pid-fdir")
KEYS = ("rms_pre_deg", "rms_post_deg", "max_post_deg", "effort_nms", "torque_tv_nm_per_s")


def _num(v) -> float:
    return math.inf if v == "inf" else float("nan") if v is None else float(v)


def _flown(run: Path, sc, policies: Path) -> dict:
    """A run's row: the seed file shipped from it where there is one (``shipped_from``), else its final policy."""
    shipped = shipped_from(run, policies)
    if shipped is None:
        e = evaluate_run(run, sc)
        return {"seed": e["seed"], "steps": e["steps"], "wall_time_s": e["wall_time_s"],
                **{k: _num(e["metrics"][k]) for k in KEYS}}
    path, record = shipped
    man = json.loads((run / "manifest.json").read_text())
    s = summarize_run(run_closed_loop(sc, make_any_controller(str(path), [sc])), sc).as_dict()
    steps = record["checkpoint"]["steps"] if record.get("checkpoint") else record["steps"]
    return {"seed": man["seed"], "steps": int(steps), "wall_time_s": man["wall_time_s"],
            **{k: _num(s[k]) for k in KEYS}}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("runs", nargs="?", type=Path, default=Path("runs/direct"))
    ap.add_argument("--out", type=Path, default=Path("docs/results/direct"))
    ap.add_argument("--label", default="direct", help="what the runs are, in the controller column")
    ap.add_argument("--policies", type=Path, default=None,
                    help="where the runs were shipped (default: policies/ + the runs folder's name)")
    ap.add_argument("--keep", action="store_true",
                    help="keep the existing direct.csv rows of algorithms with no run folder")
    args = ap.parse_args()
    policies = args.policies or Path("policies") / args.runs.name
    kept = []
    if args.keep and (args.out / "direct.csv").exists():
        with (args.out / "direct.csv").open(newline="") as f:
            kept = [r for r in csv.DictReader(f) if r["seed"] != ""
                    and not any(args.runs.glob(f"{r['controller'].split(' ')[0]}-s*"))]
    sc = paper_scenario()
    rows = []
    for kind in CLASSICAL:
        s = summarize_run(run_closed_loop(sc, kind), sc).as_dict()
        rows.append({"controller": kind, "seed": "", "steps": "", "wall_time_s": "", **{k: s[k] for k in KEYS}})
    for algo in ALGOS:
        for run in sorted(args.runs.glob(f"{algo}-s*")):
            if not (run / "manifest.json").exists():
                print(f"{run}: not finished, skipped")
                continue
            rows.append({"controller": f"{algo} ({args.label})", **_flown(run, sc, policies)})
        rows += [{**r, **{k: _num(r[k]) for k in KEYS}} for r in kept if r["controller"] == f"{algo} ({args.label})"]
    args.out.mkdir(parents=True, exist_ok=True)
    with (args.out / "direct.csv").open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    pd_post = next(r["rms_post_deg"] for r in rows if r["controller"] == "pd")
    stats = {}
    for algo in ALGOS:
        post = [r["rms_post_deg"] for r in rows if r["controller"] == f"{algo} ({args.label})"]
        if post:
            stats[algo] = post
            print(f"{algo:6s} {args.label}: RMS post per seed {', '.join(f'{p:.4g}' for p in post)} deg; mean "
                  f"{np.mean(post):.4g} +- {np.std(post, ddof=1) if len(post) > 1 else float('nan'):.3g}")
    for kind in CLASSICAL:
        print(f"{kind:8s}: RMS post {next(r['rms_post_deg'] for r in rows if r['controller'] == kind):.4g} deg")
    claim = {}
    if "td3hd" in stats:
        claim["td3hd_beats_pd_every_seed"] = bool(all(p < pd_post for p in stats["td3hd"]))
        for algo in ("td3", "ppo", "a2c"):
            if algo in stats:
                claim[f"td3hd_mean_below_{algo}_mean"] = bool(np.mean(stats["td3hd"]) < np.mean(stats[algo]))
    print(json.dumps(claim, indent=1))
    (args.out / "claim.json").write_text(json.dumps(claim, indent=1))


if __name__ == "__main__":
    main()
