"""The flight software between a policy and the wheels: what turns a normalised action into wheel torque
commands, the same in the training envs (:class:`~attitude_rl.envs.task.AttitudeTask`) and in flight
(:class:`~attitude_rl.policy.flight.PolicyController`).

Three modes (``env.action_mode`` and ``env.residual_base``):

- ``direct`` (the paper's MDP): the action is the wheel torques.
- ``residual`` over ``pd``: the fault-unaware PD of the paper's baseline
  (:class:`~attitude_rl.control.fault_unaware_pd.FaultUnawarePd`: Basilisk
  ``mrpFeedback`` without integral + ``rwMotorTorque`` over the nominal wheels) plus ``residual_scale`` x the
  mapped action, all as fractions of the torque limit (the layer owns this base).
- ``residual`` over ``pid-fdir`` (flight mode): the strongest classical controller
  (:class:`~attitude_rl.control.classical.PIDController`: gated integral, FDIR, fault accommodation), whose
  torques the caller computes (it also owns that controller's FDIR), plus ``residual_scale`` x the mapped action x
  the limit on the wheels that controller uses, optionally scheduled on the measured pointing error
  (``residual_gate_deg``: none below the first angle, all above the second). A zero residual is ``pid-fdir``
  exactly, to the last bit.
"""

from __future__ import annotations

import numpy as np

from attitude_rl.control.fault_unaware_pd import FaultUnawarePd
from attitude_rl.control.null_space import NullSpaceDamping, add_within_limits
from attitude_rl.control.redistribution import (
    apply_backup_handover,
    apply_redistribution,
    handover_matrix,
    redistribution_weights,
)
from attitude_rl.control.torque_observer import TorqueResidualObserver
from attitude_rl.dynamics.mrp import error_angle_deg

RESIDUAL_BASES = ("pd", "pid-fdir")


def pid_base(sc, scenarios):
    """The ``pid-fdir`` controller under a flight-mode policy's residual (for the spacecraft of ``scenarios``),
    None for any other action mode."""
    if not (sc.env.action_mode == "residual" and sc.env.residual_base == "pid-fdir"):
        return None
    from attitude_rl.control.classical import PIDController

    return PIDController(scenarios, "fdir")


