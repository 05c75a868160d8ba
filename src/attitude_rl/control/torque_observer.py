"""Disturbance rejection for a direct-torque policy: an observer of the torque the body feels beyond the command,
and the wheel torques that cancel it.

From the measured body rate and wheel speeds at consecutive control periods and the wheel torques commanded over
the period between them, the body's equation of motion (the truth model's, :mod:`attitude_rl.dynamics.kernel`)

    [I - sum_i Js_i g_i g_i^T] omega_dot = L - sum_i g_i u_i - omega x (I omega + sum_i Js_i Omega_i g_i)

gives the residual ``r = I_s omega_dot + omega x H + G u_cmd``: the external torques (gravity gradient, the
constant disturbance) plus what the wheels did not deliver of their command (friction, a stuck or unresponsive
wheel, saturation). ``omega_dot`` is the difference of the two rates over the period, ``omega x H`` is taken at their
mean, and the residual is low-passed with time constant ``time_constant_s`` (``r_hat += T / (tau + T) (r -
r_hat)``). The feedforward ``u_ff = G_a^+ r_hat`` (minimum norm over the wheels in use ``a``) makes ``-G u_ff``
cancel it, so that a memoryless policy does not hold a steady error against a constant torque (docs/envs.md,
"Disturbance rejection"). Flight software: it reads only the data sheet (inertia, spin axes, ``Js``) and the
measurements, never the truth.
"""

from __future__ import annotations

import numpy as np


class TorqueResidualObserver:
    """The observer above for ``n`` spacecraft (rows, created on the first :meth:`update`)."""

    def __init__(self, inertia_kgm2, gs_B, js_kgm2, period_s: float, time_constant_s: float):
        if not (np.isfinite(time_constant_s) and time_constant_s > 0.0):
            raise ValueError(f"the observer's time constant {time_constant_s!r} s must be a positive number")
        self.inertia = np.asarray(inertia_kgm2, float)
        self.gs_B = np.asarray(gs_B, float)  # (n_wheels, 3): spin axes as rows
        self.js = np.asarray(js_kgm2, float) * np.ones(len(self.gs_B))
        self.I_s = self.inertia - (self.gs_B.T * self.js) @ self.gs_B
        self.period_s = float(period_s)
        self.gain = self.period_s / (float(time_constant_s) + self.period_s)
        self._pinv: dict[bytes, np.ndarray] = {}
        self.r_hat: np.ndarray | None = None  # (n, 3) N m
        self._prev: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None  # omega, Omega, u of the last period
        self._have = None  # rows whose previous period is known

    def reset_rows(self, rows=slice(None)) -> None:
        """Forget the history of spacecraft ``rows`` (a new episode): their estimate restarts at zero."""
        if self.r_hat is not None:
            self.r_hat[rows] = 0.0
            self._have[rows] = False

    def update(self, omega_BN_B: np.ndarray, Omega: np.ndarray) -> np.ndarray:
        """The estimate (n, 3) after the measurement ``omega_BN_B`` (n, 3), ``Omega`` (n, n_wheels), from the
        period since the last one and its command (:meth:`commanded`)."""
        omega = np.atleast_2d(np.asarray(omega_BN_B, float))
        Omega = np.atleast_2d(np.asarray(Omega, float))
        n = omega.shape[0]
        if self.r_hat is None or self.r_hat.shape[0] != n:
            self.r_hat = np.zeros((n, 3))
            self._have = np.zeros(n, bool)
            self._prev = None
        if self._prev is not None and self._prev[2] is not None and self._have.any():
            w0, O0, u0 = self._prev
            w_mid = 0.5 * (omega + w0)
            H = w_mid @ self.inertia.T + (0.5 * (Omega + O0) * self.js) @ self.gs_B
            r = (omega - w0) / self.period_s @ self.I_s.T + np.cross(w_mid, H) + u0 @ self.gs_B
            have = self._have[:, None]
            self.r_hat = np.where(have, self.r_hat + self.gain * (r - self.r_hat), self.r_hat)
        self._prev = (omega.copy(), Omega.copy(), None)
        return self.r_hat

    def commanded(self, u_nm: np.ndarray) -> None:
        """The wheel torques (n, n_wheels) commanded for the period that starts now."""
        w, O, _ = self._prev
        self._prev = (w, O, np.atleast_2d(np.asarray(u_nm, float)).copy())
        self._have[:] = True

    def feedforward(self, active: np.ndarray) -> np.ndarray:
        """``G_a^+ r_hat``: the wheel torques (n, n_wheels) over each row's wheels in use that cancel the estimate."""
        active = np.broadcast_to(np.asarray(active, bool), (self.r_hat.shape[0], len(self.gs_B)))
        P = np.stack([self._pinv_of(a) for a in active])  # one pseudo-inverse per wheel set, computed once
        return np.einsum("kij,kj->ki", P, self.r_hat)

    def _pinv_of(self, active: np.ndarray) -> np.ndarray:
        key = active.tobytes()
        if key not in self._pinv:
            P = np.zeros((len(self.gs_B), 3))
            G = self.gs_B[active].T  # 3 x m
            if active.sum() and np.linalg.matrix_rank(G) == 3:
                P[active] = G.T @ np.linalg.inv(G @ G.T)
            self._pinv[key] = P
        return self._pinv[key]
