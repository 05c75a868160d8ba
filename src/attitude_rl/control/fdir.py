"""Reaction-wheel fault detection, isolation and recovery from telemetry only.

Each wheel obeys ``Js (g . omega_dot + Omega_dot) = u + f``; integrated over a control period ``T`` it gives the
torque the wheel really delivered, from two consecutive measurements and nothing else:

    u_est = Js ((Omega_k - Omega_{k-1}) + g . (omega_k - omega_{k-1})) / T

(exact for a torque held over the period, whatever the body dynamics). The expected torque is the previous
command after the minimum-torque deadband and speed limit the flight software knows from the wheel's data
sheet, plus the nominal friction at the period's mean wheel speed (a period in which a wheel with Coulomb
friction crosses zero speed is not judged: the friction sign is unknown there). A wheel is *suspected* when

    |u_est - u_exp| > threshold_nm + relative * |u_exp|

and *declared failed* once it has been suspected continuously for ``persistence_s``. A failed wheel is removed
from allocation and the next configured backup wheel (if any) is switched in. Faults that produce no residual
(an unresponsive wheel commanded exactly zero) are, correctly, not detectable until they matter.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class Detection:
    wheel: int
    t_s: float
    backup_activated: int | None


@dataclass
class WheelFaultDetector:
    gs_B: np.ndarray
    js_kgm2: np.ndarray
    max_speed_rads: np.ndarray
    min_torque_nm: np.ndarray | None = None
    coulomb_nm: np.ndarray | None = None
    viscous_nms: np.ndarray | None = None
    threshold_nm: float = 2.0e-7
    relative: float = 0.25
    persistence_s: float = 5.0
    detections: list[Detection] = field(default_factory=list)

    def __post_init__(self):
        n = len(self.js_kgm2)
        zeros = np.zeros(n)
        self.min_torque_nm = zeros if self.min_torque_nm is None else np.asarray(self.min_torque_nm, float)
        self.coulomb_nm = zeros if self.coulomb_nm is None else np.asarray(self.coulomb_nm, float)
        self.viscous_nms = zeros if self.viscous_nms is None else np.asarray(self.viscous_nms, float)
        self.reset()

    def reset(self) -> None:
        n = len(self.js_kgm2)
        self.suspect_since = np.full(n, np.nan)
        self.failed = np.zeros(n, bool)
        self.detections = []
        self._prev = None  # (t, omega, Omega, u_exp)
        self.last_residual_nm = np.zeros(n)

    def expected_torque(self, u_cmd: np.ndarray, Omega: np.ndarray) -> np.ndarray:
        """Torque the wheel should deliver for ``u_cmd`` given its speed limit (known to flight software)."""
        u = np.where(np.abs(u_cmd) < self.min_torque_nm, 0.0, u_cmd)
        blocked = (np.abs(Omega) >= self.max_speed_rads) & (Omega * u >= 0.0)
        return np.where(blocked, 0.0, u)

    def update(self, t_s: float, omega_BN_B: np.ndarray, Omega: np.ndarray) -> list[int]:
        """Process a new measurement; returns the wheels newly declared failed."""
        new: list[int] = []
        if self._prev is not None:
            t0, w0, O0, u_exp = self._prev
            T = t_s - t0
            u_est = self.js_kgm2 * ((Omega - O0) + self.gs_B @ (omega_BN_B - w0)) / T
            O_mid = 0.5 * (Omega + O0)
            friction = -(self.coulomb_nm * np.sign(O_mid) + self.viscous_nms * O_mid)
            judged = ~((self.coulomb_nm > 0) & (np.sign(Omega) != np.sign(O0)))
            res = np.abs(u_est - u_exp - friction)
            self.last_residual_nm = res
            suspect = res > self.threshold_nm + self.relative * np.abs(u_exp)
            for i in range(len(res)):
                if self.failed[i] or not judged[i]:
                    continue
                if not suspect[i]:
                    self.suspect_since[i] = np.nan
                    continue
                if np.isnan(self.suspect_since[i]):
                    self.suspect_since[i] = t0  # the residual covers [t0, t_s]
                if t_s - self.suspect_since[i] >= self.persistence_s - 1e-9:
                    self.failed[i] = True
                    new.append(i)
        self._pending = (t_s, np.array(omega_BN_B, float), np.array(Omega, float))
        return new

    def commanded(self, u_cmd: np.ndarray) -> None:
        """Record the command issued after the last :meth:`update` (held until the next measurement)."""
        t, w, O = self._pending
        self._prev = (t, w, O, self.expected_torque(np.asarray(u_cmd, float), O))
