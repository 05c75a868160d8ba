"""Torque redistribution (paper section 4.4, eq. 7), usable by any agent.

The body torque is ``T = sum_i lambda_i RW_i``. Nominally every active wheel has ``lambda = 1`` and backups 0.
When the flight software flags a wheel failed, its lambda becomes 0, the next configured backup is switched
in, and the active lambdas are renormalised so that their sum stays the nominal one (the number of wheels
active at start): with four wheels and no backup, the three survivors get 4/3. The applied command is
``clip(lambda_i a_i, -1, 1)``. This is the paper's heuristic taken literally; it restores nominal authority only
in an average sense, the agent still has to learn the new geometry.
"""

from __future__ import annotations

import numpy as np


def redistribution_weights(failed: np.ndarray, backup: list[int]) -> np.ndarray:
    """lambda for each wheel given the flight software's failure flags, shape like ``failed`` (..., n)."""
    failed = np.asarray(failed, bool)
    n = failed.shape[-1]
    nominal = np.ones(n, bool)
    nominal[list(backup)] = False
    n_nominal = nominal.sum()
    flat = failed.reshape(-1, n)
    lam = np.zeros(flat.shape)
    for k, f in enumerate(flat):
        active = nominal & ~f
        spares = [b for b in backup if not f[b]]
        for _ in range(int((nominal & f).sum())):
            if spares:
                active[spares.pop(0)] = True
        if active.any():
            lam[k, active] = n_nominal / active.sum()
    return lam.reshape(failed.shape)


def apply_redistribution(action: np.ndarray, lam: np.ndarray) -> np.ndarray:
    return np.clip(lam * np.asarray(action, np.float32), -1.0, 1.0).astype(np.float32)
