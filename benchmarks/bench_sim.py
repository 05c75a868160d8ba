"""Truth-model speed against Basilisk, measured side by side in one run.

One env-step = one 1 s control period (10 RK4 steps of 0.1 s) on scenarios/paper.yaml, driven the way an RL
environment drives a simulator: write the wheel command, advance, read the state. Each figure is the median
of several repeats; ratios are of medians from this same run.

    .venv/bin/python benchmarks/bench_sim.py [--repeats 5]
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np
from _timing import median_rate

from attitude_rl.config import load_scenario
from attitude_rl.dynamics import SpacecraftPlant

SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "paper.yaml"


def bench_ours(sc, n: int, steps: int, repeats: int) -> float:
    plant = SpacecraftPlant.from_scenario(sc, n=n)
    u = np.random.default_rng(0).uniform(-1e-4, 1e-4, (n, 4))
    plant.advance(u)  # compile / load the cache outside the timing

    def run():
        for _ in range(steps):
            plant.advance(u)
            plant.state_vector()  # read the whole state, as an env would

    return median_rate(run, n * steps, repeats)


def bench_ours_horizon(sc, steps: int, repeats: int) -> float:
    """One spacecraft, ``steps`` control periods in one compiled call (no Python between steps)."""
    plant = SpacecraftPlant.from_scenario(sc, n=1)
    u = np.full((1, 4), 1e-5)
    plant.advance(u, n_sub=plant.n_sub)
    return median_rate(lambda: plant.advance(u, n_sub=plant.n_sub * steps), steps, repeats)


def bench_basilisk(sc, steps: int, repeats: int) -> float:
    from attitude_rl.backends.basilisk import BasiliskPlant

    u = np.random.default_rng(0).uniform(-1e-4, 1e-4, 4)
    rates = []
    for _ in range(repeats):
        plant = BasiliskPlant(sc)
        t0 = time.perf_counter()
        for _ in range(steps):
            plant.step(u)
        rates.append(steps / (time.perf_counter() - t0))
    return statistics.median(rates)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    sc = load_scenario(SCENARIO)
    rows = []
    try:
        bsk = bench_basilisk(sc, steps=2000, repeats=args.repeats)
        rows.append(("Basilisk (RL-style stepping)", 1, bsk))
    except ImportError as exc:
        bsk = float("nan")
        print(f"Basilisk not available ({exc}); ratios omitted")
    for n, steps in ((1, 20000), (16, 5000), (256, 500), (4096, 40)):
        rows.append((f"attitude_rl, batch of {n}", n, bench_ours(sc, n, steps, args.repeats)))
    rows.append(("attitude_rl, 1, 1000 periods per call", 1, bench_ours_horizon(sc, 1000, args.repeats)))
    print(f"\n{'simulator':34s} {'batch':>6s} {'env-steps/s':>14s} {'x Basilisk':>11s}")
    for name, n, rate in rows:
        print(f"{name:34s} {n:6d} {rate:14,.0f} {rate / bsk:11.1f}")
    single = rows[-5][2]
    big = rows[-2][2]
    print(f"\ntargets: single >= 100x Basilisk: {single / bsk:.1f}x; batch 4096 >= 3,000,000 env-steps/s: {big:,.0f}")


if __name__ == "__main__":
    main()
