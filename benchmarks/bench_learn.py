"""Time to a quality bar, not steps per second: wall time until a training run's policy reaches post-fault RMS
<= ``--bar`` deg (default 0.1) on the paper case and in the mean over 16 validation episodes
(:mod:`attitude_rl.experiments.validation`: unresponsive faults on random wheels at random times, initial errors
up to 30 deg), measured with the project's metrics, for the old path (``configs/td3hd-paper.yaml``: SB3's one env,
rounds of 100 steps + 100 gradient steps) and the new one (``configs/td3hd.yaml``: 64 parallel episodes of
the batched simulator), seeds side by side in one run.

    .venv/bin/python benchmarks/bench_learn.py [--configs configs/td3hd-paper.yaml,configs/td3hd.yaml]
        [--seeds 0,1,2] [--max-minutes 8] [--validate-every-s 60] [--workers 2] [--steps N] [--out docs/results/learn]
        [--scenario scenarios/fleet/VEHICLE.yaml]     # train and validate on another vehicle (its own case; --bar pd:
                                                      # that vehicle's PD)
    .venv/bin/python benchmarks/bench_learn.py --from-runs RUN [RUN ...] [--workers 2] [--out DIR]

``--from-runs RUN ...``: no training; each finished training run's checkpoints (every ``checkpoint_every`` steps, with
their training wall time) validated on its own vehicle's case and 16 episodes drawn around it, against that
vehicle's PD (the bar of ``--bar pd``): the time to the bar of runs already trained, resolved to the checkpoints
(``scripts/fleet_train.py``'s runs: ``--from-runs runs/fleet/*/td3hd-s?``).

Validation runs every ``--validate-every-s`` seconds of training (or, with ``--validate-every-steps``, every that
many env steps: then the validated policies, so the learning curves, are the same on any machine) and is not
counted in the time to the bar (its own wall time is reported). A run that does not reach the bar within
``--max-minutes`` of training is reported as not reached, with its best validation. Each run: one process, one
torch thread.
"""

from __future__ import annotations

import argparse
import json
import time
from concurrent.futures import as_completed
from pathlib import Path

from attitude_rl.experiments.workers import process_pool
from attitude_rl.files import write_atomic
from attitude_rl.machine import cpu_name


def run_one(job) -> dict:
    from stable_baselines3.common.callbacks import BaseCallback

    from attitude_rl.agents.factory import make_env, make_model
    from attitude_rl.config.train import load_train_config
    from attitude_rl.experiments.paper import paper_scenario
    from attitude_rl.experiments.validation import validate, validation_scenarios
    from attitude_rl.experiments.workers import use_one_core

    config, seed, max_minutes, every_s, bar, steps, every_steps, target_actor, scenario = job
    use_one_core()  # torch and numba (the batched plant's threads): one core per run
    from attitude_rl.config import load_scenario
    from attitude_rl.experiments.sweep import with_scenario

    cfg = with_scenario(load_train_config(config), scenario)
    steps = steps or cfg.training.steps
    scs = validation_scenarios(paper_scenario() if scenario is None else load_scenario(scenario))
    model = make_model(cfg, make_env(cfg, seed=seed), seed=seed, steps=steps)
    history: list[dict] = []

    class Clock(BaseCallback):
        def __init__(self):
            super().__init__()
            self.train_s = 0.0
            self.val_s = 0.0
            self.reached = None
            self.reached_target = None  # with target_actor: when TD3's Polyak-averaged actor reached the bar
            self._t = time.perf_counter()
            self._next = every_s
            self._next_steps = every_steps or 0

        def _on_step(self) -> bool:
            now = time.perf_counter()
            self.train_s += now - self._t
            self._t = now
            if every_steps:  # a grid of env steps: the same policies validated on any machine (a reproducible curve)
                if self.num_timesteps < self._next_steps:
                    return self.train_s < max_minutes * 60.0
                self._next_steps += every_steps
            else:  # a grid of training seconds: the time to the bar resolved to every_s
                if self.train_s < self._next:
                    return True
                self._next += every_s
            v = validate(model, cfg, scs)
            point = {"train_s": self.train_s, "steps": int(self.num_timesteps),
                     "paper_rms_post_deg": v.paper_rms_post_deg,
                     "episodes_rms_post_mean_deg": v.episodes_rms_post_mean_deg}
            if target_actor:  # the same validation of the target actor, flown in the online actor's place
                online = model.policy.actor
                model.policy.actor = model.policy.actor_target
                try:
                    vt = validate(model, cfg, scs)
                finally:
                    model.policy.actor = online
                point.update(target_paper_rms_post_deg=vt.paper_rms_post_deg,
                             target_episodes_rms_post_mean_deg=vt.episodes_rms_post_mean_deg)
                if vt.reaches(bar) and self.reached_target is None:
                    self.reached_target = self.train_s
            self._t = time.perf_counter()
            self.val_s += self._t - now
            history.append(point)
            if v.reaches(bar) and self.reached is None:
                self.reached = self.train_s
            if self.reached is not None and (not target_actor or self.reached_target is not None):
                return False
            return self.train_s < max_minutes * 60.0

    clock = Clock()
    model.learn(steps, callback=clock)
    best = min(history, key=lambda h: max(h["paper_rms_post_deg"], h["episodes_rms_post_mean_deg"]), default={})
    return {"config": str(config), "seed": seed, "n_envs": cfg.n_envs, "steps": int(model.num_timesteps),
            "train_s": clock.train_s, "validation_s": clock.val_s,
            "env_steps_per_s": model.num_timesteps / max(clock.train_s, 1e-9),
            "reached_bar_s": clock.reached, "reached_bar_target_s": clock.reached_target, "best": best,
            "history": history}


