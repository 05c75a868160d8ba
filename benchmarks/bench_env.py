"""Environment speed, side by side in one run: ``AttitudeEnv.step``, the vectorised env at n = 1, 64, 1024,
SB3's ``DummyVecEnv`` over 64 ``AttitudeEnv``, and ``AttitudeEnv(backend="basilisk")``. Medians of repeats.

    .venv/bin/python benchmarks/bench_env.py [--repeats 5]
"""

from __future__ import annotations

import argparse

import numpy as np
from _timing import median_rate
from stable_baselines3.common.vec_env import DummyVecEnv

from attitude_rl.envs import AttitudeEnv, make_vec

CFG = {"episode": {"fault_probability": 1.0}}


def bench_single(backend: str, steps: int, repeats: int) -> float:
    env = AttitudeEnv(env=CFG, backend=backend)
    env.reset(seed=0)
    a = np.full(4, 0.01, np.float32)

    def run():
        for _ in range(steps):
            _, _, term, trunc, _ = env.step(a)
            if term or trunc:
                env.reset()

    run()
    return median_rate(run, steps, repeats)


def bench_vec(venv, n: int, steps: int, repeats: int) -> float:
    venv.reset()
    a = np.full((n, 4), 0.01, np.float32)

    def run():
        for _ in range(steps):
            venv.step(a)

    run()
    return median_rate(run, n * steps, repeats)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    r = args.repeats
    rows = [("AttitudeEnv(backend='basilisk').step", bench_single("basilisk", 500, r))]
    rows.append(("AttitudeEnv.step", bench_single("numba", 5000, r)))
    for n, steps in ((1, 5000), (64, 500), (1024, 60)):
        rows.append((f"make_vec({n})", bench_vec(make_vec(n, env=CFG, seed=0), n, steps, r)))
    rows.append(("DummyVecEnv(64 x AttitudeEnv)",
                 bench_vec(DummyVecEnv([lambda: AttitudeEnv(env=CFG)] * 64), 64, 60, r)))
    bsk = rows[0][1]
    print(f"\n{'environment':40s} {'env-steps/s':>14s} {'x Basilisk env':>15s}")
    for name, rate in rows:
        print(f"{name:40s} {rate:14,.0f} {rate / bsk:15.1f}")
    rate = dict(rows)
    print(f"\ntargets: AttitudeEnv.step >= 100x Basilisk backend: {rate['AttitudeEnv.step'] / bsk:.1f}x; "
          f"make_vec(64) >= 20x DummyVecEnv(64): {rate['make_vec(64)'] / rate['DummyVecEnv(64 x AttitudeEnv)']:.1f}x")


if __name__ == "__main__":
    main()
