"""Print the README's results tables (markdown) from a paper run's CSVs, so the README quotes exactly what
``make run`` wrote.

    .venv/bin/python scripts/readme_tables.py [docs/results/paper]
"""

from __future__ import annotations

import csv
import math
import sys
from pathlib import Path

from attitude_rl.analysis.report import relative_difference

NAMES = {"pd": "pd (paper's, fault-unaware)", "pd-fdir": "pd-fdir", "pid-fdir": "pid-fdir", "ppo": "PPO",
         "a2c": "A2C", "td3": "TD3", "td3hd": "TD3-HD (residual over the PD)",
         "td3hd-flight": "TD3-HD flight (residual over pid-fdir)",
         "td3hd-direct": "TD3-HD direct (the paper's MDP, plain)", "td3-direct": "TD3 direct (plain)",
         "ppo-direct": "PPO direct (plain)", "a2c-direct": "A2C direct (plain)",
         "td3hd-direct-guided": "TD3-HD direct, guided start (anchored)", "td3-direct-guided": "TD3 direct, guided"}
ENSEMBLE = ("rms_pre_deg", "rms_post_deg", "max_post_deg", "settle_post_s", "effort_nms", "torque_tv_nm_per_s")
SINGLE = ENSEMBLE


def _g(x: float, digits: int) -> str:
    return f"{x:.{digits}g}"


def ensemble_table(path: Path) -> str:
    rows: dict[str, dict[str, dict[str, str]]] = {}
    with path.open() as f:
        for r in csv.DictReader(f):
            rows.setdefault(r["controller"], {})[r["metric"]] = r
    out = ["| controller | RMS pre (deg) | RMS post (deg) | max post (deg) | settle post (s) | effort (N m s) | "
           "torque TV (N m/s) |", "|---|---|---|---|---|---|---|"]
    for c, m in rows.items():
        cells = []
        for k in ENSEMBLE:
            r = m[k]
            if int(r["n_finite"]) == 0:
                cells.append("never")
            else:
                cells.append(f"{_g(float(r['mean']), 3)} [{_g(float(r['ci_low']), 3)}, {_g(float(r['ci_high']), 3)}]")
        out.append(f"| {NAMES.get(c, c)} | " + " | ".join(cells) + " |")
    return "\n".join(out)


def single_table(path: Path) -> str:
    out = ["| controller | RMS pre (deg) | RMS post (deg) | max post (deg) | settle post (s) | effort (N m s) | "
           "torque TV (N m/s) | RMS post over seeds (deg) |", "|---|---|---|---|---|---|---|---|"]
    with path.open() as f:
        for r in csv.DictReader(f):
            cells = []
            for k in SINGLE:
                v = float(r[k])
                cells.append("not settled" if math.isinf(v) else _g(v, 4))
            seeds = "-"
            if r.get("n_seeds"):
                seeds = (f"{_g(float(r['seeds_rms_post_mean_deg']), 3)} +- "
                         f"{_g(float(r['seeds_rms_post_std_deg']), 2)} (n={r['n_seeds']})")
            out.append(f"| {NAMES.get(r['controller'], r['controller'])} | " + " | ".join(cells) + f" | {seeds} |")
    return "\n".join(out)


PAIRED = ("rms_pre_deg", "rms_post_deg", "max_post_deg", "effort_nms", "torque_tv_nm_per_s")


def paired_table(path: Path) -> str:
    rows: dict[str, dict[str, dict[str, str]]] = {}
    with path.open() as f:
        for r in csv.DictReader(f):
            rows.setdefault(r["controller"], {})[r["metric"]] = r
    out = ["| controller | RMS pre | RMS post | max post | effort | torque TV |", "|---|---|---|---|---|---|"]
    for c, m in rows.items():
        cells = []
        for k in PAIRED:
            r = m.get(k)
            if r is None or int(r["n_paired"]) == 0 or r["mean_rel_diff"] in ("", "nan"):
                cells.append("-")
                continue
            rel = relative_difference(*(float(r[x]) for x in ("mean_rel_diff", "rel_ci_low", "rel_ci_high")))
            cells.append(f"{rel}, {r['n_lower']}/{r['n_paired']}")
        out.append(f"| {NAMES.get(c, c)} | " + " | ".join(cells) + " |")
    return "\n".join(out)


def main() -> None:
    d = Path(sys.argv[1] if len(sys.argv) > 1 else "docs/results/paper")
    print(ensemble_table(d / "ensemble.csv"))
    print()
    print(paired_table(d / "ensemble_paired.csv"))
    print()
    print(single_table(d / "metrics.csv"))


if __name__ == "__main__":
    main()
