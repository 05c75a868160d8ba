"""Reaction-wheel fault detection, isolation and recovery from telemetry only.

Each wheel obeys ``Js (g . omega_dot + Omega_dot) = u + f``; integrated over a control period ``T`` it gives the
torque the wheel really delivered, from two consecutive measurements and nothing else:

    u_est = Js ((Omega_k - Omega_{k-1}) + g . (omega_k - omega_{k-1})) / T

(exact for a torque held over the period, whatever the body dynamics). The expected torque is the previous
command after the minimum-torque deadband and speed limit the flight software knows from the wheel's data
sheet, plus the nominal friction at the period's mean wheel speed (a period in which a wheel with Coulomb
friction crosses zero speed is not judged: the friction sign is unknown there). A wheel with Coulomb friction that
ends or starts a period slower than the speed its friction takes away in one period (``coulomb_nm T / Js``) may
have been held at rest by static friction for part of it: its friction is then anything within ``+-coulomb_nm``
(the one closest to the residual is taken), so a command smaller than the friction that leaves the wheel at or
near rest is not a fault (on 750 kg vehicles with the HR16's 5e-4 N m friction, judged with the sliding friction
alone, a wheel resting or chattering at zero speed under commands of 1e-4 to 3e-4 N m is declared failed:
docs/truth-model.md). A wheel is *suspected* when

    |u_est - u_exp| > threshold_nm + relative * |u_exp|

and *declared failed* once it has been suspected continuously for ``persistence_s``. A wheel that ends a period
at its speed limit with the command pushing it further is *saturated* (``saturated``): its torque was stopped by
the limit, not by a fault, so that period is not judged and the suspicion is dropped (a healthy wheel at its limit
under a constant disturbance would otherwise be declared failed in a day-long run). A failed wheel is removed
from allocation and the next configured backup wheel (if any) is switched in. Faults that produce no residual
(an unresponsive wheel commanded exactly zero) are, correctly, not detectable until they matter.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from attitude_rl.units import RPM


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
        per_wheel = lambda x: np.zeros(nw) if x is None else np.array(np.broadcast_to(np.asarray(x, float), (nw,)))  # noqa: E731,E501
        self.js_kgm2 = per_wheel(js_kgm2)
        self.max_speed_rads = per_wheel(max_speed_rads)
        self.min_torque_nm, self.coulomb_nm = per_wheel(min_torque_nm), per_wheel(coulomb_nm)
        self.viscous_nms = per_wheel(viscous_nms)
        self.threshold_nm, self.relative, self.persistence_s = threshold_nm, relative, persistence_s
        self.n = n
        self.reset()

    @classmethod
    def from_scenario(cls, sc, n: int = 1) -> WheelFaultDetector:
        """The detector of scenario ``sc``: its wheels' data sheet and ``controller.fdir`` settings."""
        w, c = sc.wheels, sc.controller.fdir
        return cls(w.gs_B, w.per_wheel("js_kgm2"), w.per_wheel("max_speed_rpm") * RPM,
                   min_torque_nm=w.per_wheel("min_torque_nm"), coulomb_nm=w.friction.coulomb_nm,
                   viscous_nms=w.friction.viscous_nms, threshold_nm=c.threshold_nm, relative=c.relative,
                   persistence_s=c.persistence_s, n=n)

    def reset(self, index=slice(None)) -> None:
        """Forget everything (for the spacecraft in ``index``)."""
        if isinstance(index, slice) and index == slice(None):
            nw = len(self.gs_B)
            self.suspect_since = np.full((self.n, nw), np.nan)
            self.failed = np.zeros((self.n, nw), bool)
            self.saturated = np.zeros((self.n, nw), bool)  # at the speed limit, pushed further: not judged
            self.last_residual_nm = np.zeros((self.n, nw))
            self.delivered_nm = np.zeros((self.n, nw))  # motor torque each wheel delivered (estimate)
            self.expected_nm = np.zeros((self.n, nw))  # what it should have delivered over the same period
            self._t = np.full(self.n, np.nan)
            self._w = np.zeros((self.n, 3))
            self._O = np.zeros((self.n, nw))
            self._u_exp = np.zeros((self.n, nw))
            self._have_prev = np.zeros(self.n, bool)
            self._pending = (self._t.copy(), self._w.copy(), self._O.copy())
            return
        self.suspect_since[index] = np.nan
        self.failed[index] = False
        self.saturated[index] = False
        self.last_residual_nm[index] = 0.0
        self.delivered_nm[index] = 0.0
        self.expected_nm[index] = 0.0
        self._have_prev[index] = False

    @property
    def has_estimates(self) -> bool:
        """Whether :meth:`update` has estimated delivered torques yet (``delivered_nm``, ``expected_nm``)."""
        return bool(self._have_prev.any())

    def expected_torque(self, u_cmd: np.ndarray, Omega: np.ndarray) -> np.ndarray:
        """Torque the wheel should deliver for ``u_cmd`` (n, n_wheels) given its deadband and speed limit."""
        out = np.empty(np.shape(Omega))
        _expected_torque(np.asarray(u_cmd, float).reshape(out.shape), Omega, self.min_torque_nm,
                         self.max_speed_rads, out)
        return out

    def update(self, t_s, omega_BN_B: np.ndarray, Omega: np.ndarray) -> list[tuple[int, int]]:
        """Process new measurements; returns ``(spacecraft, wheel)`` pairs newly declared failed."""
        omega = np.asarray(omega_BN_B, float).reshape(self.n, 3)
        Om = np.asarray(Omega, float).reshape(self.n, -1)
        t = np.full(self.n, t_s, float) if np.ndim(t_s) == 0 else np.asarray(t_s, float)
        due = np.zeros(self.failed.shape, np.bool_)
        if self._have_prev.any():
            _fdir_update(t, omega, Om, self._t, self._w, self._O, self._u_exp, self._have_prev, self.gs_B,
                         self.js_kgm2, self.coulomb_nm, self.viscous_nms, self.max_speed_rads, self.threshold_nm,
                         self.relative, self.persistence_s, self.suspect_since, self.failed, self.saturated,
                         self.last_residual_nm, self.delivered_nm, due)
            self.expected_nm[self._have_prev] = self._u_exp[self._have_prev]
        self._pending = (t.copy(), omega.copy(), Om.copy())
        if not due.any():
            return []
        return [(int(i), int(j)) for i, j in zip(*np.nonzero(due), strict=True)]

    def restart(self, index, t_s, omega_BN_B: np.ndarray, Omega: np.ndarray) -> None:
        """Start over for the spacecraft in ``index`` (a new episode) from this measurement."""
        self.reset(index)
        t, w, O = self._pending
        t[index], w[index], O[index] = t_s, omega_BN_B, Omega

    def commanded(self, u_cmd: np.ndarray) -> None:
        """Record the commands issued after the last :meth:`update` (held until the next measurement)."""
        t, w, O = self._pending
        self._t, self._w, self._O = t, w, O
        self._u_exp = self.expected_torque(u_cmd, O)
        self._have_prev[:] = True


