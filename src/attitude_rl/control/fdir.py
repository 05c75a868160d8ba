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

from dataclasses import dataclass

import numpy as np


@dataclass
class Detection:
    wheel: int
    t_s: float
    backup_activated: int | None


class WheelFaultDetector:
    """The detector for ``n`` spacecraft at once (arrays of shape ``(n, n_wheels)``; ``n = 1`` for one).

    :param gs_B: spin axes (rows), :param js_kgm2, max_speed_rads, min_torque_nm, coulomb_nm, viscous_nms:
    the wheel data sheet the flight software knows, :param threshold_nm, relative, persistence_s: see above.
    """

    def __init__(self, gs_B, js_kgm2, max_speed_rads, min_torque_nm=None, coulomb_nm=None, viscous_nms=None,
                 threshold_nm: float = 2.0e-7, relative: float = 0.25, persistence_s: float = 5.0, n: int = 1):
        self.gs_B = np.asarray(gs_B, float)
        nw = len(self.gs_B)
        per_wheel = lambda x: np.zeros(nw) if x is None else np.broadcast_to(np.asarray(x, float), (nw,))  # noqa: E731
        self.js_kgm2 = per_wheel(js_kgm2)
        self.max_speed_rads = per_wheel(max_speed_rads)
        self.min_torque_nm, self.coulomb_nm = per_wheel(min_torque_nm), per_wheel(coulomb_nm)
        self.viscous_nms = per_wheel(viscous_nms)
        self.threshold_nm, self.relative, self.persistence_s = threshold_nm, relative, persistence_s
        self.n = n
        self.reset()

    def reset(self, index=slice(None)) -> None:
        """Forget everything (for the spacecraft in ``index``)."""
        if isinstance(index, slice) and index == slice(None):
            nw = len(self.gs_B)
            self.suspect_since = np.full((self.n, nw), np.nan)
            self.failed = np.zeros((self.n, nw), bool)
            self.last_residual_nm = np.zeros((self.n, nw))
            self._t = np.full(self.n, np.nan)
            self._w = np.zeros((self.n, 3))
            self._O = np.zeros((self.n, nw))
            self._u_exp = np.zeros((self.n, nw))
            self._have_prev = np.zeros(self.n, bool)
            self._pending = (self._t.copy(), self._w.copy(), self._O.copy())
            return
        self.suspect_since[index] = np.nan
        self.failed[index] = False
        self.last_residual_nm[index] = 0.0
        self._have_prev[index] = False

    def expected_torque(self, u_cmd: np.ndarray, Omega: np.ndarray) -> np.ndarray:
        """Torque the wheel should deliver for ``u_cmd`` given its deadband and speed limit."""
        u = np.where(np.abs(u_cmd) < self.min_torque_nm, 0.0, u_cmd)
        blocked = (np.abs(Omega) >= self.max_speed_rads) & (Omega * u >= 0.0)
        return np.where(blocked, 0.0, u)

    def update(self, t_s, omega_BN_B: np.ndarray, Omega: np.ndarray) -> list[tuple[int, int]]:
        """Process new measurements; returns ``(spacecraft, wheel)`` pairs newly declared failed."""
        omega = np.atleast_2d(np.asarray(omega_BN_B, float))
        Om = np.atleast_2d(np.asarray(Omega, float))
        t = np.broadcast_to(np.asarray(t_s, float), (self.n,))
        new: list[tuple[int, int]] = []
        prev = self._have_prev
        if prev.any():
            T = (t - self._t)[:, None]
            u_est = self.js_kgm2 * ((Om - self._O) + (omega - self._w) @ self.gs_B.T) / np.where(prev[:, None], T, 1.0)
            O_mid = 0.5 * (Om + self._O)
            friction = -(self.coulomb_nm * np.sign(O_mid) + self.viscous_nms * O_mid)
            judged = prev[:, None] & ~((self.coulomb_nm > 0) & (np.sign(Om) != np.sign(self._O))) & ~self.failed
            res = np.abs(u_est - self._u_exp - friction)
            self.last_residual_nm = np.where(prev[:, None], res, 0.0)
            suspect = res > self.threshold_nm + self.relative * np.abs(self._u_exp)
            clear = judged & ~suspect
            self.suspect_since[clear] = np.nan
            start = judged & suspect & np.isnan(self.suspect_since)
            self.suspect_since[start] = np.broadcast_to(self._t[:, None], start.shape)[start]
            due = judged & suspect & (t[:, None] - self.suspect_since >= self.persistence_s - 1e-9)
            self.failed |= due
            new = [(int(i), int(j)) for i, j in zip(*np.nonzero(due), strict=True)]
        self._pending = (t.copy(), omega.copy(), Om.copy())
        return new

    def restart(self, index, t_s, omega_BN_B: np.ndarray, Omega: np.ndarray) -> None:
        """Start over for the spacecraft in ``index`` (a new episode) from this measurement."""
        self.reset(index)
        t, w, O = self._pending
        t[index], w[index], O[index] = t_s, omega_BN_B, Omega

    def commanded(self, u_cmd: np.ndarray) -> None:
        """Record the commands issued after the last :meth:`update` (held until the next measurement)."""
        t, w, O = self._pending
        self._t, self._w, self._O = t, w, O
        self._u_exp = self.expected_torque(np.atleast_2d(np.asarray(u_cmd, float)), O)
        self._have_prev[:] = True