class ActionLayer:
    """Normalised actions -> the action map (``linear``: the paper's, or ``cubic``: the odd power
    ``sign(a) |a|^p``, ``p = action_map_exponent``: 3 on the paper vehicle, fine torque resolution near zero) ->
    the residual over the base (see the module docstring) -> eq. 7 redistribution (if on, from the FDIR flags; a
    switched-in backup carries the flagged wheel's torque, ``backup_handover``) ->
    torques ``a * max_torque_nm`` (direct: ``a * torque_authority * max_torque_nm``, plus the disturbance
    rejection's feedforward if ``env.disturbance_rejection_s`` is set, :mod:`attitude_rl.control.torque_observer`)
    -> plus null-motion damping
    (Basilisk ``rwNullSpace``, :mod:`attitude_rl.control.null_space`, if ``null_space_gain_nms > 0``) over the
    wheels in use -> clipped to the torque limits. Over ``pid-fdir`` the damping is scaled down as one vector
    until every wheel is within its limit (:func:`~attitude_rl.control.null_space.add_within_limits`, as the
    base's own damping is): the body torque of base and residual is kept. Under a direct action the sum is
    clipped wheel by wheel, the layer the shipped direct policies trained with (where the damping alone passes a
    wheel's limit this loses body torque: docs/envs.md, "Null-space damping").

    :param residual_base: ``None`` (direct), ``"pd"`` or ``"pid-fdir"``; :param pd_base: the ``pd`` base
        (:meth:`from_scenario` builds it).
    :returns of :meth:`__call__`: ``(a, u_nm)``: what the agent is credited with (float32; its effort and
        action-rate costs, its ``previous_action``): the applied torques as fractions of the limit, or over
        ``pid-fdir`` its own mapped residual on the wheels in use (the cost of departing from ``pid-fdir``); and
        the wheel torque commands.
    """

    def __init__(self, gs_B, max_torque_nm, backup: list[int], redistribution: bool, null_space_gain_nms: float,
                 action_map: str = "linear", residual_base: str | None = None, residual_scale: float = 0.25,
                 residual_gate_deg: tuple[float, float] | None = None, pd_base: FaultUnawarePd | None = None,
                 action_map_exponent: float = 3.0, torque_authority: float = 1.0,
                 observer: TorqueResidualObserver | None = None, backup_handover: str = "failed_torque"):
        self.max_torque_nm = np.asarray(max_torque_nm, float)
        if not 0.0 < torque_authority <= 1.0:
            raise ValueError(f"torque_authority {torque_authority:g} is outside (0, 1]")
        if residual_base is not None and torque_authority != 1.0:
            raise ValueError("torque_authority applies to direct actions; a residual's base has the full limit")
        # the torque a full direct action commands on each wheel
        self.action_torque_nm = self.max_torque_nm * float(torque_authority)
        self.gs_B = np.asarray(gs_B, float)
        self.backup = list(backup)
        self.redistribution = redistribution
        if backup_handover not in ("failed_torque", "own_action"):
            raise ValueError(f"unknown backup_handover {backup_handover!r}; allowed: failed_torque, own_action")
        # eq. 7 with a switched-in backup carrying the flagged wheel's torque (control/redistribution.py)
        self.handover = redistribution and backup_handover == "failed_torque" and bool(self.backup)
        if action_map not in ("linear", "cubic"):
            raise ValueError(f"unknown action_map {action_map!r}; allowed: linear, cubic")
        if residual_base is not None and residual_base not in RESIDUAL_BASES:
            raise ValueError(f"unknown residual_base {residual_base!r}; allowed: {', '.join(RESIDUAL_BASES)}")
        if residual_base == "pd" and pd_base is None:
            raise ValueError("residual_base pd needs its pd_base (ActionLayer.from_scenario builds it)")
        if residual_base == "pid-fdir" and redistribution:
            raise ValueError("residual_base pid-fdir allocates over the wheels its FDIR keeps: redistribution "
                             "(eq. 7) must be off")
        self.cubic = action_map == "cubic"
        self.exponent = float(action_map_exponent)
        if self.cubic and not 1.0 <= self.exponent <= 9.0:
            raise ValueError(f"action_map_exponent {self.exponent:g} is outside [1, 9]")
        n = len(self.max_torque_nm)
        self.nominal = np.ones(n, bool)
        self.nominal[self.backup] = False
        self.null = NullSpaceDamping(gs_B, null_space_gain_nms) if null_space_gain_nms > 0 else None
        self.residual_base, self.residual_scale = residual_base, float(residual_scale)
        self.gate = None if residual_gate_deg is None else (float(residual_gate_deg[0]), float(residual_gate_deg[1]))
        self.pd = pd_base
        if observer is not None and residual_base is not None:
            raise ValueError("disturbance rejection applies to direct actions; a residual's base is the loop")
        self.observer = observer  # disturbance rejection under a direct policy (None: off)

    @classmethod
    def from_scenario(cls, sc) -> ActionLayer:
        """The layer of scenario ``sc``'s ``env`` settings (the one construction of the envs and of flight)."""
        from attitude_rl.config.scenario import ensure_derived

        sc = ensure_derived(sc)
        w, env = sc.wheels, sc.env
        base = env.residual_base if env.action_mode == "residual" else None
        return cls(w.gs_B, w.per_wheel("max_torque_nm"), list(w.backup), env.redistribution, env.null_space_gain_nms,
                   env.action_map, residual_base=base, residual_scale=env.residual_scale,
                   residual_gate_deg=env.residual_gate_deg, pd_base=FaultUnawarePd(sc) if base == "pd" else None,
                   action_map_exponent=3.0 if env.action_map_exponent is None else env.action_map_exponent,
                   torque_authority=1.0 if env.torque_authority is None else env.torque_authority,
                   observer=None if env.disturbance_rejection_s is None else TorqueResidualObserver(
                       sc.spacecraft.inertia_kgm2, w.gs_B, w.per_wheel("js_kgm2"), sc.simulation.control_period_s,
                       env.disturbance_rejection_s),
                   backup_handover=env.backup_handover)

    def reset_rows(self, rows=slice(None)) -> None:
        """New episodes for spacecraft ``rows``: the disturbance observer (if on) forgets their history."""
        if self.observer is not None:
            self.observer.reset_rows(rows)

    def mapped(self, a: np.ndarray) -> np.ndarray:
        """The action map of clipped normalised actions ``a``: torque fractions (float32)."""
        if not self.cubic:
            return a
        if self.exponent == 3.0:
            return a * a * a
        return (np.sign(a) * np.abs(a) ** np.float32(self.exponent)).astype(np.float32)

    def unmapped(self, f: np.ndarray) -> np.ndarray:
        """The inverse of :meth:`mapped`: the normalised action that commands torque fractions ``f`` (in [-1, 1])."""
        if not self.cubic:
            return f
        if self.exponent == 3.0:
            return np.cbrt(f)
        return np.sign(f) * np.abs(f) ** (1.0 / self.exponent)

    def __call__(self, action: np.ndarray, failed: np.ndarray, Omega: np.ndarray, sigma_BR=None, omega_BN_B=None,
                 t_s: float = 0.0, pid_u_nm=None, pid_active=None):
        """:param sigma_BR, omega_BN_B, t_s: the measured attitude error and rate (rows) at time ``t_s``, for the
        ``pd`` base and for ``residual_gate_deg``; :param pid_u_nm: the ``pid-fdir`` base's wheel torques (n,
        n_wheels); :param pid_active: the wheels it uses (n, n_wheels), where the residual goes."""
        a = self.mapped(np.clip(np.asarray(action, np.float32), -1.0, 1.0))
        if self.observer is not None:
            self.observer.update(omega_BN_B, Omega)
        if self.residual_base == "pid-fdir":
            active = np.asarray(pid_active, bool)
            a = np.where(active, a, np.float32(0.0))
            if self.gate is not None:
                lo, hi = self.gate
                g = np.clip((error_angle_deg(sigma_BR) - lo) / (hi - lo), 0.0, 1.0).astype(np.float32)
                a = a * g.reshape(-1, 1)
            u = np.asarray(pid_u_nm, float) + self.residual_scale * a * self.max_torque_nm
            u = np.clip(u, -self.max_torque_nm, self.max_torque_nm)
            if self.null is not None:  # as the base's own: within the limits, the body torque kept
                u = add_within_limits(u, self.null.torque(Omega, active), self.max_torque_nm)
            return a, u
        if self.residual_base == "pd":
            a_pd = (self.pd.torque(t_s, sigma_BR, omega_BN_B) / self.max_torque_nm).astype(np.float32)
            a = np.clip(a_pd + np.float32(self.residual_scale) * a, -1.0, 1.0)
        if self.redistribution:
            lam = redistribution_weights(failed, self.backup, self.gs_B)
            if self.handover:
                a = apply_backup_handover(a, np.atleast_2d(failed), lam, self.backup, self.gs_B, self.max_torque_nm)
            else:
                a = apply_redistribution(a, lam)
            active = lam > 0
        else:  # a fault-unaware policy: the layer keeps using every nominal wheel, and no backup (no FDIR
            active = np.broadcast_to(self.nominal, a.shape)  # switches one in: it stays idle, as under pd)
            if not self.nominal.all():
                a = np.where(active, a, np.float32(0.0))
        u = a * self.action_torque_nm
        if self.observer is not None:  # flight software's, not the agent's: not in what it is credited with
            u = np.clip(u + self.observer.feedforward(active), -self.max_torque_nm, self.max_torque_nm)
        if self.null is not None:
            u = np.clip(u + self.null.torque(Omega, active), -self.max_torque_nm, self.max_torque_nm)
        if self.observer is not None:
            self.observer.commanded(u)
        return a, u

    def redistribution_inverse(self, target: np.ndarray, failed: np.ndarray) -> np.ndarray:
        """The mapped actions (rows, before eq. 7) that eq. 7 (with the hand-over) takes to the applied fractions
        ``target`` (rows), as near as the wheels in use allow: lambda divided out, or ``pinv(R) target`` where a
        backup carries a flagged wheel's torque. ``target`` on wheels out of use is ignored."""
        failed = np.atleast_2d(np.asarray(failed, bool))
        lam = redistribution_weights(failed, self.backup, self.gs_B)
        a = np.where(lam > 0, target / np.where(lam > 0, lam, 1.0), 0.0)
        if self.handover:
            for i in range(len(a)):
                R = handover_matrix(failed[i], self.backup, self.gs_B, self.max_torque_nm)
                if R is not None:
                    a[i] = np.linalg.pinv(R) @ np.where(lam[i] > 0, target[i], 0.0)
        return np.clip(a, -1.0, 1.0)
