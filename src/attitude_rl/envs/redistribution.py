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

from attitude_rl.dynamics.linalg import inv3, matmul, matvec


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


class ActionLayer:
    """Flight software between a policy and the wheels, the same in the envs and in
    :class:`~attitude_rl.agents.controller.PolicyController`: normalised actions -> the action map (``linear``:
    the paper's, or ``cubic``: ``a^3``, fine torque resolution near zero) -> (``residual`` mode: ``a_pd +
    residual_scale * a`` with ``a_pd`` the fault-unaware PD's normalised torques) -> eq. 7 redistribution (if on,
    from the FDIR flags) -> torques ``a * max_torque_nm`` -> plus null-motion damping (Basilisk ``rwNullSpace``,
    :mod:`attitude_rl.control.null_space`, if ``null_space_gain_nms > 0``) over the wheels the layer uses ->
    clipped to the torque limits.

    :returns of :meth:`__call__`: ``(a, u_nm)``: the redistributed action (what the agent is credited with) and
    the wheel torque commands.
    """

    def __init__(self, gs_B, max_torque_nm, backup: list[int], redistribution: bool, null_space_gain_nms: float,
                 action_map: str = "linear", residual_pd: tuple[float, float] | None = None,
                 residual_scale: float = 0.25):
        from attitude_rl.control.null_space import NullSpaceDamping

        self.max_torque_nm = np.asarray(max_torque_nm, float)
        self.backup = list(backup)
        self.redistribution = redistribution
        if action_map not in ("linear", "cubic"):
            raise ValueError(f"unknown action_map {action_map!r}; allowed: linear, cubic")
        self.cubic = action_map == "cubic"
        n = len(self.max_torque_nm)
        self.nominal = np.ones(n, bool)
        self.nominal[self.backup] = False
        self.null = NullSpaceDamping(gs_B, null_space_gain_nms) if null_space_gain_nms > 0 else None
        self.residual_pd, self.residual_scale = residual_pd, float(residual_scale)
        if residual_pd is not None:  # u = M Lr: rwMotorTorque's minimum-norm allocation over the nominal wheels
            G = np.asarray(gs_B, float)[self.nominal].T
            self._alloc = np.zeros((n, 3))
            self._alloc[self.nominal] = -matmul(G.T, inv3(matmul(G, G.T)))

    def pd_action(self, sigma_BR: np.ndarray, omega_BN_B: np.ndarray) -> np.ndarray:
        """The fault-unaware PD's normalised wheel torques: ``Lr = -K sigma_BR - P omega`` (mrpFeedback for an
        inertial target, no integral), allocated over the nominal wheels, saturated."""
        K, P = self.residual_pd
        Lr = -(K * np.atleast_2d(sigma_BR) + P * np.atleast_2d(omega_BN_B))
        u = np.clip(matvec(self._alloc, Lr), -self.max_torque_nm, self.max_torque_nm)
        return (u / self.max_torque_nm).astype(np.float32)

    def __call__(self, action: np.ndarray, failed: np.ndarray, Omega: np.ndarray, sigma_BR=None, omega_BN_B=None):
        a = np.clip(np.asarray(action, np.float32), -1.0, 1.0)
        if self.cubic:
            a = a * a * a
        if self.residual_pd is not None:
            a = np.clip(self.pd_action(sigma_BR, omega_BN_B) + np.float32(self.residual_scale) * a, -1.0, 1.0)
        if self.redistribution:
            lam = redistribution_weights(failed, self.backup)
            a = apply_redistribution(a, lam)
            active = lam > 0
        else:  # a fault-unaware policy: the layer keeps using every nominal wheel
            active = np.broadcast_to(self.nominal, a.shape)
        u = a * self.max_torque_nm
        if self.null is not None:
            u = np.clip(u + self.null.torque(Omega, active), -self.max_torque_nm, self.max_torque_nm)
        return a, u
