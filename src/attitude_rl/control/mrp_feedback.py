"""MRP feedback attitude control law, as Basilisk's ``fswAlgorithms/attControl/mrpFeedback`` (Schaub & Junkins,
Analytical Mechanics of Space Systems, sec. 8.4).

With ``z = int_0^t K sigma_BR dt + [I] omega_BR`` (only when ``Ki`` is set) the required torque is

    Lr = -( K sigma_BR + P omega_BR + P Ki z
            - (omega_RN + Ki z) x ([I] omega_BN + sum_i Js_i (g_i . omega_BN + Omega_i) g_i)     (law type 0)
            + [I] (omega_BN x omega_RN - domega_RN) + L_known )

i.e. ``Lr = -K sigma_BR - P omega_BR`` for an inertial target without integral action. ``Lr`` is the torque
wanted on the body.

``gate_rad`` (not in Basilisk; off by default, which is Basilisk-exact): the integral grows only while the
pointing error ``4 atan |sigma_BR|`` is below it, so it does not wind up during slews (docs/controllers.md).
"""

from __future__ import annotations

import numpy as np

from attitude_rl.control.guidance import TrackingError
from attitude_rl.dynamics.linalg import matvec


class MrpFeedback:
    """:param K_nm: attitude gain, :param P_nms: rate gain, :param Ki: integral gain (None: off),
    :param integral_limit: per-axis bound of the integral of ``K sigma_BR``, :param inertia_kgm2: spacecraft
    inertia, :param gs_B: wheel spin axes (rows), :param js_kgm2: wheel spin inertias."""

    def __init__(self, K_nm: float, P_nms: float, inertia_kgm2, gs_B, js_kgm2, Ki: float | None = None,
                 integral_limit: float = 1.0, known_torque_nm=(0.0, 0.0, 0.0), gate_rad: float | None = None):
        self.K, self.P = float(K_nm), float(P_nms)
        self.Ki = float(Ki) if Ki is not None and Ki > 0 else 0.0
        self.integral_limit = float(integral_limit)
        self.inertia = np.asarray(inertia_kgm2, float)
        self.gs_B = np.asarray(gs_B, float)
        self.js = np.asarray(js_kgm2, float)
        self.known_torque = np.asarray(known_torque_nm, float)
        # the gate as a bound on |sigma_BR|^2 (no arctangent in the loop)
        self.gate_sigma2 = None if gate_rad is None else float(np.tan(float(gate_rad) / 4.0) ** 2)
        self.reset()

    def reset(self, n: int = 1) -> None:
        """Forget the integral, for ``n`` spacecraft."""
        self.int_sigma = np.zeros((n, 3))
        self._prior_t: float | None = None

    def torque(self, t_s: float, err: TrackingError, omega_BN_B: np.ndarray, Omega: np.ndarray,
               available: np.ndarray) -> np.ndarray:
        """``Lr`` (N m, body frame) for rows (n, 3) of errors and rates, (n, n_wheels) of wheel speeds and
        availability; one spacecraft's vectors (3,) give a vector."""
        one = np.ndim(omega_BN_B) == 1
        w = np.atleast_2d(np.asarray(omega_BN_B, float))
        sigma_BR, omega_BR = np.atleast_2d(err.sigma_BR), np.atleast_2d(err.omega_BR_B)
        omega_RN, domega_RN = np.atleast_2d(err.omega_RN_B), np.atleast_2d(err.domega_RN_B)
        if self.int_sigma.shape[0] != w.shape[0]:
            self.reset(w.shape[0])
        # Basilisk marks "no prior call" with priorTime == 0, so a first call at t = 0 also gives dt = 0 on
        # the second call: the integral starts one control period late. Kept, to stay Basilisk-exact.
        dt = 0.0 if not self._prior_t else t_s - self._prior_t
        self._prior_t = t_s
        z = np.zeros(w.shape)
        if self.Ki > 0.0:
            step = self.K * dt * sigma_BR
            if self.gate_sigma2 is not None:
                inside = np.sum(sigma_BR * sigma_BR, axis=1) < self.gate_sigma2
                step = np.where(inside[:, None], step, 0.0)
            self.int_sigma = self.int_sigma + step
            self.int_sigma = np.clip(self.int_sigma, -self.integral_limit, self.integral_limit)
            z = self.int_sigma + matvec(self.inertia, omega_BR)
        Lr = self.K * sigma_BR + self.P * omega_BR + self.P * self.Ki * z
        h = matvec(self.inertia, w)
        if self.Ki > 0.0 or np.any(omega_RN):
            # sum over the available wheels of Js_i (g_i . omega + Omega_i) g_i (unavailable ones add exact zeros)
            a = np.atleast_2d(np.asarray(available, bool))
            coeff = np.where(a, self.js * (matvec(self.gs_B, w) + np.atleast_2d(Omega)), 0.0)
            h = h + matvec(self.gs_B.T, coeff)
        Lr = Lr - np.cross(omega_RN + self.Ki * z, h)
        Lr = Lr + matvec(self.inertia, np.cross(w, omega_RN) - domega_RN)
        Lr = -(Lr + self.known_torque)
        return Lr[0] if one else Lr
