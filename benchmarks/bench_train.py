"""Training throughput (env steps per second, learning included) of each algorithm with its committed config,
in one run, and TD3-HD's overhead over plain TD3 (target: at most 25 %). Timing starts after a warm-up that
fills ``learning_starts`` so that every timed step includes its gradient update.

    .venv/bin/python benchmarks/bench_train.py [--steps 3000] [--repeats 3]
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

from attitude_rl.agents.factory import make_env, make_model
from attitude_rl.config.train import load_train_config

CONFIGS = Path(__file__).resolve().parents[1] / "configs"


def bench(algo: str, steps: int, repeats: int) -> float:
    cfg = load_train_config(CONFIGS / f"{algo}.yaml")
    hp = dict(cfg.hyperparameters)
    if "learning_starts" in hp:
        hp["learning_starts"] = 500
    cfg = cfg.model_copy(update={"hyperparameters": hp})
    model = make_model(cfg, make_env(cfg, seed=0), seed=0, steps=steps * (repeats + 1) + 1000)
    model.learn(1000)  # warm-up: buffer above learning_starts, compilation, allocation
    rates = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        model.learn(steps, reset_num_timesteps=False)
        rates.append(steps / (time.perf_counter() - t0))
    return statistics.median(rates)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--torch-threads", type=int, default=None, help="torch.set_num_threads (default: torch's)")
    args = ap.parse_args()
    if args.torch_threads:
        import torch

        torch.set_num_threads(args.torch_threads)
    rates = {a: bench(a, args.steps, args.repeats) for a in ("td3", "td3hd", "ppo", "a2c")}
    print(f"\n{'algorithm':10s} {'train env-steps/s':>18s}")
    for a, r in rates.items():
        print(f"{a:10s} {r:18,.0f}")
    overhead = rates["td3"] / rates["td3hd"] - 1.0
    print(f"\nTD3-HD overhead over TD3 (time per step): {100 * overhead:+.1f} % (target <= +25 %)")


if __name__ == "__main__":
    main()
