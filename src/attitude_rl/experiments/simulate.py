"""Run a scenario in closed loop: truth model + a controller with ``predict(obs)``."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from attitude_rl.config.scenario import Scenario
from attitude_rl.control.controllers import make_controller
from attitude_rl.control.guidance import InertialGuidance
from attitude_rl.control.sensors import SensorModel
from attitude_rl.dynamics.mrp import mrp_sub
from attitude_rl.dynamics.plant import SpacecraftPlant
from attitude_rl.experiments.trajectory import Trajectory


def run_closed_loop(sc: Scenario, controller=None, progress: Callable[[float], None] | None = None) -> Trajectory:
    """Simulate ``sc`` for ``simulation.duration_s`` with ``controller`` (default: the scenario's own kind).

    The controller is called every ``control_period_s`` with the measurement at that time; its command is
    held until the next call. The state is logged every ``log_period_s``.
    """
    sim = sc.simulation
    try:
        sim.check_size()  # also for a scenario changed in code (model_copy skips validation)
    except ValueError as exc:
        raise ValueError(f"{sc.name}: simulation: {exc}") from None
    if controller is None or isinstance(controller, str):
        controller = make_controller(sc, controller)
    kind = getattr(controller, "name", type(controller).__name__)
    if hasattr(controller, "reset"):
        controller.reset()
    plant = SpacecraftPlant.from_scenario(sc, n=1)
    sensors = SensorModel(sc.sensors)
    guidance = InertialGuidance.from_scenario(sc)
    n_ctrl, n_log = sim.steps(sim.control_period_s), sim.steps(sim.log_period_s)
    total = sim.steps(sim.duration_s)
    nw = plant.params.n_wheels
    rows = (total // n_log) + 1
    log = {k: np.zeros((rows, d)) for k, d in (("sigma_BR", 3), ("omega", 3), ("sigma_BN", 3), ("sigma_RN", 3),
                                               ("u_cmd", nw), ("u_app", nw), ("Omega", nw))}
    t_log = np.zeros(rows)
    u_cmd = np.zeros(nw)
    u_app = np.zeros(nw)
    k, r = 0, 0
    while True:
        if k % n_ctrl == 0:
            obs = sensors.measure(plant)
            u_cmd = np.asarray(controller.predict(obs)[0], float)
        if k % n_log == 0:
            t = plant.t_s
            sigma_BN = plant.sigma_BN[0]
            sigma_RN = guidance.sigma_RN(t)
            t_log[r] = t
            log["sigma_BR"][r] = mrp_sub(sigma_BN, sigma_RN)
            log["omega"][r] = plant.omega_BN_B[0]
            log["sigma_BN"][r], log["sigma_RN"][r] = sigma_BN, sigma_RN
            log["u_cmd"][r], log["u_app"][r], log["Omega"][r] = u_cmd, u_app, plant.Omega[0]
            r += 1
            if progress is not None:
                progress(t)
        if k >= total:
            break
        nxt = min((k // n_ctrl + 1) * n_ctrl, (k // n_log + 1) * n_log, total)
        plant.advance(u_cmd[None, :], n_sub=nxt - k)
        u_app = plant.u_applied_nm[0]
        k = nxt
    events = [{"wheel": d.wheel, "t_s": d.t_s, "backup": d.backup_activated}
              for d in getattr(controller, "detections", [])]
    return Trajectory(t_s=t_log[:r], sigma_BR=log["sigma_BR"][:r], omega_BR_B=log["omega"][:r],
                      sigma_BN=log["sigma_BN"][:r], sigma_RN=log["sigma_RN"][:r], u_cmd=log["u_cmd"][:r],
                      u_app=log["u_app"][:r], Omega=log["Omega"][:r], scenario_name=sc.name, controller=str(kind),
                      fault_times_s=[f.start_s for f in sc.faults], events=events)
