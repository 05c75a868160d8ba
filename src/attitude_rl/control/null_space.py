"""Reaction-wheel null-motion control, as Basilisk's ``rwNullSpace`` flight-software module.

With more wheels than axes, wheel torques in the null space of the spin-axis matrix ``G`` (3 x n, spin axes as
columns) change the wheel speeds without torquing the body. A command law that is not the minimum-norm
allocation (a learned per-wheel policy) leaves such a component, and over a long run it drives the wheels to
their speed limit. ``rwNullSpace`` adds ``u_null = -K N Omega`` with ``N = I - G^T (G G^T)^-1 G`` over the active
wheels: it damps the null-space part of the wheel speeds with time constant ``J_s / K`` and, by construction,
no body torque. The classical controllers do not need it (their allocation is minimum-norm already).

Within the wheels' limits (:func:`add_within_limits`): the null-space torque is scaled down, as one vector, until no
wheel's sum passes its limit, so that the body torque of the command it is added to is kept. A wheel-by-wheel clip
of the sum would keep neither: where the null-space command is larger than the limit (wheels started far along
the null space), the clipped sum is set by the null-space command's signs and the attitude torque is lost.
"""

from __future__ import annotations

import numpy as np

from attitude_rl.dynamics.linalg import inv3, matmul, matvec


def null_space_projector(gs_B: np.ndarray, active: np.ndarray) -> np.ndarray:
    """``N`` (n x n) over the ``active`` wheels (rows/columns of inactive ones are zero); zero with <= 3."""
    a = np.asarray(active, bool)
    n = len(gs_B)
    out = np.zeros((n, n))
    G = np.asarray(gs_B, float)[a].T
    if a.sum() > 3 and np.linalg.matrix_rank(G) == 3:
        out[np.ix_(a, a)] = np.eye(int(a.sum())) - matmul(G.T, matmul(inv3(matmul(G, G.T)), G))
    return out


def add_within_limits(u: np.ndarray, u_null: np.ndarray, max_torque_nm: np.ndarray) -> np.ndarray:
    """``u + alpha u_null`` (rows), ``alpha`` per row the largest in [0, 1] that keeps every wheel within
    ``max_torque_nm`` (``u`` is clipped to the limits first): the body torque of ``u`` is kept exactly, the
    null-space torque gets what the limits leave (none on a row where a wheel is at its limit in its direction)."""
    lim = np.asarray(max_torque_nm, float)
    u = np.clip(np.asarray(u, float), -lim, lim)
    u_null = np.asarray(u_null, float)
    room = np.where(u_null > 0.0, lim - u, -lim - u)  # how far each wheel may move in the null command's direction
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(u_null != 0.0, room / u_null, np.inf)
    alpha = np.clip(np.min(ratio, axis=-1, keepdims=True), 0.0, 1.0)
    return u + alpha * u_null


class NullSpaceDamping:
    """``u_null = -gain_nms * N(active) Omega`` for ``n`` spacecraft with their own active-wheel sets."""

    def __init__(self, gs_B: np.ndarray, gain_nms: float):
        self.gs_B = np.asarray(gs_B, float)
        self.gain_nms = float(gain_nms)
        self._cache: dict[bytes, np.ndarray] = {}

    def projector(self, active: np.ndarray) -> np.ndarray:
        key = np.asarray(active, bool).tobytes()
        if key not in self._cache:
            self._cache[key] = null_space_projector(self.gs_B, active)
        return self._cache[key]

    def torque(self, Omega: np.ndarray, active: np.ndarray) -> np.ndarray:
        """Null-motion torques (n, n_wheels) in N m for wheel speeds ``Omega`` (n, n_wheels) in rad/s."""
        Omega = np.atleast_2d(np.asarray(Omega, float))
        active = np.broadcast_to(np.asarray(active, bool), Omega.shape)
        P = np.stack([self.projector(a) for a in active])  # one projector per active set, computed once
        return -self.gain_nms * matvec(P, Omega)
