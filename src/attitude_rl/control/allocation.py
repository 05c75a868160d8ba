"""Minimum-norm wheel torque allocation, as Basilisk's ``rwMotorTorque`` with three control axes:
``u = -G_a^T (G_a G_a^T)^-1 Lr`` over the available wheels (``G_a``: their spin axes as columns), zero for the
others, then the motor saturation ``+-max_torque_nm``. The body then feels ``-G u = Lr`` (unsaturated).

A set that no longer spans three axes (two wheels left, or coplanar ones) flies what it can: ``(G_a G_a^T)^-1`` is
replaced by its pseudo-inverse, so ``u`` is the minimum-norm least-squares torque (the part of ``Lr`` in the plane
or line the wheels span; nothing about the lost axis). :func:`span_deficit` names such sets."""

from __future__ import annotations

import numpy as np

from attitude_rl.dynamics.linalg import inv3, matmul, matvec


def allocate(Lr_B: np.ndarray, gs_B: np.ndarray, available: np.ndarray, max_torque_nm: np.ndarray) -> np.ndarray:
    """Wheel motor torques (N m) that realise the body torque ``Lr_B`` with the available wheels."""
    return Allocator(gs_B, max_torque_nm)(np.atleast_2d(Lr_B), np.atleast_2d(available)).reshape(
        np.shape(Lr_B)[:-1] + (len(gs_B),))


def spans_three_axes(G_B: np.ndarray) -> bool:
    """Whether spin axes (rows, or columns of a 3 x n matrix) torque three independent body axes."""
    G = np.asarray(G_B, float)
    return G.size > 0 and np.linalg.matrix_rank(G, tol=1e-6) == 3


def _gram_inverse(G: np.ndarray) -> np.ndarray:
    """``(G G^T)^-1`` for the 3 x n spin-axis matrix of a set that spans three axes (Basilisk's form, bit for bit),
    the pseudo-inverse otherwise (zero for an empty set)."""
    if G.shape[1] == 0:
        return np.zeros((3, 3))
    if spans_three_axes(G):
        return inv3(matmul(G, G.T))
    return np.linalg.pinv(matmul(G, G.T), rcond=1e-9, hermitian=True)


def span_deficit(gs_B: np.ndarray, active: np.ndarray) -> str | None:
    """``None`` when the ``active`` wheels span three axes, else a sentence naming them and what they span."""
    a = np.flatnonzero(np.asarray(active, bool))
    G = np.asarray(gs_B, float)[a]
    if spans_three_axes(G):
        return None
    rank = 0 if len(a) == 0 else int(np.linalg.matrix_rank(G, tol=1e-6))
    what = {0: "no axis", 1: "one axis (a line)", 2: "two axes (a plane)"}[rank]
    return f"the wheels in use {a.tolist()} torque {what}, not three"


class Allocator:
    """:func:`allocate` for a batch (rows of ``Lr_B`` and availability masks), the matrices of each wheel set
    computed once: ``u = -G_a^T [(G_a G_a^T)^-1 Lr]`` (zero rows for unavailable wheels; all zero when the
    available wheels cannot torque 3 axes)."""

    def __init__(self, gs_B: np.ndarray, max_torque_nm: np.ndarray):
        self.gs_B = np.asarray(gs_B, float)
        self.max_torque_nm = np.asarray(max_torque_nm, float)
        self._cache: dict[bytes, tuple[np.ndarray, np.ndarray]] = {}

    def matrices(self, available: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(-G_a^T with zero rows for the unavailable wheels (n_wheels, 3), (G_a G_a^T)^-1 (3, 3))``."""
        a = np.asarray(available, bool)
        key = a.tobytes()
        if key not in self._cache:
            G = self.gs_B[a].T  # 3 x n_avail
            GT = np.zeros((len(self.gs_B), 3))
            GT[a] = -G.T
            self._cache[key] = (GT, _gram_inverse(G))
        return self._cache[key]

    def minimum_norm_matrix(self, available: np.ndarray) -> np.ndarray:
        """``-G_a^T (G_a G_a^T)^-1`` as one (n_wheels, 3) matrix (zero rows for the unavailable wheels): ``u =
        M Lr`` before saturation, the product formed once (a different rounding from :meth:`__call__`'s)."""
        a = np.asarray(available, bool)
        G = self.gs_B[a].T
        M = np.zeros((len(self.gs_B), 3))
        M[a] = -matmul(G.T, _gram_inverse(G))
        return M

    def __call__(self, Lr_B: np.ndarray, available: np.ndarray) -> np.ndarray:
        """Torques (n, n_wheels) for ``Lr_B`` (n, 3) and ``available`` (n, n_wheels)."""
        mats = [self.matrices(a) for a in np.asarray(available, bool)]
        GT = np.stack([m[0] for m in mats])
        Minv = np.stack([m[1] for m in mats])
        u = matvec(GT, matvec(Minv, np.asarray(Lr_B, float)))
        return np.clip(u, -self.max_torque_nm, self.max_torque_nm)
