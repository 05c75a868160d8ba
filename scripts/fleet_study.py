"""The classical controllers on every fleet vehicle: pd, pd-fdir, pid-fdir with the vehicle-derived defaults,
pid-fdir tuned by ``attitude-rl tune``, and pid-oracle.

    .venv/bin/python scripts/fleet_study.py [--out docs/results/fleet] [--runs 40] [--seeds 0,1]

For each scenario of ``scenarios/fleet/`` (and the paper's, for reference): ``attitude-rl tune`` (tuning seeds
100-102, 24 cases; check seeds 200-201, 16 cases; 1500 s cases) writes ``tuned/<file>``; then every controller
flies the vehicle's own fault case (the scenario as written) and a campaign of ``--runs`` cases drawn by the
campaign's generator with the reporting seeds (never tuned on), 1500 s each, judged at 0.25 and 0.01 deg.
Writes ``own_case.csv``, ``campaign.csv`` (one row per case and controller), ``fleet.csv`` (the summary) and
``fleet.md`` (the README's table).
"""

from __future__ import annotations

import argparse
import csv
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from attitude_rl.config import load_scenario
from attitude_rl.experiments.campaign import CampaignSpec, fly_cases
from attitude_rl.experiments.evaluate import make_any_controller, summarize_run
from attitude_rl.experiments.simulate import run_closed_loop_batch
from attitude_rl.resources import SCENARIO_DIR

CONTROLLERS = ("pd", "pd-fdir", "pid-fdir", "pid-fdir tuned", "pid-oracle")
DURATION_S = 1500.0


def vehicles() -> list[Path]:
    return [SCENARIO_DIR / "paper.yaml", *sorted((SCENARIO_DIR / "fleet").glob("*.yaml"))]


def tune(file: Path, out: Path) -> Path:
    dest = out / "tuned" / file.name
    if not dest.exists():
        cmd = [str(Path(sys.executable).with_name("attitude-rl")), "tune", "--scenario", _relative(file), "--out",
               _relative(dest), "--duration-s", f"{DURATION_S:g}"]
        subprocess.run(cmd, check=True)
    return dest


def _relative(path: Path) -> str:
    """``path`` relative to the working directory (the repository root): the files written name no machine's
    path."""
    return os.path.relpath(path)


def own_case(file: Path, tuned: Path) -> dict[str, dict]:
    out = {}
    for name in CONTROLLERS:
        sc = load_scenario(tuned if name.endswith("tuned") else file)
        kind = name.split()[0]
        tr = run_closed_loop_batch([sc], make_any_controller(kind, [sc]))[0]
        s = summarize_run(tr, sc)
        out[name] = {"rms_pre_deg": s.rms_pre_deg, "rms_post_deg": s.rms_post_deg, "max_post_deg": s.max_post_deg}
    return out


def campaign(file: Path, tuned: Path, seeds: tuple[int, ...], runs: int) -> dict[str, list[dict]]:
    out = {}
    for name in CONTROLLERS:
        spec = CampaignSpec(controllers=(), scenarios=(str(tuned if name.endswith("tuned") else file),),
                            seeds=seeds, runs=runs, duration_s=DURATION_S)
        out[name] = fly_cases(spec, name.split()[0])
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", type=Path, default=Path("docs/results/fleet"))
    ap.add_argument("--runs", type=int, default=40)
    ap.add_argument("--seeds", default="0,1")
    args = ap.parse_args()
    seeds = tuple(int(s) for s in args.seeds.split(","))
    (args.out / "tuned").mkdir(parents=True, exist_ok=True)
    own_rows, camp_rows, summary = [], [], []
    for file in vehicles():
        t0 = time.perf_counter()
        tuned = tune(file, args.out)
        sc = load_scenario(file)
        own = own_case(file, tuned)
        camp = campaign(file, tuned, seeds, args.runs)
        for name in CONTROLLERS:
            own_rows.append({"vehicle": file.name, "scenario": sc.name, "controller": name, **own[name]})
            rows = camp[name]
            camp_rows += [{"vehicle": file.name, "controller": name, **{k: r[k] for k in (
                "case", "seed", "fault_wheel", "fault_kind", "fault_param", "initial_angle_deg", "rms_post_deg",
                "max_post_deg", "success_0p25", "success_0p01", "momentum_feasible", "error")}} for r in rows]
            summary.append({"vehicle": file.name, "controller": name, "own_rms_post_deg": own[name]["rms_post_deg"],
                            "campaign_cases": len(rows),
                            "success_0p25": float(np.mean([r["success_0p25"] for r in rows])),
                            "success_0p01": float(np.mean([r["success_0p01"] for r in rows])),
                            "median_rms_post_deg": float(np.median([r["rms_post_deg"] for r in rows])),
                            "momentum_feasible_cases": int(sum(bool(r["momentum_feasible"]) for r in rows))})
            s = summary[-1]
            print(f"{file.name:40s} {name:15s} own {s['own_rms_post_deg']:.3g} deg, campaign success "
                  f"{s['success_0p25']:.3f} / {s['success_0p01']:.3f}, median RMS {s['median_rms_post_deg']:.3g}",
                  flush=True)
        print(f"{file.name}: {time.perf_counter() - t0:.0f} s", flush=True)
    for name, rows in (("own_case.csv", own_rows), ("campaign.csv", camp_rows), ("fleet.csv", summary)):
        with (args.out / name).open("w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
    write_markdown(summary, args.out / "fleet.md", args.runs, seeds)


def write_markdown(summary: list[dict], path: Path, runs: int, seeds: tuple[int, ...]) -> None:
    lines = [f"Post-fault RMS on the vehicle's own case (deg) / campaign success at 0.25 and 0.01 deg ({runs} cases, "
             f"seeds {','.join(map(str, seeds))}, {DURATION_S:g} s each)", "",
             "| vehicle | " + " | ".join(CONTROLLERS) + " |", "|---|" + "---|" * len(CONTROLLERS)]
    for v in dict.fromkeys(r["vehicle"] for r in summary):
        cells = []
        for name in CONTROLLERS:
            r = next(x for x in summary if x["vehicle"] == v and x["controller"] == name)
            cells.append(f"{r['own_rms_post_deg']:.3g} / {r['success_0p25']:.2f} / {r['success_0p01']:.2f}")
        lines.append(f"| {v.removesuffix('.yaml')} | " + " | ".join(cells) + " |")
    path.write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
