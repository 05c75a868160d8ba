"""Wheel momentum dumping through magnetic torque bars: Basilisk's ``mtbMomentumManagement`` law, batched.

For each spacecraft, with ``G_s`` the spin axes of the wheels in use (columns), ``h_W = J_s (Omega - bias)``:

    tau_ideal_W = -c h_W,          tau_ideal_B = G_s tau_ideal_W
    mu = -pinv([B~] G_t) tau_ideal_B, clamped to +-mu_max      (least squares: only the part of tau_ideal_B
                                                                 perpendicular to the measured field B can be made)
    tau_mtb_B = -[B~] G_t mu = (G_t mu) x B                     (the bars' torque on the body, as predicted)
    du_W = tau_ideal_W + pinv(G_s) (tau_mtb_B - tau_ideal_B)    (added to the wheel commands)

so that ``G_s du_W = tau_mtb_B``: the wheels take up exactly the bars' predicted body torque (their reaction on the
body is ``-G_s du_W``), the attitude loop never sees the bars, and the wheels' momentum is carried off by the bars
while its null-space part is driven to the bias directly. Wheels not in use (declared failed, idle backups) are
neither dumped nor commanded. ``B`` is the magnetometer's (:class:`~attitude_rl.control.sensors.Measurement`).
"""

from __future__ import annotations

import numpy as np

from attitude_rl.config.scenario import Scenario
from attitude_rl.units import RPM


class MtbMomentumManagement:
    """The law above for ``n`` spacecraft at once.

    :param gs_B: wheel spin axes as rows (n_wheels, 3); :param js_kgm2: wheel inertias (n_wheels,)
    :param gt_B: bar directions as rows (n_bars, 3); :param max_dipole_Am2: (n_bars,)
    :param gain_per_s: ``c``; :param bias_rads: wheel speed biases (n_wheels,)
    """

    def __init__(self, gs_B, js_kgm2, gt_B, max_dipole_Am2, gain_per_s: float, bias_rads):
        self.gs_B = np.asarray(gs_B, float)
        self.js = np.asarray(js_kgm2, float)
        self.gt_B = np.asarray(gt_B, float)
        self.max_dipole = np.asarray(max_dipole_Am2, float)
        self.gain = float(gain_per_s)
        self.bias = np.broadcast_to(np.asarray(bias_rads, float), self.js.shape).copy()
        self._pinv: dict[bytes, np.ndarray] = {}
        # orthonormal bars (three along body axes, the usual fit): the least-squares dipole in closed form,
        # m = (B x tau) / |B|^2 (the smallest m with B x m = -tau_perp), mu = G_t m
        self._orthonormal = self.gt_B.shape == (3, 3) and np.allclose(self.gt_B @ self.gt_B.T, np.eye(3), atol=1e-12)

    @classmethod
    def from_scenario(cls, sc: Scenario) -> MtbMomentumManagement | None:
        """The scenario's momentum management, or None without bars (or with a zero gain)."""
        mm = sc.controller.momentum_management
        if sc.magnetorquers is None or mm.gain_per_s == 0:
            return None
        w = sc.wheels
        return cls(w.gs_B, w.per_wheel("js_kgm2"), sc.magnetorquers.gt_B, sc.magnetorquers.max_dipoles_Am2,
                   mm.gain_per_s, np.asarray(mm.wheel_speed_bias_rpm, float) * RPM)

    def _wheel_pinv(self, active: np.ndarray) -> np.ndarray:
        """Minimum-norm inverse (n_wheels, 3) of the active wheels' ``G_s`` (zero rows for the others)."""
        key = active.tobytes()
        if key not in self._pinv:
            gs = self.gs_B * active[:, None]
            self._pinv[key] = np.linalg.pinv(gs.T)
        return self._pinv[key]

    def command(self, B_B_T: np.ndarray, Omega: np.ndarray, available: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(du_W (n, n_wheels), mu (n, n_bars))`` for measured fields ``B_B_T`` (n, 3), wheel speeds (n, n_wheels)
        and the wheels in use (n, n_wheels)."""
        B = np.atleast_2d(np.asarray(B_B_T, float))
        Omega = np.atleast_2d(Omega)
        act = np.atleast_2d(available).astype(bool)
        tau_ideal_W = -self.gain * self.js * (Omega - self.bias) * act
        tau_ideal_B = tau_ideal_W @ self.gs_B
        if self._orthonormal:
            BB = np.einsum("ni,ni->n", B, B)
            with np.errstate(divide="ignore", invalid="ignore"):
                m = np.where(BB[:, None] > 0, _cross(B, tau_ideal_B) / BB[:, None], 0.0)
            mu = m @ self.gt_B.T
        else:
            BGt = np.cross(B[:, None, :], self.gt_B[None, :, :]).transpose(0, 2, 1)  # (n, 3, n_bars): B x g_b
            mu = -np.einsum("nbi,ni->nb", np.linalg.pinv(BGt, rcond=1e-9), tau_ideal_B)
        mu = np.clip(mu, -self.max_dipole, self.max_dipole)
        tau_mtb_B = _cross(mu @ self.gt_B, B)  # (G_t mu) x B
        du = tau_ideal_W.copy()
        for key in {a.tobytes() for a in act}:
            rows = np.flatnonzero((act == np.frombuffer(key, bool)).all(axis=1))
            P = self._wheel_pinv(act[rows[0]])
            du[rows] += (tau_mtb_B[rows] - tau_ideal_B[rows]) @ P.T
        return du * act, mu


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise ``a x b`` of (n, 3) arrays (``np.cross`` costs more than the arithmetic at these sizes)."""
    out = np.empty_like(a)
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out
