"""Training checkpoints that survive being killed at any instant, and a lock on the run folder.

- **Atomic writes.** A checkpoint is its replay buffer (off-policy) then its model, each written to a temporary
  file, flushed to disk and renamed onto its final name: a kill mid-write leaves a stray ``*.tmp``, never a
  truncated file under a checkpoint's name. The model file is written last, so its presence marks a complete
  checkpoint.
- **Resume falls back.** :func:`load_latest` tries the checkpoints newest first and takes the first whose model
  (and, off-policy, replay buffer) loads, returning the ones it skipped and why (a file truncated by a crash
  from before this scheme, a disk error).
- **Whole transitions.** :class:`CheckpointCallback` saves at the start of a rollout: every counted step's
  transition is in the buffer and every training round that followed it is done (SB3's own callback saves in
  ``on_step``, before the step's transition is stored, so a checkpoint at N steps held N-1 transitions).
- **One process per run folder.** :class:`RunLock` holds an exclusive ``flock`` on ``OUT/.lock`` for the run;
  a second process is refused (:class:`RunLocked`). The kernel drops the lock when the process dies, however.
"""

from __future__ import annotations

import io
import json
import os
import re
from pathlib import Path

from stable_baselines3.common.callbacks import BaseCallback

from attitude_rl.files import write_atomic

__all__ = ["CKPT_PREFIX", "CheckpointCallback", "RunLock", "RunLocked", "checkpoint_paths", "checkpoint_wall_time_s",
           "latest_checkpoint",
           "list_checkpoints", "load_latest", "save_checkpoint", "write_atomic"]

CKPT_PREFIX = "ckpt"
_CKPT = re.compile(rf"^{CKPT_PREFIX}_(\d+)_steps\.zip$")


def checkpoint_paths(ckpt_dir: Path, steps: int) -> tuple[Path, Path]:
    """``(model zip, replay buffer pkl)`` of the checkpoint at ``steps``."""
    return (ckpt_dir / f"{CKPT_PREFIX}_{steps}_steps.zip",
            ckpt_dir / f"{CKPT_PREFIX}_replay_buffer_{steps}_steps.pkl")


def save_checkpoint(model, ckpt_dir: Path, wall_time_s: float | None = None) -> Path:
    """The model and (off-policy) its replay buffer at ``model.num_timesteps``, each written atomically, the
    buffer first; with ``wall_time_s`` (the run's training wall time so far, over all its resumes) a sidecar
    ``ckpt_<n>_steps.json`` that a resumed run adds its own time to."""
    ckpt_dir.mkdir(parents=True, exist_ok=True)
    zip_path, buf_path = checkpoint_paths(ckpt_dir, model.num_timesteps)
    if wall_time_s is not None:
        write_atomic(zip_path.with_suffix(".json"), json.dumps({"wall_time_s": float(wall_time_s)}).encode())
    if getattr(model, "replay_buffer", None) is not None:
        buf = io.BytesIO()
        model.save_replay_buffer(buf)
        write_atomic(buf_path, buf.getvalue())
    out = io.BytesIO()
    model.save(out)
    write_atomic(zip_path, out.getvalue())
    return zip_path


def checkpoint_wall_time_s(zip_path: Path) -> float | None:
    """The training wall time recorded beside checkpoint ``zip_path`` (None: not recorded, or unreadable)."""
    try:
        return float(json.loads(Path(zip_path).with_suffix(".json").read_text())["wall_time_s"])
    except (OSError, ValueError, KeyError, TypeError):
        return None


def list_checkpoints(ckpt_dir: Path) -> list[tuple[Path, int]]:
    """Checkpoints in ``ckpt_dir``, newest (most steps) first."""
    found = [(p, int(m.group(1))) for p in Path(ckpt_dir).glob(f"{CKPT_PREFIX}_*_steps.zip")
             if (m := _CKPT.match(p.name))]
    return sorted(found, key=lambda x: -x[1])


def latest_checkpoint(ckpt_dir: Path) -> tuple[Path, int] | None:
    found = list_checkpoints(ckpt_dir)
    return found[0] if found else None


def load_latest(algo_class, ckpt_dir: Path, off_policy: bool, **load_kwargs):
    """``(model, (path, steps), skipped)`` of the newest checkpoint that loads whole; ``skipped``: ``(path,
    reason)`` of newer ones that did not. Raises ``FileNotFoundError`` when none does."""
    skipped: list[tuple[Path, str]] = []
    for path, steps in list_checkpoints(ckpt_dir):
        buf_path = checkpoint_paths(ckpt_dir, steps)[1]
        try:
            if off_policy and not buf_path.exists():
                raise FileNotFoundError(f"its replay buffer {buf_path.name} is missing")
            model = algo_class.load(path, **load_kwargs)
            if off_policy:
                model.load_replay_buffer(buf_path)
        except Exception as exc:  # a truncated zip or pickle fails in many ways; try the next older one
            skipped.append((path, f"{type(exc).__name__}: {str(exc)[:120]}"))
            continue
        return model, (path, steps), skipped
    reasons = "; ".join(f"{p.name} ({r})" for p, r in skipped)
    raise FileNotFoundError(f"--resume: no checkpoint in {ckpt_dir} that loads" + (f" (skipped {reasons})"
                                                                                    if skipped else ""))


class CheckpointCallback(BaseCallback):
    """Save a checkpoint (:func:`save_checkpoint`) every ``every`` env steps, at the start of the next rollout;
    ``clock()``: the run's training wall time so far, recorded beside each checkpoint."""

    def __init__(self, ckpt_dir: Path, every: int, clock=None):
        super().__init__()
        self.ckpt_dir, self.every = Path(ckpt_dir), max(int(every), 1)
        self.clock = clock
        self._last = None

    def _on_training_start(self) -> None:
        self._last = self.num_timesteps

    def _on_rollout_start(self) -> None:
        if self.num_timesteps // self.every > self._last // self.every:
            save_checkpoint(self.model, self.ckpt_dir, self.clock() if self.clock else None)
            self._last = self.num_timesteps

    def _on_step(self) -> bool:
        return True


class RunLocked(RuntimeError):
    """Another process is using the same output folder (training, a sweep or a campaign)."""


class RunLock:
    """An exclusive, non-blocking ``flock`` on ``out/.lock`` (released on exit or when the process dies);
    ``what`` names the job in the refusal a second process gets."""

    def __init__(self, out: Path, what: str = "a training run"):
        self.path = Path(out) / ".lock"
        self.what = what
        self._fh = None

    def __enter__(self) -> RunLock:
        import fcntl

        self.path.parent.mkdir(parents=True, exist_ok=True)
        fh = open(self.path, "a+")
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            fh.seek(0)
            holder = fh.read().strip() or "another process"
            fh.close()
            raise RunLocked(f"{self.path.parent}: {self.what} is already using this folder ({holder}); wait "
                            "for it to finish or use another --out") from None
        fh.seek(0)
        fh.truncate()
        fh.write(f"pid {os.getpid()}")
        fh.flush()
        self._fh = fh
        return self

    def __exit__(self, *exc) -> None:
        import fcntl

        if self._fh is not None:
            fcntl.flock(self._fh, fcntl.LOCK_UN)
            self._fh.close()
            self._fh = None
