"""Closed-loop classical controllers with a ``predict(obs)`` interface (SB3 style, returns ``(action, None)``).

- ``pd``: the paper's baseline: mrpFeedback + allocation over all non-backup wheels, always (fault-unaware).
- ``pd-fdir``: the same, with :class:`~attitude_rl.control.fdir.WheelFaultDetector` removing a wheel it
  finds failed and switching in a backup.
- ``pd-oracle``: told the truth: at each fault's start time the faulty wheel is removed (backup switched in);
  the upper bound for any fault-aware controller.

The action is the wheel motor torque command in N m, one per wheel.
"""

from __future__ import annotations

import numpy as np

from attitude_rl.config.scenario import Scenario
from attitude_rl.control.allocation import allocate
from attitude_rl.control.fdir import Detection, WheelFaultDetector
from attitude_rl.control.guidance import InertialGuidance
from attitude_rl.control.mrp_feedback import MrpFeedback
from attitude_rl.control.sensors import Measurement


class PDController:
    """MRP feedback PD + minimum-norm allocation with a fault-handling mode (``none``, ``fdir``, ``oracle``)."""

    def __init__(self, sc: Scenario, mode: str = "none"):
        if mode not in ("none", "fdir", "oracle"):
            raise ValueError(f"unknown fault-handling mode {mode!r}; allowed: none, fdir, oracle")
        w, c = sc.wheels, sc.controller
        self.mode = mode
        self.name = {"none": "pd", "fdir": "pd-fdir", "oracle": "pd-oracle"}[mode]
        self.gs_B = w.gs_B
        self.max_torque_nm = w.per_wheel("max_torque_nm")
        self.guidance = InertialGuidance.from_scenario(sc)
        self.law = MrpFeedback(c.K_nm, c.P_nms, sc.spacecraft.inertia_kgm2, self.gs_B, w.per_wheel("js_kgm2"),
                               Ki=c.Ki, integral_limit=c.integral_limit)
        self.backup_initial = list(w.backup)
        self.fdir = WheelFaultDetector.from_scenario(sc)
        # only the oracle is told the fault schedule
        self._oracle_faults = [(f.wheel, f.start_s, f.end_s) for f in sc.faults] if mode == "oracle" else []
        self.reset()

    def reset(self) -> None:
        n = len(self.gs_B)
        self.available = np.ones(n, bool)
        self.available[self.backup_initial] = False
        self.spares = list(self.backup_initial)
        self.detections: list[Detection] = []
        self.law.reset()
        self.fdir.reset()

    def _declare_failed(self, wheel: int, t_s: float) -> None:
        if not self.available[wheel] and wheel not in self.spares:
            return
        remaining = self.available.copy()
        remaining[wheel] = False
        if self.spares and self.spares[0] != wheel:
            remaining[self.spares[0]] = True
        if np.linalg.matrix_rank(self.gs_B[remaining], tol=1e-6) < 3:
            return  # dropping it would leave the remaining wheels unable to control 3 axes: keep using it
        self.available[wheel] = False
        if wheel in self.spares:
            self.spares.remove(wheel)
        backup = self.spares.pop(0) if self.spares else None
        if backup is not None:
            self.available[backup] = True
        self.detections.append(Detection(wheel=wheel, t_s=t_s, backup_activated=backup))

    def predict(self, obs: Measurement, state=None, episode_start=None, deterministic: bool = True):
        if self.mode == "fdir":
            for _, wheel in self.fdir.update(obs.t_s, obs.omega_BN_B, obs.Omega):
                self._declare_failed(wheel, obs.t_s)
        elif self.mode == "oracle":
            for wheel, start, end in self._oracle_faults:
                active = start <= obs.t_s + 1e-9 and (end is None or obs.t_s < end - 1e-9)
                if active and (self.available[wheel] or wheel in self.spares):
                    self._declare_failed(wheel, obs.t_s)
        err = self.guidance.error(obs.t_s, obs.sigma_BN, obs.omega_BN_B)
        Lr = self.law.torque(obs.t_s, err, obs.omega_BN_B, obs.Omega, self.available)
        u = allocate(Lr, self.gs_B, self.available, self.max_torque_nm)
        if self.mode == "fdir":
            self.fdir.commanded(u)
        return u, None


CONTROLLER_MODES = {"pd": "none", "pd-fdir": "fdir", "pd-oracle": "oracle"}


def make_controller(sc: Scenario, kind: str | None = None) -> PDController:
    """The classical controller named ``kind`` (default: the scenario's ``controller.kind``)."""
    kind = kind or sc.controller.kind
    if kind not in CONTROLLER_MODES:
        raise ValueError(f"unknown controller {kind!r}; allowed: {', '.join(CONTROLLER_MODES)}")
    return PDController(sc, CONTROLLER_MODES[kind])
