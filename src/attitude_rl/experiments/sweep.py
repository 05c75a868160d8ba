"""``attitude-rl sweep``: training runs (algorithms x seeds) as Ray tasks, resumable, then ``ship``.

Each run is ``OUT/ALGO-sSEED`` trained by :func:`attitude_rl.experiments.train.run_training` in a Ray task with
one CPU and one torch thread (``OMP_NUM_THREADS=1``). A rerun of the same sweep skips finished runs (their
manifest says the step count was reached and the exported policy is there), resumes unfinished ones from
their newest loadable checkpoint and starts the others. Ctrl-C cancels the tasks (each saves a checkpoint, as a
Ctrl-C of ``train`` does); a SIGKILL loses at most the steps since each run's last periodic checkpoint. While
running, each task writes ``progress.json`` in its folder (steps, env-steps/s), which the driver shows as a live
table with each finished run's final evaluation. At the end every algorithm's runs are shipped
(:mod:`attitude_rl.experiments.ship`).
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path

from attitude_rl.experiments.checkpoints import latest_checkpoint, write_atomic
from attitude_rl.experiments.workers import start_ray


@dataclass(frozen=True)
class SweepRun:
    algo: str
    seed: int
    config: str
    steps: int
    out: str
    n_envs: int = 1
    scenario: str | None = None  # --scenario: the config's scenario replaced (only ``scenario:`` changed)

    @property
    def name(self) -> str:
        return Path(self.out).name

    @property
    def final_timesteps(self) -> int:
        """Where training stops: ``steps`` rounded down to whole batched steps of ``n_envs`` episodes (each batched
        step adds ``n_envs`` env steps; one beyond ``steps`` is not taken)."""
        return self.steps - self.steps % self.n_envs


def plan(algos: list[str], seeds: list[int], out: Path, steps: int | None = None,
         config: Path | None = None, scenario: str | None = None) -> list[SweepRun]:
    """The runs of a sweep. ``config``: a training config file (a sweep of one algorithm) or a folder holding
    ``ALGO.yaml`` for each algorithm (e.g. ``configs/direct``); default ``configs/ALGO.yaml``."""
    from attitude_rl.config.train import load_train_config
    from attitude_rl.resources import CONFIG_DIR

    folder = Path(config) if config is not None and Path(config).is_dir() else None
    if config is not None and folder is None and len(algos) != 1:
        raise ValueError("--config FILE applies to a sweep of one algorithm; give one --algos value, or a folder "
                         "of ALGO.yaml files")
    runs = []
    for algo in algos:
        cfg_path = (folder / f"{algo}.yaml" if folder is not None else Path(config) if config is not None
                    else CONFIG_DIR / f"{algo}.yaml")
        if not cfg_path.is_file():
            raise ValueError(f"{cfg_path}: no such training config")
        cfg = with_scenario(load_train_config(cfg_path), scenario)
        if cfg.algo != algo:
            raise ValueError(f"{cfg_path}: algo is {cfg.algo!r}, not {algo!r}")
        for seed in seeds:
            runs.append(SweepRun(algo, seed, str(cfg_path), steps or cfg.training.steps,
                                 str(Path(out) / f"{algo}-s{seed}"), cfg.n_envs, scenario))
    return runs


def with_scenario(cfg, scenario: str | None):
    """``cfg`` with its ``scenario`` replaced by ``scenario`` (None: as it is), validated as a config's would be."""
    if scenario is None:
        return cfg
    from attitude_rl.config.loading import load_scenario

    load_scenario(scenario)  # ScenarioError naming the file and key
    return cfg.model_copy(update={"scenario": str(scenario)})


def status(run: SweepRun) -> str:
    """``done`` (finished to its step count and exported), ``resume`` (has checkpoints) or ``new``."""
    out = Path(run.out)
    man = out / "manifest.json"
    if man.exists() and (out / "policy.npz").exists():
        try:
            m = json.loads(man.read_text())
            if isinstance(m, dict) and m.get("num_timesteps") == run.final_timesteps:
                return "done"
        except (ValueError, RecursionError, OSError):  # (JSONDecodeError and UnicodeDecodeError are ValueErrors)
            pass
    return "resume" if latest_checkpoint(out / "checkpoints") is not None else "new"


