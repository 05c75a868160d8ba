"""Direct TD3-HD (or another algorithm) trained for every fleet vehicle from the default direct config with only the
scenario changed (``attitude-rl train --scenario``), two runs at a time with one core each, then each run flown on its
vehicle's own case beside the vehicle's PD.

    .venv/bin/python scripts/fleet_train.py [--algos td3hd] [--seeds 0,1,2] [--out runs/fleet] [--summary-only]
        [--results docs/results/fleet/learned.csv] [--ship] [--checkpoint validation]
        [--config configs/direct-ablation/VARIANT.yaml] [--policies policies/fleet]

``--config``: a variant's config instead of ``configs/direct/ALGO.yaml`` (one algorithm), still with only the
scenario changed; ``--policies``: where ``--ship`` ships (``DIR/VEHICLE/``) and the summary looks for the shipped
files (a variant's, kept out of ``policies/fleet/``).

``--ship``: each vehicle's finished runs of each algorithm shipped to ``policies/fleet/VEHICLE/`` with their seeds
(``attitude-rl ship --algo ALGO RUNS --policies policies/fleet/VEHICLE --with-seeds --checkpoint validation``: each
run's checkpoint with the lowest mean post-fault RMS over 16 validation episodes around the vehicle, the own case
not scored; the shipped seed the lowest post-fault RMS on the vehicle's own case). The summary flies the policy that
``--checkpoint`` chooses (the shipped seed files where they are shipped with it, else the run's final policy).

A run already finished is skipped; one with checkpoints is resumed (``--resume``): the script can be killed and
rerun. The summary (``--results``) has one row per run (rows of runs outside the call are kept): vehicle, algorithm,
seed, wall time, the post-fault RMS of the policy on the vehicle's own case and of the vehicle's ``pd`` and
``pd-fdir`` (deg).
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from attitude_rl.config import load_scenario
from attitude_rl.experiments.evaluate import make_any_controller, summarize_run
from attitude_rl.experiments.ship import shipped_from
from attitude_rl.experiments.simulate import run_closed_loop_batch

FLEET = sorted(Path("scenarios/fleet").glob("*.yaml"))


def command(algo: str, scenario: Path, seed: int, out: Path, config: str | None = None) -> list[str]:
    cmd = [str(Path(sys.executable).with_name("attitude-rl")), "train", "--algo", algo, "--config",
           config or f"configs/direct/{algo}.yaml", "--scenario", str(scenario), "--seed", str(seed), "--out", str(out)]
    if (out / "checkpoints").is_dir() and not (out / "manifest.json").exists():
        cmd.append("--resume")
    return cmd


def train(job, config: str | None = None) -> tuple[str, int]:
    algo, scenario, seed, out = job
    if (out / "manifest.json").exists():
        return str(out), 0
    out.parent.mkdir(parents=True, exist_ok=True)
    env = {**os.environ, "OMP_NUM_THREADS": "1", "NUMBA_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
    with (out.parent / f"{out.name}.log").open("a") as log:
        rc = subprocess.run(command(algo, scenario, seed, out, config), env=env, stdout=log,
                            stderr=subprocess.STDOUT).returncode
    return str(out), rc


def rms_post(kind: str, sc) -> float:
    tr = run_closed_loop_batch([sc], make_any_controller(kind, [sc]))[0]
    return float(summarize_run(tr, sc).rms_post_deg)


def flown_policy(scenario: Path, out: Path, checkpoint: str,
                 policies: Path = Path("policies/fleet")) -> tuple[Path, int]:
    """The policy file of a run that the summary flies and the env steps it was trained for: the shipped file of
    that seed (``seeds/ALGO-sSEED``, or ``ALGO`` for an algorithm shipped from one seed) where it was shipped from
    this run's config with a checkpoint rule, else the run's final policy."""
    shipped = shipped_from(out, policies / scenario.stem) if checkpoint != "final" else None
    if shipped is not None and shipped[1].get("checkpoint"):
        return shipped[0], int(shipped[1]["checkpoint"]["steps"])
    return out / "policy.npz", int(json.loads((out / "manifest.json").read_text())["num_timesteps"])


def summary(jobs, results: Path, checkpoint: str = "final", policies: Path = Path("policies/fleet")) -> None:
    rows, refs = [], {}
    for algo, scenario, seed, out in jobs:
        if not (out / "policy.npz").exists():
            continue
        sc = load_scenario(scenario)
        if scenario not in refs:
            refs[scenario] = {k: rms_post(k, sc) for k in ("pd", "pd-fdir", "pid-fdir")}
        man = json.loads((out / "manifest.json").read_text())
        policy, steps = flown_policy(scenario, out, checkpoint, policies)
        rows.append({"vehicle": scenario.stem, "algo": algo, "seed": seed, "steps": steps,
                     "wall_time_s": round(man["wall_time_s"], 1), "rms_post_deg": rms_post(str(policy), sc),
                     **{f"{k}_rms_post_deg": v for k, v in refs[scenario].items()}})
        r = rows[-1]
        print(f"{r['vehicle']:34s} {algo} s{seed}: {r['rms_post_deg']:.4g} deg after the fault (pd "
              f"{r['pd_rms_post_deg']:.4g}, pd-fdir {r['pd-fdir_rms_post_deg']:.4g}); {r['wall_time_s']:.0f} s",
              flush=True)
    if rows:
        # rows of runs outside this call (other vehicles, algorithms, seeds) are kept
        key = lambda r: (r["vehicle"], r["algo"], str(r["seed"]))  # noqa: E731
        ours = {key(r) for r in rows}
        if results.exists():
            with results.open(newline="") as fh:
                rows = [r for r in csv.DictReader(fh) if key(r) not in ours] + rows
        results.parent.mkdir(parents=True, exist_ok=True)
        with results.open("w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--algos", default="td3hd")
    ap.add_argument("--seeds", default="0,1,2")
    ap.add_argument("--out", type=Path, default=Path("runs/fleet"))
    ap.add_argument("--vehicles", default="", help="comma-separated stems of scenarios/fleet/ (default: all)")
    ap.add_argument("--results", type=Path, default=Path("docs/results/fleet/learned.csv"))
    ap.add_argument("--summary-only", action="store_true")
    ap.add_argument("--ship", action="store_true", help="ship each vehicle's runs to policies/fleet/VEHICLE/")
    ap.add_argument("--checkpoint", choices=("final", "validation"), default="validation",
                    help="which policy of each run ships and is summarized (attitude-rl ship --checkpoint)")
    ap.add_argument("--config", default=None, help="a variant's config (default: configs/direct/ALGO.yaml)")
    ap.add_argument("--policies", type=Path, default=Path("policies/fleet"),
                    help="where --ship ships (DIR/VEHICLE/) and the summary finds the shipped files")
    args = ap.parse_args()
    if args.config and "," in args.algos:
        ap.error("--config is one algorithm's config: give one --algos")
    fleet = [f for f in FLEET if not args.vehicles or f.stem in args.vehicles.split(",")]
    # seed by seed over the vehicles: a partial sweep has every vehicle's first seed
    jobs = [(algo, f, int(seed), args.out / f.stem / f"{algo}-s{seed}") for seed in args.seeds.split(",")
            for algo in args.algos.split(",") for f in fleet]
    if not args.summary_only:
        with ThreadPoolExecutor(2) as pool:  # two trainings at a time, one core each
            for out, rc in pool.map(lambda job: train(job, args.config), jobs):
                print(f"{out}: exit {rc}", flush=True)
    if args.ship:
        ship(jobs, args.checkpoint, args.policies)
    summary(jobs, args.results, args.checkpoint, args.policies)


def ship(jobs, checkpoint: str, policies: Path = Path("policies/fleet")) -> None:
    runs: dict[tuple[str, str], list[Path]] = {}
    for algo, scenario, _seed, out in jobs:
        if (out / "policy.npz").exists():
            runs.setdefault((scenario.stem, algo), []).append(out)
    for (vehicle, algo), outs in sorted(runs.items()):
        cmd = [str(Path(sys.executable).with_name("attitude-rl")), "ship", "--algo", algo, *map(str, outs),
               "--policies", str(policies / vehicle), "--checkpoint", checkpoint]
        cmd += ["--with-seeds"] if len(outs) > 1 else []  # one seed: the shipped file is that seed
        rc = subprocess.run(cmd).returncode
        print(f"{vehicle} {algo}: shipped from {len(outs)} runs (exit {rc})", flush=True)


if __name__ == "__main__":
    main()
