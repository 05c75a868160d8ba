"""Tune ``pid-fdir`` (``controller.pid``) on the campaign's tuning cases, never on its held-out ones.

    .venv/bin/python scripts/tune_pid.py [--seeds 100,101,102] [--runs 27] [--out docs/results/tuning]

Procedure (docs/controllers.md, "Tuning"): the campaign's nine scenario files and its case generator
(:func:`attitude_rl.experiments.campaign.draw_case`: random wheel, fault kind, time and initial attitude), with
tuning seeds 100-102 (the reported campaign uses seeds 0 and 1), 1500 s per case. Every candidate flies every
case; the score is the success rate (below 0.25 deg within 300 s of the fault, held), ties broken by the mean
post-fault RMS. Candidates: attitude/rate gain pairs at a damping ratio near 0.9 for the smallest principal
inertia, each with two integral gains; the gate, limits and estimator settings are fixed at their defaults.
Writes ``tuning.csv`` (one row per candidate and case) and prints the ranking.
"""

from __future__ import annotations

import argparse
import csv
import math
import time
from pathlib import Path

import numpy as np

from attitude_rl.experiments.campaign import CampaignSpec, case_scenario, draw_case, succeeded
from attitude_rl.experiments.evaluate import summarize_run
from attitude_rl.experiments.simulate import run_closed_loop_batch

SCENARIOS = ("fault-mid-slew-30", "fault-mid-slew-90", "rw1-fault", "rw2-fault", "rw3-fault", "rw0-degraded-50",
             "rw0-stuck-torque", "disturbances-x3", "sensor-noise")
GAINS = ((0.01, 0.045), (0.02, 0.07), (0.04, 0.1), (0.04, 0.15), (0.08, 0.2), (0.08, 0.3), (0.16, 0.4))
KI = (0.1, 0.3)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", default="100,101,102")
    ap.add_argument("--runs", type=int, default=27)
    ap.add_argument("--out", type=Path, default=Path("docs/results/tuning"))
    args = ap.parse_args()
    seeds = tuple(int(s) for s in args.seeds.split(","))
    spec = CampaignSpec(controllers=("pid-fdir",), scenarios=tuple(f"scenarios/{s}.yaml" for s in SCENARIOS),
                        seeds=seeds, runs=args.runs, duration_s=1500.0)
    cases = [draw_case(spec, k) for k in range(args.runs)]
    args.out.mkdir(parents=True, exist_ok=True)
    rows, ranking = [], []
    by_file: dict[str, list] = {}
    for c in cases:
        by_file.setdefault(c.scenario_file, []).append(c)
    for ref in ("pd-fdir", "pid-oracle"):  # references on the same cases (pid-oracle with the default gains)
        ok = []
        for group in by_file.values():
            scs = [case_scenario(c) for c in group]
            for sc, tr in zip(scs, run_closed_loop_batch(scs, ref), strict=True):
                s = summarize_run(tr, sc)
                ok.append(succeeded(s, spec.success_window_s))
        print(f"reference {ref}: success {np.mean(ok):.3f}", flush=True)
    for K, P in GAINS:
        for Ki in KI:
            t0 = time.perf_counter()
            ok, rms = [], []
            for group in by_file.values():
                scs = []
                for c in group:
                    sc = case_scenario(c)
                    ctl = sc.controller.model_copy(update={
                        "pid": sc.controller.pid.model_copy(update={"K_nm": K, "P_nms": P, "Ki": Ki})})
                    scs.append(sc.model_copy(update={"controller": ctl}))
                trs = run_closed_loop_batch(scs, "pid-fdir")
                for c, sc, tr in zip(group, scs, trs, strict=True):
                    s = summarize_run(tr, sc)
                    success = succeeded(s, spec.success_window_s)
                    ok.append(success)
                    rms.append(s.rms_post_deg)
                    rows.append({"K_nm": K, "P_nms": P, "Ki": Ki, "case": c.case, "seed": c.seed,
                                 "scenario": sc.name, "fault_kind": c.fault.kind, "success": success,
                                 "rms_post_deg": s.rms_post_deg, "max_post_deg": s.max_post_deg})
            ranking.append((float(np.mean(ok)), float(np.mean(rms)), K, P, Ki))
            print(f"K {K:<5} P {P:<5} Ki {Ki:<4} success {np.mean(ok):.3f}  mean RMS post {np.mean(rms):.4g} deg "
                  f"({time.perf_counter() - t0:.0f} s)", flush=True)
    with (args.out / "tuning.csv").open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    # ties in success broken by the mean post-fault RMS over the cases every candidate solves (paired)
    solved = {r["case"] for r in rows} - {r["case"] for r in rows if not r["success"]}
    for i, (succ, _, K, P, Ki) in enumerate(ranking):
        mine = [r["rms_post_deg"] for r in rows if (r["K_nm"], r["P_nms"], r["Ki"]) == (K, P, Ki)
                and r["case"] in solved]
        ranking[i] = (succ, float(np.mean(mine)) if mine else math.inf, K, P, Ki)
    ranking.sort(key=lambda r: (-r[0], r[1]))
    for r in ranking:
        print("K {2:<5} P {3:<5} Ki {4:<4} success {0:.3f}, mean RMS post over the {n} cases all solve {1:.4g} deg"
              .format(*r, n=len(solved)))
    print("best: K {2} P {3} Ki {4}".format(*ranking[0]))


if __name__ == "__main__":
    main()