def _progress_callback(run: SweepRun):
    from stable_baselines3.common.callbacks import BaseCallback

    class Progress(BaseCallback):
        """Writes ``progress.json`` every few seconds (what the driver's table shows)."""

        def __init__(self):
            super().__init__()
            self._t0 = self._last = time.perf_counter()
            self._n0 = None

        def _on_step(self) -> bool:
            now = time.perf_counter()
            if self._n0 is None:
                self._n0 = self.num_timesteps
            if now - self._last >= 2.0:
                self._last = now
                rate = (self.num_timesteps - self._n0) / max(now - self._t0, 1e-9)
                write_atomic(Path(run.out) / "progress.json", json.dumps(
                    {"steps": int(self.num_timesteps), "total": run.steps, "env_steps_per_s": rate,
                     "eval_rms_post_fault_deg": self._latest_eval()}).encode())
            return True

        def _latest_eval(self):
            """The run's latest periodic evaluation (its :class:`PointingEvalCallback`, a sibling in the
            ``CallbackList`` that ``learn`` runs), None before the first."""
            from attitude_rl.agents.callbacks import PointingEvalCallback

            for c in getattr(self.locals.get("callback"), "callbacks", []):
                if isinstance(c, PointingEvalCallback) and c.last:
                    return c.last.get("rms_post_fault_deg")
            return None

    return Progress()


def train_run(run: SweepRun) -> dict:
    """One run, in a Ray task (or in-process): trains or resumes to ``run.steps``; returns its manifest."""
    from attitude_rl.config.train import load_train_config
    from attitude_rl.experiments.train import TrainingInterrupted, run_training
    from attitude_rl.experiments.workers import use_one_core

    use_one_core()  # torch and numba: one thread each (one core per task)
    cfg = with_scenario(load_train_config(run.config), run.scenario)
    try:
        return run_training(cfg, Path(run.out), seed=run.seed, steps=run.steps, resume=status(run) == "resume",
                            config_file=run.config, progress=False, callback=_progress_callback(run))
    except TrainingInterrupted as exc:
        return {"interrupted": str(exc)}


def read_progress(run: SweepRun) -> dict:
    if status(run) == "done":
        man = json.loads((Path(run.out) / "manifest.json").read_text())
        return {"steps": man["num_timesteps"], "total": run.steps, "state": "done",
                "env_steps_per_s": man["num_timesteps"] / max(man["wall_time_s"], 1e-9),
                "eval_rms_post_fault_deg": man.get("eval", {}).get("rms_post_fault_deg")}
    try:
        progress = json.loads((Path(run.out) / "progress.json").read_text())
        if not isinstance(progress, dict):
            raise ValueError("not a progress record")
        return {**progress, "state": "running"}
    except (OSError, ValueError, RecursionError):  # (JSONDecodeError and UnicodeDecodeError are ValueErrors)
        return {"steps": 0, "total": run.steps, "state": "waiting"}


def run_sweep(runs: list[SweepRun], address: str | None = None, on_progress=None, poll_s: float = 2.0) -> list[dict]:
    """Train every run that is not done, as Ray tasks of one CPU; ``on_progress(runs, progress)`` is called
    while they run. Returns each run's final state."""
    import ray

    todo = [r for r in runs if status(r) != "done"]
    if todo:
        started = start_ray(address)
        try:
            task = ray.remote(num_cpus=1)(train_run)
            pending = {task.remote(r): r for r in todo}
            try:
                while pending:
                    ready, _ = ray.wait(list(pending), num_returns=len(pending), timeout=poll_s)
                    for ref in ready:
                        ray.get(ref)
                        pending.pop(ref)
                    if on_progress is not None:
                        on_progress(runs, [read_progress(r) for r in runs])
            except KeyboardInterrupt:
                for ref in pending:
                    ray.cancel(ref)  # each task's run_training saves a checkpoint on the interrupt
                ray.wait(list(pending), num_returns=len(pending), timeout=60)
                raise
        finally:
            if started:
                ray.shutdown()
    return [read_progress(r) for r in runs]


def ship_all(runs: list[SweepRun], policies: Path, scenario=None, selection: str = "paper",
             checkpoint: str = "final") -> dict[str, dict]:
    """Ship each algorithm's finished runs (the best seed on ``scenario``, default the one the runs trained for, or
    on the tuning cases around it: ``selection``; each run's final policy or its best checkpoint on validation
    episodes: ``checkpoint``; :func:`~attitude_rl.experiments.ship.ship`) into ``policies``."""
    from attitude_rl.experiments.ship import ship

    sc = scenario
    out = {}
    for algo in dict.fromkeys(r.algo for r in runs):
        dirs = [Path(r.out) for r in runs if r.algo == algo and status(r) == "done"]
        if dirs:
            out[algo] = ship(algo, dirs, sc, Path(policies), selection, checkpoint=checkpoint)
    return out
