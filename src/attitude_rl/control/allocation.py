"""Minimum-norm wheel torque allocation, as Basilisk's ``rwMotorTorque`` with three control axes:
``u = -G_a^T (G_a G_a^T)^-1 Lr`` over the available wheels (``G_a``: their spin axes as columns), zero for the
others, then the motor saturation ``+-max_torque_nm``. The body then feels ``-G u = Lr`` (unsaturated)."""

from __future__ import annotations

import numpy as np

from attitude_rl.dynamics.linalg import inv3, matmul, matvec


def allocate(Lr_B: np.ndarray, gs_B: np.ndarray, available: np.ndarray, max_torque_nm: np.ndarray) -> np.ndarray:
    """Wheel motor torques (N m) that realise the body torque ``Lr_B`` with the available wheels."""
    a = np.asarray(available, bool)
    u = np.zeros(len(gs_B))
    G = gs_B[a].T  # 3 x n_avail
    if a.sum() >= 3 and np.linalg.matrix_rank(G) == 3:
        u[a] = -matvec(G.T, matvec(inv3(matmul(G, G.T)), Lr_B))
    return np.clip(u, -max_torque_nm, max_torque_nm)
