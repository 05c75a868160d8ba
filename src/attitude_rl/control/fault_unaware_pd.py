"""The fault-unaware PD of the paper's baseline as a residual base: Basilisk ``mrpFeedback`` without integral and
``rwMotorTorque`` over the nominal wheels, whatever the FDIR says (the base of ``env.residual_base: pd``)."""

from __future__ import annotations

import numpy as np

from attitude_rl.control.allocation import Allocator
from attitude_rl.control.guidance import TrackingError
from attitude_rl.control.mrp_feedback import MrpFeedback
from attitude_rl.dynamics.linalg import matvec


class FaultUnawarePd:
    """The residual base of ``residual_base: pd``: ``Lr`` of :class:`MrpFeedback` with the scenario's ``K``,
    ``P`` (no integral; an inertial target), allocated by ``rwMotorTorque``'s minimum-norm law over the
    nominal (non-backup) wheels whatever the FDIR says, saturated."""

    def __init__(self, sc):
        w, c = sc.wheels, sc.controller
        self.max_torque_nm = w.per_wheel("max_torque_nm")
        self.law = MrpFeedback(c.K_nm, c.P_nms, sc.spacecraft.inertia_kgm2, w.gs_B, w.per_wheel("js_kgm2"))
        self.nominal = np.ones(w.n_wheels, bool)
        self.nominal[list(w.backup)] = False
        self.allocation = Allocator(w.gs_B, self.max_torque_nm).minimum_norm_matrix(self.nominal)

    def torque(self, t_s: float, sigma_BR: np.ndarray, omega_BN_B: np.ndarray) -> np.ndarray:
        """Wheel torques (n, n_wheels), N m, for rows of attitude errors and rates."""
        sigma_BR, omega = np.atleast_2d(sigma_BR), np.atleast_2d(omega_BN_B)
        zero = np.zeros(omega.shape)
        Lr = self.law.torque(t_s, TrackingError(sigma_BR, omega, zero, zero), omega, None, None)
        return np.clip(matvec(self.allocation, Lr), -self.max_torque_nm, self.max_torque_nm)
