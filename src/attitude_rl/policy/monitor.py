"""Runtime assurance for a flight-mode residual: the learned part is switched off when it oscillates.

A Simplex-style monitor (the verified controller, ``pid-fdir``, is always computed; the learned residual over it is
an addition the monitor may withdraw). Its signal is the residual's own action rate: the mean over the wheels of
``|a_k - a_(k-1)|`` of the applied (gated) residual ``a`` (fractions of its +-scale), averaged over ``time_s``
(first-order filter, one update per control step). Above ``max_action_rate`` it trips: the residual is zero and
``pid-fdir`` flies alone. It re-arms when the measured pointing error is back below ``rearm_deg`` (by default the
residual gate's lower angle, where the gate gives no residual anyway, so re-arming adds no step).

Why: a residual trained on 200-s episodes meets a stuck wheel's torque only briefly and never its saturation
(its torque stops ~70 s after the fault); there seeds swing the wheel torques in a cycle that ``pid-fdir`` alone
damps in seconds (docs/policies.md, "Flight mode"). The monitor is flight software around the policy: the policy was not
trained with it, and while it is armed the residual is exactly the policy's.
"""

from __future__ import annotations

import numpy as np


class ResidualMonitor:
    """:param n: spacecraft; :param max_action_rate: trip level of the filtered action rate (per control step);
    :param time_s: the filter's time constant; :param control_period_s: the step; :param rearm_deg: re-arm below
    this measured error."""

    def __init__(self, n: int, max_action_rate: float, time_s: float, control_period_s: float, rearm_deg: float):
        self.n = n
        self.max_action_rate = float(max_action_rate)
        self.gain = min(float(control_period_s) / float(time_s), 1.0)
        self.rearm_deg = float(rearm_deg)
        self.reset()

    def reset(self) -> None:
        self.level = np.zeros(self.n)
        self.tripped = np.zeros(self.n, bool)
        self._prev: np.ndarray | None = None
        self.trips: list[list[float]] = [[] for _ in range(self.n)]  # times each spacecraft's monitor tripped

    @property
    def enabled(self) -> np.ndarray:
        """(n,) True where the residual may act."""
        return ~self.tripped

    def update(self, t_s: float, a: np.ndarray, error_deg: np.ndarray) -> None:
        """After a step: ``a`` (n, n_wheels) the applied residual, ``error_deg`` (n,) the measured error."""
        a = np.asarray(a, float)
        rate = np.zeros(self.n) if self._prev is None else np.mean(np.abs(a - self._prev), axis=1)
        self._prev = a.copy()
        self.level += self.gain * (rate - self.level)
        new = ~self.tripped & (self.level > self.max_action_rate)
        for k in np.flatnonzero(new):
            self.trips[k].append(float(t_s))
        self.tripped |= new
        rearm = self.tripped & (np.asarray(error_deg, float) < self.rearm_deg)
        self.tripped &= ~rearm
        self.level[rearm] = 0.0


def residual_monitor(sc, cfg, n: int):
    """The flight-mode residual's :class:`ResidualMonitor` for ``n``
    spacecraft (``cfg``: the scenario's ``controller.residual_monitor``), None if it has no trip level."""
    if cfg.max_action_rate is None:
        return None
    gate = sc.env.residual_gate_deg
    rearm = cfg.rearm_deg if cfg.rearm_deg is not None else (gate[0] if gate is not None else 0.0)
    return ResidualMonitor(n, cfg.max_action_rate, cfg.time_s, sc.simulation.control_period_s, rearm)
