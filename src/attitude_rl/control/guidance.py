"""Attitude guidance: the reference frame R and the tracking errors (Basilisk ``inertial3D`` +
``attTrackingError``), with a piecewise-constant schedule of inertial re-targets."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from attitude_rl.dynamics.mrp import mrp_sub_rows


@dataclass(frozen=True)
class TrackingError:
    sigma_BR: np.ndarray
    omega_BR_B: np.ndarray
    omega_RN_B: np.ndarray
    domega_RN_B: np.ndarray


class InertialGuidance:
    """Inertially fixed reference ``sigma_RN``, switched to a new one at each scheduled time."""

    def __init__(self, sigma_RN, schedule: list[tuple[float, np.ndarray]] | None = None):
        self._schedule = sorted([(0.0, np.asarray(sigma_RN, float))] + [(t, np.asarray(s, float))
                                                                         for t, s in (schedule or [])],
                                key=lambda e: e[0])

    @classmethod
    def from_scenario(cls, sc) -> InertialGuidance:
        return cls(sc.target.sigma_RN, [(r.t_s, r.sigma_RN) for r in sc.target.schedule])

    def sigma_RN(self, t_s: float) -> np.ndarray:
        current = self._schedule[0][1]
        for t, s in self._schedule:
            if t <= t_s + 1e-9:
                current = s
        return current

    def error(self, t_s: float, sigma_BN: np.ndarray, omega_BN_B: np.ndarray) -> TrackingError:
        """Tracking errors of one spacecraft (vectors (3,)) or of a batch (rows (n, 3)), same shape out
        (:meth:`BatchGuidance.error` with this schedule for every row)."""
        s = np.asarray(sigma_BN, float)
        e = BatchGuidance([self] * len(np.atleast_2d(s))).error(t_s, s, omega_BN_B)
        if s.ndim > 1:
            return e
        return TrackingError(sigma_BR=e.sigma_BR[0], omega_BR_B=e.omega_BR_B[0], omega_RN_B=e.omega_RN_B[0],
                             domega_RN_B=e.domega_RN_B[0])


class BatchGuidance:
    """One :class:`InertialGuidance` per spacecraft of a batch (each with its own re-target schedule); the same
    interface with rows (n, 3)."""

    def __init__(self, guidances: list[InertialGuidance]):
        self.guidances = list(guidances)
        first = self.guidances[0]._schedule
        self._shared = all(len(g._schedule) == len(first) and all(
            ta == tb and np.array_equal(sa, sb) for (ta, sa), (tb, sb) in zip(g._schedule, first, strict=True))
            for g in self.guidances)

    @classmethod
    def from_scenarios(cls, scs) -> BatchGuidance:
        return cls([InertialGuidance.from_scenario(s) for s in scs])

    def sigma_RN(self, t_s: float) -> np.ndarray:
        """Reference attitudes at ``t_s``, rows (n, 3)."""
        if self._shared:
            return np.broadcast_to(self.guidances[0].sigma_RN(t_s), (len(self.guidances), 3))
        return np.stack([g.sigma_RN(t_s) for g in self.guidances])

    def error(self, t_s: float, sigma_BN: np.ndarray, omega_BN_B: np.ndarray) -> TrackingError:
        s = np.ascontiguousarray(np.atleast_2d(np.asarray(sigma_BN, float)))
        out = np.empty_like(s)
        mrp_sub_rows(s, np.ascontiguousarray(self.sigma_RN(t_s)), out)
        zero = np.zeros(s.shape)
        return TrackingError(sigma_BR=out, omega_BR_B=np.atleast_2d(np.asarray(omega_BN_B, float)).copy(),
                             omega_RN_B=zero, domega_RN_B=zero)