@njit(cache=True)
def _fdir_update(t, omega, Om, t0, w0, O0, u_exp, have_prev, gs, js, coulomb, viscous, max_speed, threshold,
                 relative, persistence, suspect_since, failed, saturated, residual, delivered, due):
    """The residual test and persistence logic of :class:`WheelFaultDetector`, per spacecraft and wheel."""
    n, nw = Om.shape
    for i in range(n):
        if not have_prev[i]:
            continue
        T = t[i] - t0[i]
        for j in range(nw):
            dw = gs[j, 0] * (omega[i, 0] - w0[i, 0]) + gs[j, 1] * (omega[i, 1] - w0[i, 1]) \
                + gs[j, 2] * (omega[i, 2] - w0[i, 2])
            u_est = js[j] * ((Om[i, j] - O0[i, j]) + dw) / T
            O_mid = 0.5 * (Om[i, j] + O0[i, j])
            sgn = (O_mid > 0.0) - (O_mid < 0.0)
            friction = -(coulomb[j] * sgn + viscous[j] * O_mid)
            if coulomb[j] > 0 and min(abs(Om[i, j]), abs(O0[i, j])) < coulomb[j] * T / js[j]:
                # possibly held at rest by static friction for part of the period: any friction within +-coulomb,
                # the closest to the residual
                friction = -viscous[j] * O_mid + min(max(u_est - u_exp[i, j] + viscous[j] * O_mid, -coulomb[j]),
                                                     coulomb[j])
            res = abs(u_est - u_exp[i, j] - friction)
            residual[i, j] = res
            delivered[i, j] = u_est - friction
            crossing = coulomb[j] > 0 and np.sign(Om[i, j]) != np.sign(O0[i, j])
            # at the speed limit by the period's end with the expected torque pushing it further: the limit, not a
            # fault, stopped the torque (the kernel zeroes a torque that would push |Omega| past the limit)
            saturated[i, j] = abs(Om[i, j]) >= max_speed[j] * (1.0 - 1e-9) and Om[i, j] * u_exp[i, j] > 0.0
            if saturated[i, j]:
                suspect_since[i, j] = np.nan
            if failed[i, j] or crossing or saturated[i, j]:
                continue
            if res <= threshold + relative * abs(u_exp[i, j]):
                suspect_since[i, j] = np.nan
                continue
            if np.isnan(suspect_since[i, j]):
                suspect_since[i, j] = t0[i]
            if t[i] - suspect_since[i, j] >= persistence - 1e-9:
                failed[i, j] = True
                due[i, j] = True


@njit(cache=True)
def _expected_torque(u_cmd, Omega, min_torque, max_speed, out):
    for i in range(Omega.shape[0]):
        for j in range(Omega.shape[1]):
            u = u_cmd[i, j] if abs(u_cmd[i, j]) >= min_torque[j] else 0.0
            blocked = abs(Omega[i, j]) >= max_speed[j] and Omega[i, j] * u >= 0.0
            out[i, j] = 0.0 if blocked else u
