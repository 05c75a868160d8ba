"""Training callbacks: periodic pointing evaluation on the config's own scenario, and a rich progress bar."""

from __future__ import annotations

import numpy as np
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn
from stable_baselines3.common.callbacks import BaseCallback

from attitude_rl.analysis.metrics import SETTLE_THRESHOLD_DEG


def evaluate_pointing(model, env, fault_time_s: float | None) -> dict:
    """Run one deterministic episode of ``env`` (a 1-env VecEnv in eval mode); pointing-error metrics."""
    obs = env.reset()
    errors = []
    while True:
        action, _ = model.predict(obs, deterministic=True)
        obs, _, dones, infos = env.step(action)
        errors.append(infos[0]["error_deg"])
        if dones[0]:
            break
    e = np.asarray(errors)
    task = getattr(env, "task", None)  # the project's vec envs: a step is one decision of the task
    t = np.arange(1, len(e) + 1, dtype=float) * (task.decision_period_s if task is not None else 1.0)
    post = t >= (fault_time_s if fault_time_s is not None else np.inf)
    out = {"final_err_deg": float(e[-1]), "rms_err_deg": float(np.sqrt(np.mean(e**2))),
           "steps": len(e), "fraction_within_band": float(np.mean(e < SETTLE_THRESHOLD_DEG))}
    if post.any():
        out["rms_post_fault_deg"] = float(np.sqrt(np.mean(e[post] ** 2)))
    if (~post).any():
        out["rms_pre_fault_deg"] = float(np.sqrt(np.mean(e[~post] ** 2)))
    return out


class PointingEvalCallback(BaseCallback):
    """Every ``every`` steps, evaluate on the config's scenario (its fault case, at its own horizon unless
    ``training.eval_duration_s`` sets one) and log ``eval/*`` (TensorBoard)."""

    def __init__(self, eval_env, every: int, fault_time_s: float | None):
        super().__init__()
        self.eval_env, self.every, self.fault_time_s = eval_env, every, fault_time_s
        self.last: dict = {}
        self._next = every

    def _on_step(self) -> bool:
        if self.num_timesteps >= self._next:
            self._next += self.every
            self.evaluate()
        return True

    def evaluate(self) -> dict:
        self.last = evaluate_pointing(self.model, self.eval_env, self.fault_time_s)
        for k, v in self.last.items():
            self.logger.record(f"eval/{k}", v)
        self.logger.dump(self.num_timesteps)
        return self.last


class RichProgressCallback(BaseCallback):
    """A progress bar over the run's total steps showing the latest evaluation error."""

    def __init__(self, total: int, evaluator: PointingEvalCallback | None, progress: Progress | None = None):
        super().__init__()
        self.total, self.evaluator = total, evaluator
        self.progress = progress or Progress(TextColumn("[bold]{task.description}"), BarColumn(),
                                             MofNCompleteColumn(), TimeRemainingColumn(), transient=True)
        self._task = None

    def _on_training_start(self) -> None:
        self.progress.start()
        self._task = self.progress.add_task("training", total=self.total, completed=self.num_timesteps)

    def _on_step(self) -> bool:
        if self.n_calls % 100 == 0:
            last = self.evaluator.last if self.evaluator else {}
            err = last.get("rms_post_fault_deg", last.get("rms_err_deg"))
            desc = "training" if err is None else f"training (eval RMS error {err:.3g} deg)"
            self.progress.update(self._task, completed=self.num_timesteps, description=desc)
        return True

    def _on_training_end(self) -> None:
        self.progress.update(self._task, completed=self.num_timesteps)
        self.progress.stop()


class StopAtSteps(BaseCallback):
    """End training at ``total`` env steps (SB3 otherwise finishes the current rollout or training round,
    overshooting by up to ``train_freq`` or ``n_steps``). SB3 asks the callbacks before storing a step's
    transition: with ``store_last`` (off-policy) the ``total``-th step is still stored and the first step beyond
    is refused (the runner drops it from the count), so the buffer holds every counted step; without it the
    rollout ends at ``total`` (on-policy: a partial rollout is discarded anyway)."""

    def __init__(self, total: int, store_last: bool = False):
        super().__init__()
        self.total = total
        self.store_last = store_last
        self.refused = 0  # env steps counted by SB3 but refused here (not stored): the runner uncounts them

    def _on_step(self) -> bool:
        go = self.num_timesteps <= self.total if self.store_last else self.num_timesteps < self.total
        if not go and self.store_last:
            self.refused = self.training_env.num_envs
        return go
