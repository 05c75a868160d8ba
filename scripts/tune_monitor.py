"""Tune the flight-mode residual's runtime monitor (``controller.residual_monitor.max_action_rate``) on the
campaign's tuning cases, never on its held-out ones.

    .venv/bin/python scripts/tune_monitor.py [--policies runs/flight3/td3hd-s0,...] [--runs 54]
        [--limits off,0.2,0.1,0.05,...] [--out docs/results/tuning]

Procedure (docs/controllers.md, "Runtime monitor"): as ``scripts/tune_pid.py``: the nine scenario files, tuning seeds
100-102, 1500 s per case; every candidate trip level flies every case with each of the given flight policies (all
seeds of a training sweep: the level is chosen before a seed is, by ``ship --select validation`` with it); the
score is the success rate over all (policy, case) pairs, ties broken by the mean post-fault RMS over the pairs every
candidate solves. Also printed: mean effort and torque total variation. Writes ``monitor.csv``.
"""

from __future__ import annotations

import argparse
import csv
import math
import time
from pathlib import Path

import numpy as np

from attitude_rl.experiments.campaign import fly_cases, tuning_spec


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--policies", default="td3hd-flight", help="comma-separated policies (names, files, runs)")
    ap.add_argument("--runs", type=int, default=54)
    ap.add_argument("--limits", default="off,0.2,0.1,0.05,0.03,0.02,0.01")
    ap.add_argument("--out", type=Path, default=Path("docs/results/tuning"))
    args = ap.parse_args()
    spec = tuning_spec(args.runs)
    rows, ranking = [], []
    ref = fly_cases(spec, "pid-fdir")
    print(f"reference pid-fdir: success {np.mean([r['success'] for r in ref]):.3f}, effort "
          f"{np.mean([r['effort_nms'] for r in ref]):.4g} N m s, torque TV "
          f"{np.mean([r['torque_tv_nm_per_s'] for r in ref]):.4g} N m/s", flush=True)
    for limit in args.limits.split(","):
        value = None if limit == "off" else float(limit)
        t0 = time.perf_counter()
        mine = []
        for policy in args.policies.split(","):
            for r in fly_cases(spec, policy, {"residual_monitor": {"max_action_rate": value}}):
                mine.append({"max_action_rate": limit, "policy": policy, **r})
        rows += mine
        ok = float(np.mean([r["success"] for r in mine]))
        ranking.append([ok, 0.0, limit])
        print(f"max_action_rate {limit:<5} success {ok:.3f}  mean RMS post "
              f"{np.mean([r['rms_post_deg'] for r in mine]):.4g} deg, effort "
              f"{np.mean([r['effort_nms'] for r in mine]):.4g} N m s, torque TV "
              f"{np.mean([r['torque_tv_nm_per_s'] for r in mine]):.4g} N m/s "
              f"({time.perf_counter() - t0:.0f} s)", flush=True)
    args.out.mkdir(parents=True, exist_ok=True)
    with (args.out / "monitor.csv").open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    pair = lambda r: (r["policy"], r["case"])  # noqa: E731
    solved = {pair(r) for r in rows} - {pair(r) for r in rows if not r["success"]}
    for entry in ranking:
        common = [r["rms_post_deg"] for r in rows if r["max_action_rate"] == entry[2] and pair(r) in solved]
        entry[1] = float(np.mean(common)) if common else math.inf
    ranking.sort(key=lambda e: (-e[0], e[1]))
    for ok, rms, limit in ranking:
        print(f"max_action_rate {limit:<5} success {ok:.3f}, mean RMS post over the {len(solved)} pairs all solve "
              f"{rms:.6g} deg")
    print(f"best: max_action_rate {ranking[0][2]}")


if __name__ == "__main__":
    main()
