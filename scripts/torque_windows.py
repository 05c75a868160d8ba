"""Torque total variation (N m/s) and peak pointing error (deg) per time window of ``evaluate --csv`` telemetry: a
limit cycle that the whole-run metrics average away shows up here.

    .venv/bin/attitude-rl evaluate --controller td3hd-flight --scenario rw0-stuck-torque.yaml --csv out/st.csv
    .venv/bin/python scripts/torque_windows.py out/st.csv [more.csv ...] [--windows 3000,3070,3200,3500,5000,8000]
"""

from __future__ import annotations

import argparse

import numpy as np


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("csv", nargs="+")
    ap.add_argument("--windows", default="3000,3070,3200,3500,5000,8000", help="window edges, s")
    args = ap.parse_args()
    edges = [float(x) for x in args.windows.split(",")]
    windows = list(zip(edges[:-1], edges[1:], strict=True))
    print("| file | " + " | ".join(f"{a:g}-{b:g} s: TV / max err" for a, b in windows) + " |")
    print("|---|" + "---|" * (len(edges) - 1))
    for path in args.csv:
        d = np.genfromtxt(path, delimiter=",", names=True)
        cols = [c for c in d.dtype.names if c.startswith("u_cmd_")]
        u = np.stack([d[c] for c in cols], axis=1)
        tv = np.abs(np.diff(u, axis=0)).sum(axis=1)
        t, err = d["t_s"][1:], d["err_deg"][1:]
        cells = []
        for a, b in windows:
            m = (t >= a) & (t < b)
            cells.append(f"{tv[m].sum() / (b - a):.2g} / {err[m].max():.2g}" if m.any() else "-")
        print(f"| {path} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
