"""The pointing trim's time constant, chosen on validation episodes: every checkpoint of the finished direct TD3-HD
runs flown on its vehicle's own case and 16 validation episodes with the trim at K settling times (and without it),
each run's checkpoint chosen by the shipping rule (the lowest validation mean), and per K the geometric mean over
the runs of that validation mean: the K of ``configs/direct/td3hd.yaml`` is the lowest. The own case is reported,
never chosen on.

    .venv/bin/python scripts/trim_sensitivity.py runs/direct/td3hd-s? runs/fleet/*/td3hd-s? \\
        --k 5,10,20,40,80 --out docs/results/fleet/pointing-trim

Flown by the torch actor (``TorchActor``, as ``ship`` validates); each run's flights are kept in ``--cache``
(``runs/trim-sensitivity/``: a killed call resumes; calls over parts of the runs can run side by side, then one over
all of them assembles).
Writes ``runs.csv`` (run, K, chosen checkpoint,
validation mean, own case) and ``summary.csv`` (K, geometric mean of the validation means, seeds below their PD
and their ``pd-fdir``, per-vehicle seed means on the own case).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
from pathlib import Path

import numpy as np

from attitude_rl.agents.export import build_model_from_weights
from attitude_rl.agents.trusted import TorchActor
from attitude_rl.config import load_scenario
from attitude_rl.experiments.checkpoints import list_checkpoints
from attitude_rl.experiments.evaluate import summarize_run
from attitude_rl.experiments.ship import run_scenario_file
from attitude_rl.experiments.simulate import run_closed_loop_batch
from attitude_rl.experiments.validation import validation_scenarios
from attitude_rl.files import write_atomic
from attitude_rl.policy.flight import PolicyController


def flown(run: Path, k: float | None) -> dict[int, list[float]]:
    """Every checkpoint's post-fault RMS on the own case and the 16 episodes, the trim at ``k`` settling times (the
    manifest's, rescaled; None: without it)."""
    man = json.loads((run / "manifest.json").read_text())
    trim = (man.get("flight_as_trained") or {}).get("pointing_trim")
    if k is None or trim is None:
        man = {**man, "flight_as_trained": None}
    else:
        settling = trim["time_constant_s"] / man["config"]["flight"]["pointing_trim"]["settling_times"]
        man = {**man, "flight_as_trained": {"pointing_trim": {**trim, "time_constant_s": k * settling}}}
    scs = validation_scenarios(load_scenario(run_scenario_file(run)), n=16)
    out = {}
    for zip_path, steps in list_checkpoints(run / "checkpoints"):
        model = build_model_from_weights(zip_path, man)
        model.policy.set_training_mode(False)
        try:
            trs = run_closed_loop_batch(scs, PolicyController(TorchActor(model), man, scs))
            out[steps] = [summarize_run(tr, s).rms_post_deg for tr, s in zip(trs, scs, strict=True)]
        except Exception:  # a diverging flight fails its validation
            out[steps] = [math.inf] * len(scs)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--k", default="5,10,20,40,80", help="settling times to try (and none: without the trim)")
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--cache", type=Path, default=Path("runs/trim-sensitivity"),
                    help="where each run's flights are kept")
    args = ap.parse_args()
    from attitude_rl.experiments.validation import pd_bar_deg

    ks: list[float | None] = [None, *(float(x) for x in args.k.split(","))]
    cache = args.cache  # one file per run and K: a killed call resumes, calls over parts of the runs share it
    cache.mkdir(parents=True, exist_ok=True)
    rows = []
    for run in args.runs:
        scenario = run_scenario_file(run)
        vehicle = "paper" if scenario.stem == "paper" else scenario.stem
        bars = {"pd": pd_bar_deg(scenario)}
        from attitude_rl.experiments.simulate import run_closed_loop

        sc = load_scenario(scenario)
        bars["pd-fdir"] = float(summarize_run(run_closed_loop(sc, "pd-fdir"), sc).rms_post_deg)
        for k in ks:
            path = cache / f"{str(run).strip('/').replace('/', '__')}__k{'none' if k is None else f'{k:g}'}.json"
            if path.is_file():
                res = {int(steps): rms for steps, rms in json.loads(path.read_text()).items()}
            else:
                res = flown(run, k)
                write_atomic(path, json.dumps(res).encode())
            best = min(res, key=lambda s: float(np.mean(res[s][1:])))
            rows.append({"run": str(run), "vehicle": vehicle, "k": "none" if k is None else f"{k:g}",
                         "steps": best, "validation_mean_deg": float(np.mean(res[best][1:])),
                         "own_rms_post_deg": res[best][0], "pd_rms_post_deg": bars["pd"],
                         "pd-fdir_rms_post_deg": bars["pd-fdir"]})
            print(rows[-1], flush=True)
    args.out.mkdir(parents=True, exist_ok=True)
    with open(args.out / "runs.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    vehicles = sorted({r["vehicle"] for r in rows})
    with open(args.out / "summary.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["k", "validation_geomean_deg", "below_pd", "below_pd_fdir", "runs",
                    *(f"{v}_own_mean_deg" for v in vehicles)])
        for k in dict.fromkeys(r["k"] for r in rows):
            mine = [r for r in rows if r["k"] == k]
            geo = math.exp(float(np.mean([math.log(r["validation_mean_deg"]) for r in mine])))
            w.writerow([k, f"{geo:.4g}", sum(r["own_rms_post_deg"] < r["pd_rms_post_deg"] for r in mine),
                        sum(r["own_rms_post_deg"] < r["pd-fdir_rms_post_deg"] for r in mine), len(mine),
                        *(f"{np.mean([r['own_rms_post_deg'] for r in mine if r['vehicle'] == v]):.4g}"
                          for v in vehicles)])
    print((args.out / "summary.csv").read_text())


if __name__ == "__main__":
    main()
