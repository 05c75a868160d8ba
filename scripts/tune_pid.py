"""Tune ``pid-fdir`` (``controller.pid``) on the campaign's tuning cases, never on its held-out ones.

    .venv/bin/python scripts/tune_pid.py [--seeds 100,101,102] [--runs 27] [--out docs/results/tuning]

Procedure (docs/controllers.md, "Tuning"): the campaign's nine scenario files and its case generator
(:func:`attitude_rl.experiments.campaign.draw_case`: random wheel, fault kind, time and initial attitude), with
tuning seeds 100-102 (the reported campaign uses seeds 0 and 1), 1500 s per case. Every candidate flies every
case; the score is the success rate (below 0.25 deg within 300 s of the fault, held), ties broken by the mean
post-fault RMS. Candidates: attitude/rate gain pairs at a damping ratio near 0.9 for the smallest principal
inertia, each with two integral gains; the gate, limits and estimator settings are fixed at their defaults.
Writes ``tuning.csv`` (one row per candidate and case) and prints the ranking.

``--null-space-gains 0,5e-6,...``: the same procedure for the momentum-management gain
(``controller.pid.null_space_gain_nms``) with the attitude gains at their defaults; writes ``null_space.csv``.
"""

from __future__ import annotations

import argparse
import csv
import math
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from attitude_rl.experiments.campaign import TUNING_SEEDS, fly_cases, tuning_spec

GAINS = ((0.01, 0.045), (0.02, 0.07), (0.04, 0.1), (0.04, 0.15), (0.08, 0.2), (0.08, 0.3), (0.16, 0.4))
KI = (0.1, 0.3)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", default=",".join(map(str, TUNING_SEEDS)))
    ap.add_argument("--runs", type=int, default=27)
    ap.add_argument("--out", type=Path, default=Path("docs/results/tuning"))
    ap.add_argument("--null-space-gains", default="", help="comma-separated null_space_gain_nms candidates")
    args = ap.parse_args()
    seeds = tuple(int(s) for s in args.seeds.split(","))
    spec = replace(tuning_spec(args.runs), seeds=seeds)
    args.out.mkdir(parents=True, exist_ok=True)
    rows, flown = [], []  # flown: (candidate, its rows)
    for ref in ("pd-fdir", "pid-oracle"):  # references on the same cases (pid-oracle with the default gains)
        print(f"reference {ref}: success {np.mean([r['success'] for r in fly_cases(spec, ref)]):.3f}", flush=True)
    if args.null_space_gains:
        candidates = [{"null_space_gain_nms": float(g)} for g in args.null_space_gains.split(",")]
    else:
        candidates = [{"K_nm": K, "P_nms": P, "Ki": Ki} for K, P in GAINS for Ki in KI]
    for cand in candidates:
        t0 = time.perf_counter()
        mine = fly_candidate(spec, cand)
        rows += mine
        flown.append((cand, mine))
        print(f"{_name(cand)} success {np.mean([r['success'] for r in mine]):.3f}  mean RMS post "
              f"{np.mean([r['rms_post_deg'] for r in mine]):.4g} deg, effort "
              f"{np.mean([r['effort_nms'] for r in mine]):.4g} N m s, torque TV "
              f"{np.mean([r['torque_tv_nm_per_s'] for r in mine]):.4g} N m/s "
              f"({time.perf_counter() - t0:.0f} s)", flush=True)
    csv_name = "null_space.csv" if args.null_space_gains else "tuning.csv"
    with (args.out / csv_name).open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    # ties in the highest success broken by the mean post-fault RMS over the cases every tied candidate solves
    # (paired; a candidate below the highest success takes no part in the comparison set)
    success = [float(np.mean([r["success"] for r in mine])) for _, mine in flown]
    top = max(success)
    tied_rows = [r for (_, mine), succ in zip(flown, success, strict=True) if succ == top for r in mine]
    solved = {r["case"] for r in tied_rows} - {r["case"] for r in tied_rows if not r["success"]}
    ranking = []
    for (cand, mine), succ in zip(flown, success, strict=True):
        rms = [r["rms_post_deg"] for r in mine if r["case"] in solved]
        ranking.append((succ, float(np.mean(rms)) if rms else math.inf, cand))
    ranking.sort(key=lambda r: (-r[0], r[1]))
    for succ, rms, cand in ranking:
        print(f"{_name(cand)} success {succ:.3f}, mean RMS post over the {len(solved)} cases the candidates of "
              f"success {top:.3f} all solve {rms:.4g} deg")
    print(f"best: {_name(ranking[0][2])}")


ROW_KEYS = ("case", "seed", "scenario", "fault_kind", "success", "rms_post_deg", "max_post_deg", "effort_nms",
            "torque_tv_nm_per_s", "peak_wheel_speed_rpm")


def fly_candidate(spec, cand: dict) -> list[dict]:
    """``pid-fdir`` with ``controller.pid`` updated by ``cand`` over every case of ``spec``: one row per case."""
    return [{**cand, **{k: r[k] for k in ROW_KEYS}} for r in fly_cases(spec, "pid-fdir", {"pid": cand})]


def _name(cand: dict) -> str:
    return " ".join(f"{k} {v:<6g}" for k, v in cand.items())


if __name__ == "__main__":
    main()