def from_run(run: Path) -> dict:
    """The first checkpoint of training run ``run`` whose policy is below its vehicle's PD on the vehicle's own case
    and in the mean over its validation episodes (``reached_bar_s``: that checkpoint's training wall time)."""
    import re

    from attitude_rl.agents.trusted import load_trusted_zip
    from attitude_rl.config import load_scenario
    from attitude_rl.config.train import TrainConfig
    from attitude_rl.experiments.validation import pd_bar_deg, validate, validation_scenarios
    from attitude_rl.experiments.workers import use_one_core

    use_one_core()
    manifest = json.loads((run / "manifest.json").read_text())
    cfg = TrainConfig.model_validate(manifest["config"])
    bar = pd_bar_deg(cfg.scenario)
    scs = validation_scenarios(load_scenario(cfg.scenario))
    points = []
    steps_of = lambda p: int(re.findall(r"\d+", p.name)[0])  # noqa: E731  (ckpt_STEPS_steps.zip)
    for ckpt in sorted(run.glob("checkpoints/ckpt_*_steps.zip"), key=steps_of):
        steps = steps_of(ckpt)
        wall = json.loads(ckpt.with_suffix(".json").read_text())["wall_time_s"]
        v = validate(load_trusted_zip(ckpt, cfg.algo), cfg, scs, manifest.get("ablations"))
        points.append({"steps": steps, "train_s": wall, "own_rms_post_deg": v.paper_rms_post_deg,
                       "episodes_rms_post_mean_deg": v.episodes_rms_post_mean_deg, "reaches": v.reaches(bar)})
    reached = next((p for p in points if p["reaches"]), None)
    return {"run": str(run), "vehicle": Path(cfg.scenario).stem, "algo": cfg.algo, "seed": manifest.get("seed"),
            "bar_deg": bar, "reached_bar_s": None if reached is None else reached["train_s"],
            "reached_bar_steps": None if reached is None else reached["steps"],
            "wall_time_s": manifest["wall_time_s"], "history": points}


