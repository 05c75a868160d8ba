"""The fleet's learned table of docs/policies.md from ``docs/results/fleet/learned.csv`` (one row per vehicle and
algorithm: each seed's post-fault RMS on the vehicle's own case, the seed mean, how many seeds are below the
vehicle's PD, the classical rows, the env steps of each seed's policy (its shipped checkpoint) and the wall time of
each run), printed as markdown. The classical columns are the vehicle's rows of ``--classical`` (the classical
study, ``scripts/fleet_study.py``, made with the flight software as it is) where it has them, else the ones
recorded beside the run.

    .venv/bin/python scripts/fleet_table.py [--results docs/results/fleet/learned.csv]
        [--against docs/results/fleet/no-disturbance-rejection.csv] [--classical docs/results/fleet/own_case.csv]

``--against CSV``: instead, one row per vehicle and seed of an algorithm in both files: the post-fault RMS of the
run in ``--results`` beside the one in CSV (a variant of the same recipe, the same columns), and the vehicle's PD.
"""

from __future__ import annotations

import argparse
import csv
from collections import defaultdict
from pathlib import Path


def table(rows: list[dict], classical: dict[tuple[str, str], float] | None = None) -> str:
    classical = classical or {}
    ref = lambda r, c: classical.get((r["vehicle"], c), float(r[f"{c}_rms_post_deg"]))  # noqa: E731
    runs: dict[tuple[str, str], list[dict]] = defaultdict(list)
    for r in rows:
        runs[(r["vehicle"], r["algo"])].append(r)
    out = ["| vehicle | algorithm | post-fault RMS per seed (deg) | seed mean | below the PD | pd | pd-fdir | pid-fdir "
           "| policy at (k steps) | wall per run (s) |", "|---|---|---|---|---|---|---|---|---|---|"]
    for (vehicle, algo), rs in sorted(runs.items()):
        rs.sort(key=lambda r: int(r["seed"]))
        rms = [float(r["rms_post_deg"]) for r in rs]
        pd = ref(rs[0], "pd")
        seeds = ", ".join(r["seed"] for r in rs)
        walls = [float(r["wall_time_s"]) for r in rs]
        out.append(f"| {vehicle} | {algo} | {' / '.join(f'{x:.3g}' for x in rms)} (seed{'s' if len(rs) > 1 else ''} "
                   f"{seeds}) | {sum(rms) / len(rms):.3g} | {sum(x < pd for x in rms)} of {len(rs)} | {pd:.3g} | "
                   f"{ref(rs[0], 'pd-fdir'):.3g} | {ref(rs[0], 'pid-fdir'):.3g} | "
                   f"{' / '.join(str(round(int(r['steps']) / 1000)) for r in rs)} | "
                   f"{' / '.join(f'{w:.0f}' for w in walls)} |")
    return "\n".join(out)


def comparison(rows: list[dict], other: list[dict]) -> str:
    key = lambda r: (r["vehicle"], r["algo"], int(r["seed"]))  # noqa: E731
    theirs = {key(r): r for r in other}
    out = ["| vehicle | algorithm | seed | this recipe (deg) | the variant (deg) | pd |", "|---|---|---|---|---|---|"]
    at = lambda x: f"{float(x['rms_post_deg']):.3g} ({round(int(x['steps']) / 1000)}k)"  # noqa: E731
    for r in sorted((r for r in rows if key(r) in theirs), key=key):
        o = theirs[key(r)]
        out.append(f"| {r['vehicle']} | {r['algo']} | {r['seed']} | {at(r)} | {at(o)} | "
                   f"{float(r['pd_rms_post_deg']):.3g} |")
    return "\n".join(out)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--results", type=Path, default=Path("docs/results/fleet/learned.csv"))
    ap.add_argument("--against", type=Path, default=None, help="a variant's results, seed by seed beside these")
    ap.add_argument("--classical", type=Path, default=Path("docs/results/fleet/own_case.csv"),
                    help="the classical study's own-case rows (vehicle, controller, rms_post_deg)")
    args = ap.parse_args()
    with args.results.open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    classical = {}
    if args.classical.is_file():
        with args.classical.open(newline="") as fh:
            classical = {(r["vehicle"].removesuffix(".yaml"), r["controller"]): float(r["rms_post_deg"])
                         for r in csv.DictReader(fh)}
    if args.against is None:
        print(table(rows, classical))
    else:
        with args.against.open(newline="") as fh:
            print(comparison(rows, list(csv.DictReader(fh))))


if __name__ == "__main__":
    main()
