"""Whether a fault leaves the wheels enough momentum headroom to keep pointing: a check made at the fault time,
independent of the attitude controller (docs/metrics.md, "Momentum budget").

From the logged state at the fault, the spacecraft's angular momentum is followed to the end of the run with the
body held at its final target (the best any attitude controller can do) and only what the physics allows:

- the external torques: the constant disturbance (known in body axes) and, on a spacecraft with torque bars, the
  flight software's momentum management (``mtbMomentumManagement`` on the field along the orbit: what the bars
  can take out; gravity gradient, oscillating and ~1e-8 N m here, is neglected);
- the faulty wheel's speed, which no controller chooses: a stuck torque drives it to its speed limit (where the
  limit stops it), an unresponsive wheel coasts at its speed, a friction fault is braked to rest (it is
  retired), a degraded wheel stays in use.

The other wheels must hold the rest at every step (10 s): with three, the speeds are unique; with more, the
minimum-norm ones (a sufficient test). ``margin = 1 - max_t max_j |Omega_j| / Omega_max_j``: negative is
infeasible by physics, whatever the attitude controller does.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from attitude_rl.config.scenario import FaultConfig, Scenario
from attitude_rl.control.momentum_management import MtbMomentumManagement
from attitude_rl.dynamics.mrp import mrp_to_dcm
from attitude_rl.dynamics.orbit import position_at
from attitude_rl.dynamics.plant import PlantParams, centered_dipole_N
from attitude_rl.units import RPM

STEP_S = 10.0


@dataclass(frozen=True)
class MomentumBudget:
    feasible: bool
    margin: float  # 1 - the largest speed the others must hold over their limit


def momentum_budget(sc: Scenario, tr, fault: FaultConfig, step_s: float = STEP_S) -> MomentumBudget:
    """The check above for ``fault`` of scenario ``sc`` on the logged trajectory ``tr`` (its state at the last
    logged time at or before the fault, its final target and end time)."""
    w = sc.wheels
    gs, js = w.gs_B, w.per_wheel("js_kgm2")
    omax = w.per_wheel("max_speed_rpm") * RPM
    k = max(int(np.searchsorted(tr.t_s, fault.start_s + 1e-9) - 1), 0)
    inertia = np.asarray(sc.spacecraft.inertia_kgm2, float)
    omega_BN_B = tr.omega_BR_B[k]  # the targets are inertial (re-targets are steps): omega_RN = 0
    H_N = mrp_to_dcm(tr.sigma_BN[k]).T @ (inertia @ omega_BN_B + gs.T @ (js * tr.Omega[k]))
    BR = mrp_to_dcm(tr.sigma_RN[-1])
    H_B = BR @ H_N  # body at its final target from the fault on
    L_B = np.asarray(sc.disturbances.constant_torque_nm, float)
    f = fault.wheel
    use = np.ones(len(js), bool)
    if fault.kind != "degraded":
        use[f] = False
    G_pinv = np.linalg.pinv(gs[use].T * js[use])  # body momentum -> the used wheels' speeds (min-norm)
    if np.linalg.matrix_rank(gs[use], tol=1e-9) < 3:
        return MomentumBudget(False, float("-inf"))
    mm = MtbMomentumManagement.from_scenario(sc)
    params = PlantParams.from_scenario(sc)
    t, t_end, worst = fault.start_s, max(float(tr.t_s[-1]), fault.start_s), 0.0
    Omega_f0 = float(tr.Omega[k, f])
    while True:
        Omega_f = _faulty_speed(fault, Omega_f0, t - fault.start_s, js[f], omax[f])
        h_rest = H_B - js[f] * Omega_f * gs[f] if not use[f] else H_B
        speeds = G_pinv @ h_rest
        worst = max(worst, float(np.max(np.abs(speeds) / omax[use])))
        if t >= t_end - 1e-9:
            break
        dt = min(step_s, t_end - t)
        tau = L_B.copy()
        if mm is not None:  # the bars' torque as the flight software's law would command them now
            Omega = np.zeros(len(js))
            Omega[use] = speeds
            B_B = BR @ centered_dipole_N(position_at(sc.orbit, t), params.field_dipole_T, params.field_radius_m)
            _, mu = mm.command(B_B[None], Omega[None], use[None])
            tau = tau + np.cross(mu[0] @ mm.gt_B, B_B)
        H_B = H_B + tau * dt
        t += dt
    margin = 1.0 - worst
    return MomentumBudget(margin >= -1e-9, margin)  # at the limit exactly (the pyramid's own case): feasible


def _faulty_speed(fault: FaultConfig, Omega0: float, dt_s: float, js: float, omax: float) -> float:
    """The faulty wheel's speed ``dt_s`` after the fault: no controller chooses it."""
    if fault.kind == "stuck_torque":
        return float(np.clip(Omega0 + fault.torque_nm / js * dt_s, -omax, omax))
    if fault.kind == "unresponsive":
        return Omega0
    return 0.0  # friction: braked to rest and retired (degraded: not called, the wheel stays in use)
