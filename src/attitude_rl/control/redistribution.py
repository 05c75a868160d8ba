"""Torque redistribution (paper section 4.4, eq. 7), usable by any agent.

The body torque is ``T = sum_i lambda_i RW_i``. Nominally every active wheel has ``lambda = 1`` and backups 0.
When the flight software flags a wheel failed, its lambda becomes 0, the next configured backup is switched
in, and the active lambdas are renormalised so that their sum stays the nominal one (the number of wheels
active at start): with four wheels and no backup, the three survivors get 4/3. The applied command is
``clip(lambda_i a_i, -1, 1)``. This is the paper's heuristic taken literally; it restores nominal authority only
in an average sense, the agent still has to learn the new geometry.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np


def redistribution_weights(failed: np.ndarray, backup: list[int]) -> np.ndarray:
    """lambda for each wheel given the flight software's failure flags, shape like ``failed`` (..., n)."""
    failed = np.asarray(failed, bool)
    n = failed.shape[-1]
    flat = failed.reshape(-1, n)
    key = tuple(backup)
    lam = np.stack([_weights(f.tobytes(), key) for f in flat]) if len(flat) else np.zeros(flat.shape)
    return lam.reshape(failed.shape)


@lru_cache(maxsize=4096)
def _weights(failed_bytes: bytes, backup: tuple[int, ...]) -> np.ndarray:
    from attitude_rl.control.controllers import active_wheels

    f = np.frombuffer(failed_bytes, bool)
    lam = np.zeros(len(f))
    active = active_wheels(f, list(backup))
    if active.any():
        lam[active] = (len(f) - len(set(backup))) / active.sum()
    lam.setflags(write=False)
    return lam


def apply_redistribution(action: np.ndarray, lam: np.ndarray) -> np.ndarray:
    return np.clip(lam * np.asarray(action, np.float32), -1.0, 1.0).astype(np.float32)
