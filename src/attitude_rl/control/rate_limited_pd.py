"""The rate-limited PD: the scenario's PD with its slew rate bounded, as an action of an RL task (the reference of
``check-task`` and the guide of ``training.guide``). Flight software: it reads only what the task's flight software
sees (measured attitude error and rate, FDIR flags)."""

from __future__ import annotations

import numpy as np

from attitude_rl.config.scenario import Scenario
from attitude_rl.control.guidance import TrackingError


class RateLimitedPd:
    """The scenario's PD with the proportional term saturated, ``|sigma| <= P w_max / K``, so that its eigenaxis
    slews settle at ``w_max`` (``max_rate_deg_s``), allocated by the minimum-norm law over the wheels the task's
    FDIR believes available (as ``pd-fdir``), as an action of the task: the normalised torques through the inverse
    of the task's action layer (eq. 7's weights, the action map; over a residual base, the residual that takes the
    base's torques to these, within its authority)."""

    def __init__(self, scenario: Scenario, max_rate_deg_s: float):
        from attitude_rl.control.allocation import Allocator
        from attitude_rl.control.fault_unaware_pd import FaultUnawarePd

        self.pd = FaultUnawarePd(scenario)
        self.sigma_max = self.pd.law.P * np.radians(max_rate_deg_s) / self.pd.law.K
        w = scenario.wheels
        self.allocator = Allocator(w.gs_B, self.pd.max_torque_nm)
        self.backup = list(w.backup)
        self._matrices: dict = {}

    def _allocation(self, available: np.ndarray) -> np.ndarray:
        key = available.tobytes()
        if key not in self._matrices:
            self._matrices[key] = self.allocator.minimum_norm_matrix(available)
        return self._matrices[key]

    def __call__(self, k: int, venv) -> np.ndarray:
        from attitude_rl.control.classical import active_wheels

        task = venv.task
        m = task.measurement
        sigma = np.atleast_2d(task.measured_sigma_BR)
        norm = np.linalg.norm(sigma, axis=1, keepdims=True)
        sigma = sigma * np.minimum(1.0, self.sigma_max / np.maximum(norm, 1e-300))
        zero = np.zeros_like(sigma)
        Lr = self.pd.law.torque(m.t_s, TrackingError(sigma, np.atleast_2d(m.omega_BN_B), zero, zero),
                                np.atleast_2d(m.omega_BN_B), None, None)
        failed = np.atleast_2d(task.fsw_failed)
        u = np.empty(failed.shape)
        for i in range(failed.shape[0]):
            available = np.asarray(active_wheels(failed[i], self.backup), bool)
            u[i] = self._allocation(available) @ Lr[i]
        return task_action(u, task)


def task_action(u: np.ndarray, task) -> np.ndarray:
    """Wheel torques ``u`` (rows) as the normalised action of ``task`` that commands them: through the inverse of
    its action layer (a direct action in fractions of its torque authority, eq. 7's weights divided out, the action
    map inverted; over a residual base, the residual that takes the base's torques to ``u``, within its authority)."""
    layer = task.action_layer
    m = task.measurement
    a = np.clip(u / layer.action_torque_nm, -1.0, 1.0)  # a direct action commands its authority
    if layer.residual_base is not None:
        if layer.residual_base == "pd":
            base = layer.pd.torque(m.t_s, task.measured_sigma_BR, m.omega_BN_B) / layer.max_torque_nm
        else:
            base = task.base_torque_nm / layer.max_torque_nm
        a = np.clip((a - base) / layer.residual_scale, -1.0, 1.0)
    elif layer.redistribution:  # eq. 7 (lambda, or the backup's hand-over) inverted on the wheels in use
        a = layer.redistribution_inverse(a, task.fsw_failed)
    return layer.unmapped(a)


class FaultUnawarePdActions:
    """The scenario's fault-unaware PD (``pd``: its nominal wheels, whatever FDIR says) as an action of a direct
    task: its torques through the inverse of the task's action layer (:func:`task_action`), so that the task
    credits and charges them as it would a direct policy commanding them (clipped to the task's authority)."""

    def __init__(self, scenario: Scenario):
        from attitude_rl.control.fault_unaware_pd import FaultUnawarePd

        self.pd = FaultUnawarePd(scenario)

    def __call__(self, k: int, venv) -> np.ndarray:
        task = venv.task
        m = task.measurement
        u = self.pd.torque(m.t_s, np.atleast_2d(task.measured_sigma_BR), np.atleast_2d(m.omega_BN_B))
        return task_action(u, task)