def main_from_runs(runs: list[str], workers: int, out: Path | None) -> None:
    unfinished = [r for r in runs if not (Path(r) / "manifest.json").is_file()]
    if unfinished:
        raise SystemExit(f"not finished training runs (no manifest.json): {', '.join(unfinished)}")
    print(f"CPU: {cpu_name()}; {len(runs)} finished runs, their checkpoints validated against each vehicle's PD "
          "(own case and the mean over 16 validation episodes)")
    with process_pool(workers) as pool:
        results = list(pool.map(from_run, [Path(r) for r in runs]))
    print(f"\n{'vehicle':32s} {'algo':6s} {'seed':>4s} {'PD bar (deg)':>12s} {'to bar (min)':>13s} "
          f"{'at steps':>9s} {'final own / val mean (deg)':>27s}")
    for r in results:
        last = r["history"][-1] if r["history"] else {}
        to_bar = f"{r['reached_bar_s'] / 60:.1f}" if r["reached_bar_s"] is not None else \
            f"> {r['wall_time_s'] / 60:.1f}"
        nan = float("nan")
        final = f"{last.get('own_rms_post_deg', nan):.3g} / {last.get('episodes_rms_post_mean_deg', nan):.3g}"
        print(f"{r['vehicle']:32s} {r['algo']:6s} {str(r['seed']):>4s} {r['bar_deg']:12.3g} {to_bar:>13s} "
              f"{str(r['reached_bar_steps'] or '-'):>9s} {final:>27s}")
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        write_atomic(out / "results.json", json.dumps({"cpu": cpu_name(), "runs": results}, indent=1,
                                                       default=str).encode())
        print(f"written: {out / 'results.json'}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--from-runs", nargs="+", default=None,
                    help="finished training run folders: their checkpoints' time to the vehicle's PD, no training")
    ap.add_argument("--configs", "--config", default="configs/td3hd-paper.yaml,configs/td3hd.yaml")
    ap.add_argument("--seeds", default="0,1,2")
    ap.add_argument("--max-minutes", type=float, default=8.0)
    ap.add_argument("--validate-every-s", type=float, default=60.0)
    ap.add_argument("--validate-every-steps", type=int, default=None,
                    help="validate on a grid of env steps instead (the same policies on any machine: learning "
                         "curves that reproduce; the time to the bar is then resolved to the grid)")
    ap.add_argument("--bar", default="0.1",
                    help="post-fault RMS bar, deg, or 'pd': the paper PD's own on the paper case (0.267: the bar of "
                         "the direct-torque path)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--steps", type=int, default=None,
                    help="training steps per run (default: each config's own; the paper config's 50,000 end a "
                         "one-env run at ~7 min here, so give more to let --max-minutes be the limit)")
    ap.add_argument("--out", default=None, help="folder for results.json")
    ap.add_argument("--scenario", default=None,
                    help="train the configs for this scenario's vehicle (train --scenario) and validate on its own "
                         "case and 16 episodes drawn around it; --bar pd is then that vehicle's PD")
    ap.add_argument("--also-target-actor", action="store_true",
                    help="validate TD3's Polyak-averaged target actor too at every point (a run then stops when "
                         "both have reached the bar; docs/performance.md)")
    args = ap.parse_args()
    if args.from_runs:
        main_from_runs(args.from_runs, args.workers, Path(args.out) if args.out else None)
        return
    if args.bar == "pd":
        from attitude_rl.experiments.validation import pd_bar_deg

        args.bar = pd_bar_deg(args.scenario)
    else:
        args.bar = float(args.bar)
    configs = [c for c in args.configs.split(",") if c]
    seeds = [int(s) for s in args.seeds.split(",") if s]
    jobs = [(c, s, args.max_minutes, args.validate_every_s, args.bar, args.steps, args.validate_every_steps,
             args.also_target_actor, args.scenario) for s in seeds for c in configs]
    print(f"CPU: {cpu_name()}; {len(jobs)} runs, {args.workers} at a time (side by side)"
          f"{', on ' + args.scenario if args.scenario else ''}, "
          f"bar: post-fault RMS <= {args.bar} deg (paper case and validation mean), cap {args.max_minutes} min")
    out = Path(args.out) if args.out else None
    results: list[dict] = []
    with process_pool(args.workers) as pool:  # not forked from this process once it imported torch (the bar)
        futures = [pool.submit(run_one, j) for j in jobs]
        for fut in as_completed(futures):  # each finished run printed and saved at once (a long run can be cut)
            r = fut.result()
            results.append(r)
            print(f"finished: {Path(r['config']).name} seed {r['seed']}: {r['env_steps_per_s']:,.0f} env-steps/s, "
                  f"to the bar {r['reached_bar_s']} s"
                  + (f", target actor {r['reached_bar_target_s']} s" if args.also_target_actor else ""), flush=True)
            if out is not None:
                out.mkdir(parents=True, exist_ok=True)
                write_atomic(out / "results.json", json.dumps(
                    {"cpu": cpu_name(), "args": vars(args), "runs": results}, indent=1, default=str).encode())
    results.sort(key=lambda r: (r["seed"], configs.index(r["config"])))
    print(f"\n{'config':28s} {'seed':>4s} {'env-steps/s':>12s} {'steps':>10s} {'to bar (min)':>13s} "
          f"{'best paper / val mean (deg)':>28s} {'validation (s)':>15s}")
    for r in results:
        to_bar = f"{r['reached_bar_s'] / 60:.1f}" if r["reached_bar_s"] is not None else \
            f"> {r['train_s'] / 60:.1f}"
        b = r["best"]
        nan = float("nan")
        best = f"{b.get('paper_rms_post_deg', nan):.3g} / {b.get('episodes_rms_post_mean_deg', nan):.3g}"
        print(f"{Path(r['config']).name:28s} {r['seed']:4d} {r['env_steps_per_s']:12,.0f} {r['steps']:10,d} "
              f"{to_bar:>13s} {best:>28s} {r['validation_s']:15.0f}")
    for c in configs:
        rs = [r for r in results if r["config"] == c]
        rate = sorted(r["env_steps_per_s"] for r in rs)[len(rs) // 2]
        reached = sum(r["reached_bar_s"] is not None for r in rs)
        print(f"{Path(c).name}: median {rate:,.0f} env-steps/s; reached the bar in {reached}/{len(rs)} runs")
    if out is not None:
        print(f"written: {out / 'results.json'}")


if __name__ == "__main__":
    main()
