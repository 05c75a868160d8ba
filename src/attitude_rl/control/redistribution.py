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


def redistribution_weights(failed: np.ndarray, backup: list[int], gs_B: np.ndarray | None = None) -> np.ndarray:
    """lambda for each wheel given the flight software's failure flags, shape like ``failed`` (..., n). With the
    spin axes ``gs_B``, a flagged wheel that cannot be spared (the others, backups in, would not span three axes:
    three wheels and no backup) is kept with its action, as the classical controllers keep it."""
    failed = np.asarray(failed, bool)
    n = failed.shape[-1]
    flat = failed.reshape(-1, n)
    key = tuple(backup)
    axes = None if gs_B is None else np.asarray(gs_B, float).tobytes()
    lam = np.stack([_weights(f.tobytes(), key, axes) for f in flat]) if len(flat) else np.zeros(flat.shape)
    return lam.reshape(failed.shape)


@lru_cache(maxsize=4096)
def _weights(failed_bytes: bytes, backup: tuple[int, ...], axes: bytes | None = None) -> np.ndarray:
    from attitude_rl.control.allocation import spans_three_axes
    from attitude_rl.control.classical import active_wheels

    f = np.frombuffer(failed_bytes, bool)
    lam = np.zeros(len(f))
    active = active_wheels(f, list(backup))
    if axes is not None and f.any():
        gs = np.frombuffer(axes, float).reshape(len(f), 3)
        if not spans_three_axes(gs[active]):  # retiring the flagged wheels would lose an axis: keep them
            active = active_wheels(np.zeros(len(f), bool), list(backup))
    if active.any():
        lam[active] = (len(f) - len(set(backup))) / active.sum()
    lam.setflags(write=False)
    return lam


def apply_redistribution(action: np.ndarray, lam: np.ndarray) -> np.ndarray:
    return np.clip(lam * np.asarray(action, np.float32), -1.0, 1.0).astype(np.float32)
