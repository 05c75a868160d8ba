"""The paper's direct-torque MDP, reproduced: every seed of every algorithm trained with
``configs/direct/`` flown on the paper case with the deterministic path, beside the classical controllers.

    .venv/bin/python scripts/direct_study.py [runs/direct] [--out docs/results/direct] [--label direct]

(``--label residual --out docs/results/retrain`` reports a sweep of the residual configs the same way.)

Writes ``direct.csv`` (one row per run and per classical controller) and prints, per algorithm, every seed's
post-fault RMS, their mean and standard deviation, and whether TD3-HD beats the PD after the fault on every
seed and beats each baseline's seed mean (the paper's claim).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
from pathlib import Path

import numpy as np

from attitude_rl.experiments.evaluate import summarize_run
from attitude_rl.experiments.paper import paper_scenario
from attitude_rl.experiments.ship import evaluate_run
from attitude_rl.experiments.simulate import run_closed_loop

ALGOS = ("td3hd", "td3", "ppo", "a2c")
CLASSICAL = ("pd", "pd-fdir", "pid-fdir")
KEYS = ("rms_pre_deg", "rms_post_deg", "max_post_deg", "effort_nms", "torque_tv_nm_per_s")


def _num(v) -> float:
    return math.inf if v == "inf" else float("nan") if v is None else float(v)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("runs", nargs="?", type=Path, default=Path("runs/direct"))
    ap.add_argument("--out", type=Path, default=Path("docs/results/direct"))
    ap.add_argument("--label", default="direct", help="what the runs are, in the controller column")
    args = ap.parse_args()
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
            e = evaluate_run(run, sc)
            rows.append({"controller": f"{algo} ({args.label})", "seed": e["seed"], "steps": e["steps"],
                         "wall_time_s": e["wall_time_s"], **{k: _num(e["metrics"][k]) for k in KEYS}})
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
