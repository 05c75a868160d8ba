"""Tune the torque bars' momentum-management gain (``controller.momentum_management.gain_per_s``) on the campaign's
tuning cases, never on its held-out ones.

    .venv/bin/python scripts/tune_mtb.py [--gains 1e-3,3e-3,1e-2,3e-2] [--seeds 100,101,102] [--runs 27]

Procedure (docs/controllers.md, "Momentum management"): the nine ``scenarios/mtb/`` files and the campaign's case
generator with tuning seeds 100-102, each case flown by ``pid-fdir`` over the scenario's own 8000 s (dumping acts
over orbits, not minutes), one candidate gain at a time. Score: the success rate at 0.01 deg (inside within 300 s
of the fault, held), ties broken by the mean peak wheel speed after the fault (the momentum left in the wheels).
Writes ``tune_mtb.csv`` (one row per candidate and case) and prints the ranking.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from attitude_rl.experiments.campaign import CAMPAIGN_SCENARIOS, TUNING_SEEDS, CampaignSpec, fly_cases
from attitude_rl.files import write_csv_atomic
from attitude_rl.resources import SCENARIO_DIR


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--gains", default="1e-3,3e-3,1e-2,3e-2")
    ap.add_argument("--seeds", default=",".join(map(str, TUNING_SEEDS)))
    ap.add_argument("--runs", type=int, default=27)
    ap.add_argument("--out", type=Path, default=Path("docs/results/tuning"))
    args = ap.parse_args()
    spec = CampaignSpec(controllers=(), seeds=tuple(int(s) for s in args.seeds.split(",")), runs=args.runs,
                        scenarios=tuple(str(SCENARIO_DIR / "mtb" / f"{s}.yaml") for s in CAMPAIGN_SCENARIOS),
                        requirement_deg=0.01)
    rows, ranking = [], []
    for g in (float(x) for x in args.gains.split(",")):
        t0 = time.perf_counter()
        rs = fly_cases(replace(spec), "pid-fdir", {"momentum_management": {"gain_per_s": g}})
        ok = np.mean([r["success"] for r in rs])
        peak = np.mean([r["peak_wheel_speed_rpm"] for r in rs])
        ranking.append((ok, -peak, g))
        rows += [{"gain_per_s": g, **r} for r in rs]
        print(f"gain {g:g} /s: success at 0.01 deg {ok:.3f}, mean peak wheel speed {peak:.0f} rpm "
              f"({time.perf_counter() - t0:.0f} s)", flush=True)
    args.out.mkdir(parents=True, exist_ok=True)
    write_csv_atomic(args.out / "tune_mtb.csv", rows)
    best = max(ranking)
    print(f"best: gain_per_s = {best[2]:g} (success {best[0]:.3f}, mean peak {-best[1]:.0f} rpm)")


if __name__ == "__main__":
    main()
