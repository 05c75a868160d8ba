"""A day in orbit: ``scenarios/mtb/paper-24h.yaml`` (the paper's case for 86,400 s with three torque bars, RW0
unresponsive at 3000 s) and the same day without bars and without the fault, flown by each controller.

    .venv/bin/python scripts/mission_day.py [--controllers pid-fdir,td3hd-flight,pd-fdir] [--out docs/results/mtb]
        [--name day.csv]

Writes ``OUT/NAME`` (``day.csv``): per (scenario, controller) the post-fault RMS and peak error, the peak wheel
speed, the wheels the FDIR declared failed (and when), the peak bar dipole and the wall time, with the CPU it ran
on.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from attitude_rl.config import load_scenario
from attitude_rl.experiments.simulate import run_closed_loop
from attitude_rl.files import write_csv_atomic
from attitude_rl.machine import cpu_name
from attitude_rl.resources import SCENARIO_DIR
from attitude_rl.units import RPM


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--controllers", default="pid-fdir,td3hd-flight,pd-fdir")
    ap.add_argument("--out", type=Path, default=Path("docs/results/mtb"))
    ap.add_argument("--name", default="day.csv", help="the CSV's file name in --out")
    args = ap.parse_args()
    barred = load_scenario(SCENARIO_DIR / "mtb" / "paper-24h.yaml")
    plain = barred.model_copy(update={"name": "paper-24h-no-bars-no-fault", "magnetorquers": None, "faults": []})
    rows = []
    for sc in (barred, plain):
        for ctrl in args.controllers.split(","):
            t0 = time.perf_counter()
            tr = run_closed_loop(sc, ctrl)
            wall = time.perf_counter() - t0
            t_f = min((f.start_s for f in sc.faults), default=0.0)
            post = tr.t_s >= t_f
            e = tr.err_deg
            row = {"scenario": sc.name, "controller": ctrl, "rms_post_deg": float(np.sqrt(np.mean(e[post] ** 2))),
                   "max_post_deg": float(e[post].max()),
                   "peak_wheel_speed_rpm": float(np.abs(tr.Omega).max() / RPM),
                   "limit_rpm": float(sc.wheels.per_wheel("max_speed_rpm").max()),
                   "declared": ";".join(f"RW{ev['wheel']}@{ev['t_s']:g}s" for ev in tr.events),
                   "peak_dipole_Am2": float(np.abs(tr.dipole_Am2).max()) if tr.dipole_Am2 is not None else "",
                   "wall_s": round(wall, 1), "cpu": cpu_name()}
            rows.append(row)
            print(row, flush=True)
    args.out.mkdir(parents=True, exist_ok=True)
    write_csv_atomic(args.out / args.name, rows)


if __name__ == "__main__":
    main()
