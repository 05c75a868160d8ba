"""Torque redistribution (paper section 4.4, eq. 7), usable by any agent.

The body torque is ``T = sum_i lambda_i RW_i``. Nominally every active wheel has ``lambda = 1`` and backups 0.
When the flight software flags a wheel failed, its lambda becomes 0, the next configured backup is switched
in, and the active lambdas are renormalised so that their sum stays the nominal one (the number of wheels
active at start): with four wheels and no backup, the three survivors get 4/3. The applied command is
``clip(lambda_i a_i, -1, 1)``. This is the paper's heuristic taken literally; it restores nominal authority only
in an average sense, the agent still has to learn the new geometry.

A switched-in backup needs a command, and the policy's action for it had no effect in every state before the
switch (its lambda was 0). The hand-over (:func:`handover_matrix`, ``env.backup_handover: failed_torque``) gives it
the one the paper's text names: the torque of the flagged wheel, redistributed. While a backup is in use, the body
torque the flagged wheels were commanded is carried by the wheels in use by minimum norm, added to the survivors'
own actions (lambda 1: the backups cover the flagged wheels), and the backup's own action is not used: the body
torque of an action is the one it commanded before the fault wherever the wheels in use can give it. Without a
backup in use the lambdas above apply unchanged.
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


def handover_matrix(failed: np.ndarray, backup: list[int], gs_B: np.ndarray, max_torque_nm: np.ndarray):
    """The hand-over's linear map of mapped actions (fractions of each wheel's limit) for one row of failure flags
    ``failed`` (n,): ``R`` (n, n) with ``clip(R a, -1, 1)`` the applied fractions, or None where no backup is in use
    (eq. 7's lambdas apply). Survivors keep their own action; the flagged nominal wheels' body torque
    ``G_F (T_F a_F)`` is carried by the wheels in use ``A`` by minimum norm, ``pinv(G_A) G_F T_F / T_A``."""
    return _handover(np.asarray(failed, bool).tobytes(), *_vehicle_key(backup, gs_B, max_torque_nm))


def _vehicle_key(backup: list[int], gs_B: np.ndarray, max_torque_nm: np.ndarray) -> tuple:
    """The hashable vehicle half of :func:`_handover`'s cache key (serialised once per batch, not per row)."""
    return tuple(backup), np.asarray(gs_B, float).tobytes(), np.asarray(max_torque_nm, float).tobytes()


@lru_cache(maxsize=4096)
def _handover(failed_bytes: bytes, backup: tuple[int, ...], axes: bytes, limits: bytes):
    f = np.frombuffer(failed_bytes, bool)
    n = len(f)
    lam = _weights(failed_bytes, backup, axes)
    in_use = lam > 0
    spare = np.zeros(n, bool)
    spare[list(backup)] = True
    if not (in_use & spare).any():
        return None
    gs = np.frombuffer(axes, float).reshape(n, 3)
    T = np.frombuffer(limits, float)
    flagged = ~spare & ~in_use  # nominal wheels the backups replace
    R = np.diag((in_use & ~spare).astype(float))
    G_A, G_F = gs[in_use].T, gs[flagged].T  # (3, |A|), (3, |F|): spin axes as columns
    carry = np.linalg.pinv(G_A) @ G_F * T[flagged] / T[in_use][:, None]  # (|A|, |F|)
    R[np.ix_(in_use, flagged)] += carry
    R.setflags(write=False)
    return R


def apply_backup_handover(action: np.ndarray, failed: np.ndarray, lam: np.ndarray, backup: list[int],
                          gs_B: np.ndarray, max_torque_nm: np.ndarray) -> np.ndarray:
    """Eq. 7 with the hand-over: rows (``action``, ``failed``, ``lam``: (m, n)) with a backup in use get
    ``clip(R a, -1, 1)`` (:func:`handover_matrix`), the others eq. 7's ``clip(lambda a, -1, 1)``, as float32."""
    out = apply_redistribution(action, lam)
    a = np.asarray(action, np.float32)
    failed = np.asarray(failed, bool)
    vehicle = _vehicle_key(backup, gs_B, max_torque_nm)
    for i in np.flatnonzero((np.asarray(lam)[:, list(backup)] > 0).any(axis=1)):
        R = _handover(failed[i].tobytes(), *vehicle)
        if R is not None:
            out[i] = np.clip(R @ a[i].astype(float), -1.0, 1.0).astype(np.float32)
    return out


def actions_in_use(failed: np.ndarray, backup: list[int], gs_B: np.ndarray, max_torque_nm: np.ndarray) -> np.ndarray:
    """Which actions of one row of failure flags ``failed`` (n,) the hand-over uses (bool, n): where a backup is in
    use, the columns of :func:`handover_matrix` that are not zero (the survivors' and the flagged wheels' it
    carries; not the backup's own); elsewhere the wheels not flagged (the availability the policy observes)."""
    f = np.asarray(failed, bool)
    R = handover_matrix(f, backup, gs_B, max_torque_nm)
    return ~f if R is None else np.abs(R).sum(axis=0) > 0


def action_mask_table(backup: list[int], gs_B: np.ndarray, max_torque_nm: np.ndarray) -> list[list[float]]:
    """:func:`actions_in_use` for every failure pattern ``k`` of the wheels (bit ``d`` of ``k``: wheel ``d``
    flagged), as rows of 0/1: the DWC mask of a TD3-HD whose backup carries the flagged wheel's torque."""
    n = len(np.asarray(max_torque_nm))
    rows = []
    for k in range(2 ** n):
        f = np.array([(k >> d) & 1 for d in range(n)], bool)
        rows.append(actions_in_use(f, backup, gs_B, max_torque_nm).astype(float).tolist())
    return rows
