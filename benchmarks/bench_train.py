"""Training throughput (env steps per second, learning included) of each algorithm with its committed config,
in one run, and TD3-HD's overhead over plain TD3 (target: at most 25 %), TD3 and TD3-HD timed in alternation
(the median of the per-repeat ratios: a shared machine's slow spells fall on both). Timing starts after a warm-up
that fills ``learning_starts`` so that every timed step includes its gradient update.

    .venv/bin/python benchmarks/bench_train.py [--steps 3000] [--repeats 3] [--paper]

``--paper``: TD3 and TD3-HD with the paper-faithful single-env configs (``configs/td3-paper.yaml``,
``configs/td3hd-paper.yaml``) instead of the committed batched ones (64 episodes at once).
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

from attitude_rl.agents.factory import make_env, make_model
from attitude_rl.config.train import load_train_config
from attitude_rl.machine import cpu_name

CONFIGS = Path(__file__).resolve().parents[1] / "configs"


def warm_model(algo: str, steps: int, repeats: int, paper: bool = False):
    """The model of ``algo``'s committed config, trained through its warm-up (buffer above ``learning_starts``)."""
    name = f"{algo}-paper" if paper and algo in ("td3", "td3hd") else algo
    cfg = load_train_config(CONFIGS / f"{name}.yaml")
    hp = dict(cfg.hyperparameters)
    warmup = 1000
    if "learning_starts" in hp and cfg.n_envs == 1:
        hp["learning_starts"] = 500
    elif "learning_starts" in hp:  # batched: HER needs finished episodes of every env before it samples
        warmup = int(hp["learning_starts"]) + 16 * cfg.n_envs
    cfg = cfg.model_copy(update={"hyperparameters": hp})
    model = make_model(cfg, make_env(cfg, seed=0), seed=0, steps=steps * (repeats + 1) + warmup)
    model.learn(warmup)  # warm-up: buffer above learning_starts, compilation, allocation
    return model


def timed_rate(model, steps: int) -> float:
    t0 = time.perf_counter()
    model.learn(steps, reset_num_timesteps=False)
    return steps / (time.perf_counter() - t0)


def bench(algo: str, steps: int, repeats: int, paper: bool = False) -> float:
    model = warm_model(algo, steps, repeats, paper)
    return statistics.median(timed_rate(model, steps) for _ in range(repeats))


def bench_pair(steps: int, repeats: int, paper: bool = False) -> tuple[float, float, float]:
    """TD3 and TD3-HD timed in alternation (a block of each per repeat), so that a shared machine's slow spells
    fall on both: their median rates and the median of the per-repeat ratios (TD3-HD's overhead)."""
    models = {a: warm_model(a, steps, repeats, paper) for a in ("td3", "td3hd")}
    rates: dict[str, list[float]] = {"td3": [], "td3hd": []}
    for _ in range(repeats):
        for a, m in models.items():
            rates[a].append(timed_rate(m, steps))
    overhead = statistics.median(t / h - 1.0 for t, h in zip(rates["td3"], rates["td3hd"], strict=True))
    return statistics.median(rates["td3"]), statistics.median(rates["td3hd"]), overhead


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--torch-threads", type=int, default=None, help="torch.set_num_threads (default: torch's)")
    ap.add_argument("--paper", action="store_true", help="TD3 / TD3-HD with the single-env *-paper configs")
    args = ap.parse_args()
    if args.torch_threads:
        import torch

        torch.set_num_threads(args.torch_threads)
    td3, td3hd, overhead = bench_pair(args.steps, args.repeats, args.paper)
    rates = {"td3": td3, "td3hd": td3hd, **{a: bench(a, args.steps, args.repeats) for a in ("ppo", "a2c")}}
    print(f"CPU: {cpu_name()}")
    print(f"\n{'algorithm':10s} {'train env-steps/s':>18s}")
    for a, r in rates.items():
        print(f"{a:10s} {r:18,.0f}")
    print(f"\nTD3-HD overhead over TD3 (time per step, median of {args.repeats} alternated pairs): "
          f"{100 * overhead:+.1f} % (target <= +25 %)")


if __name__ == "__main__":
    main()
