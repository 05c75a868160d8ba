"""Whether a fault leaves the wheels enough momentum headroom to keep pointing: a check made at the fault time,
independent of any controller (docs/metrics.md, "Momentum budget").

The spacecraft's angular momentum ``H_N`` at the fault (hub plus wheels) is conserved over the minutes that
follow (the disturbance and the torque bars change it by ~1e-6 N m s per second, a stuck wheel's motor torque
does not change it at all: it moves momentum between that wheel and the rest). Once the spacecraft points at its
final target with the body at rest, the wheels must hold ``H_B = [BR] H_N``. The faulty wheel ends at a speed
the controller cannot choose: a stuck torque drives it to its speed limit (where Basilisk's speed limit stops
it), an unresponsive wheel coasts at its speed, a friction fault brakes it to rest (it is retired), a degraded
wheel stays usable. The other wheels must hold the rest; with three left the speeds are unique, with more the
minimum-norm ones are used (a sufficient test). ``margin = 1 - max_j |Omega_j| / Omega_max_j``: negative is
infeasible by physics, whatever the controller.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from attitude_rl.config.scenario import FaultConfig, Scenario
from attitude_rl.dynamics.mrp import mrp_to_dcm
from attitude_rl.units import RPM


@dataclass(frozen=True)
class MomentumBudget:
    feasible: bool
    margin: float  # 1 - the largest speed the others must hold over their limit


def momentum_budget(sc: Scenario, tr, fault: FaultConfig) -> MomentumBudget:
    """The check above for ``fault`` of scenario ``sc`` on the logged trajectory ``tr`` (its state at the last
    logged time at or before the fault, its final target)."""
    w = sc.wheels
    gs, js = w.gs_B, w.per_wheel("js_kgm2")
    omax = w.per_wheel("max_speed_rpm") * RPM
    k = int(np.searchsorted(tr.t_s, fault.start_s + 1e-9) - 1)
    k = max(k, 0)
    inertia = np.asarray(sc.spacecraft.inertia_kgm2, float)
    omega_BN_B = tr.omega_BR_B[k]  # the targets are inertial (re-targets are steps): omega_RN = 0
    H_B = inertia @ omega_BN_B + gs.T @ (js * tr.Omega[k])
    H_N = mrp_to_dcm(tr.sigma_BN[k]).T @ H_B
    H_final_B = mrp_to_dcm(tr.sigma_RN[-1]) @ H_N
    f = fault.wheel
    use = np.ones(len(js), bool)
    if fault.kind != "degraded":
        use[f] = False
        end_speed = {"stuck_torque": np.sign(fault.torque_nm or 0.0) * omax[f], "unresponsive": tr.Omega[k, f],
                     "friction": 0.0}[fault.kind]
        H_final_B = H_final_B - js[f] * end_speed * gs[f]
    G = gs[use].T * js[use]  # (3, n_used): speeds -> momentum in B
    if np.linalg.matrix_rank(G, tol=1e-9) < 3:
        return MomentumBudget(False, float("-inf"))
    speeds = np.linalg.pinv(G) @ H_final_B
    margin = float(1.0 - np.max(np.abs(speeds) / omax[use]))
    return MomentumBudget(margin >= -1e-9, margin)  # at the limit exactly (the pyramid's own case): feasible
