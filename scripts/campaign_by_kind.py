"""Per fault kind, the medians of a campaign's cases for each controller (markdown), from ``campaign.csv``: where
a controller differs from another, which the campaign's pooled summary hides.

    .venv/bin/python scripts/campaign_by_kind.py [CSV] [--controllers pid-fdir,td3hd-flight]
"""

from __future__ import annotations

import argparse
import csv
import math
import statistics
from collections import defaultdict
from pathlib import Path

METRICS = ("max_post_deg", "rms_post_deg", "settle_post_s", "effort_nms", "torque_tv_nm_per_s")


def _median(values: list[str]) -> str:
    xs = [float(v) for v in values if v not in ("", "nan") and math.isfinite(float(v))]
    return f"{statistics.median(xs):.3g}" if xs else "-"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("csv", nargs="?", default="docs/results/campaign/campaign.csv")
    ap.add_argument("--controllers", default="pid-fdir,td3hd-flight")
    args = ap.parse_args()
    keep = args.controllers.split(",")
    groups: dict[tuple[str, str], list[dict]] = defaultdict(list)
    for r in csv.DictReader(Path(args.csv).open()):
        if r["controller"] in keep:
            groups[(r["fault_kind"], r["controller"])].append(r)
    print("| fault kind | controller | cases | successes | " + " | ".join(f"median {m}" for m in METRICS) + " |")
    print("|---|---|---|---|" + "---|" * len(METRICS))
    for (kind, ctrl), rs in sorted(groups.items(), key=lambda kv: (kv[0][0], keep.index(kv[0][1]))):
        cells = [_median([r[m] for r in rs]) for m in METRICS]
        wins = sum(r["success"] == "True" for r in rs)
        print(f"| {kind} | {ctrl} | {len(rs)} | {wins} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
