"""Run scenarios in closed loop: the batched truth model + flight software with ``predict(measurement)``.

One code path for one spacecraft and for a batch: :func:`run_closed_loop` is :func:`run_closed_loop_batch`
with ``n = 1``. A batch shares the plant, timing and controller settings; its spacecraft differ in initial
state, target schedule, faults and sensor seeds (:func:`attitude_rl.control.classical.as_scenarios`), and
each one's trajectory is the one it would have flown alone, to the last bit.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from attitude_rl.config.scenario import Scenario
from attitude_rl.control.classical import FlightController, as_scenarios
from attitude_rl.control.guidance import BatchGuidance
from attitude_rl.control.sensors import SensorModel
from attitude_rl.dynamics.mrp import mrp_sub_rows
from attitude_rl.dynamics.orbit import elements_to_rv
from attitude_rl.dynamics.plant import SpacecraftPlant
from attitude_rl.experiments.registry import make_any_controller
from attitude_rl.experiments.trajectory import Trajectory
from attitude_rl.units import RPM


def run_closed_loop(sc: Scenario, controller: FlightController | str | None = None,
                    progress: Callable[[float], None] | None = None) -> Trajectory:
    """Simulate ``sc`` for ``simulation.duration_s`` with ``controller`` (default: the scenario's own kind).

    The controller is called every ``control_period_s`` with the measurement at that time; its command is
    held until the next call. The state is logged every ``log_period_s``.
    """
    return run_closed_loop_batch([sc], controller, progress=progress)[0]


def batch_plant(scs: list[Scenario]) -> SpacecraftPlant:
    """One plant for the batch, each spacecraft with its scenario's initial state and faults."""
    plant = SpacecraftPlant.from_scenario(scs[0], n=len(scs))
    r_N, v_N = elements_to_rv(scs[0].orbit)
    nw = plant.params.n_wheels
    for k, s in enumerate(scs[1:], start=1):
        w0 = s.wheels.initial_speed_rpm
        Omega0 = np.zeros(nw) if w0 is None else np.asarray(w0, float) * RPM
        plant.set_state(s.initial.sigma_BN, s.initial.omega_BN_B_rads, Omega0, r_N, v_N, index=slice(k, k + 1))
        plant.set_faults(s.faults, index=slice(k, k + 1))
    return plant


def run_closed_loop_batch(scenarios: Scenario | Sequence[Scenario], controller: FlightController | str | None = None,
                          progress: Callable[[float], None] | None = None) -> list[Trajectory]:
    """Fly every scenario of the batch at once (one compiled plant call and one controller call per step for
    all); the controller is built for the batch (``n = len(scenarios)``), or named."""
    scs = as_scenarios(scenarios)
    sc = scs[0]
    sim = sc.simulation
    try:
        sim.check_size()  # also for a scenario changed in code (model_copy skips validation)
    except ValueError as exc:
        raise ValueError(f"{sc.name}: simulation: {exc}") from None
    if controller is None or isinstance(controller, str):  # a name: the one controller factory
        controller = make_any_controller(controller or sc.controller.kind, scs)
    if getattr(controller, "n", 1) != len(scs):
        raise ValueError(f"the controller flies {controller.n} spacecraft, the batch has {len(scs)}")
    controller.reset()
    n = len(scs)
    plant = batch_plant(scs)
    sensors = SensorModel(*(s.sensors for s in scs))
    guidance = BatchGuidance.from_scenarios(scs)
    n_ctrl, n_log = sim.steps(sim.control_period_s), sim.steps(sim.log_period_s)
    total = sim.steps(sim.duration_s)
    nw = plant.params.n_wheels
    rows = (total // n_log) + 1
    log = {k: np.zeros((rows, n, d)) for k, d in (("sigma_BR", 3), ("omega", 3), ("sigma_BN", 3), ("sigma_RN", 3),
                                                  ("u_cmd", nw), ("u_app", nw), ("Omega", nw))}
    t_log = np.zeros(rows)
    u_cmd = np.zeros((n, nw))
    u_app = np.zeros((n, nw))
    bars = plant.has_bars
    dipole = np.zeros((n, plant.params.n_bars))
    if bars:
        log["dipole"] = np.zeros((rows, n, plant.params.n_bars))
    k, r = 0, 0
    while True:
        if k % n_ctrl == 0:
            u_cmd = np.asarray(controller.predict(sensors.measure_all(plant))[0], float).reshape(n, nw)
            if bars:  # a controller without momentum management leaves the bars off
                dipole = np.asarray(getattr(controller, "dipole_Am2", dipole), float).reshape(n, -1)
        if k % n_log == 0:
            t = plant.t_s
            sigma_BN = plant.sigma_BN
            sigma_RN = guidance.sigma_RN(t)
            t_log[r] = t
            mrp_sub_rows(np.ascontiguousarray(sigma_BN), np.ascontiguousarray(sigma_RN), log["sigma_BR"][r])
            log["omega"][r] = plant.omega_BN_B
            log["sigma_BN"][r], log["sigma_RN"][r] = sigma_BN, sigma_RN
            log["u_cmd"][r], log["u_app"][r], log["Omega"][r] = u_cmd, u_app, plant.Omega
            if bars:
                log["dipole"][r] = dipole
            r += 1
            if progress is not None:
                progress(t)
        if k >= total:
            break
        nxt = min((k // n_ctrl + 1) * n_ctrl, (k // n_log + 1) * n_log, total)
        plant.advance(u_cmd, n_sub=nxt - k, dipole_Am2=dipole if bars else None)
        u_app = plant.u_applied_nm.copy()
        k = nxt
    return _trajectories(scs, controller, t_log[:r], {k: v[:r] for k, v in log.items()})


def _trajectories(scs: list[Scenario], controller, t_s: np.ndarray, log: dict) -> list[Trajectory]:
    """One :class:`Trajectory` per spacecraft of the batch from the logged rows (time, spacecraft, ...)."""
    name = str(getattr(controller, "name", type(controller).__name__))
    out = []
    for i, s in enumerate(scs):
        events = [{"wheel": d.wheel, "t_s": d.t_s, "backup": d.backup_activated} for d in controller.detections[i]]
        out.append(Trajectory(t_s=t_s.copy(), sigma_BR=log["sigma_BR"][:, i].copy(),
                              omega_BR_B=log["omega"][:, i].copy(), sigma_BN=log["sigma_BN"][:, i].copy(),
                              sigma_RN=log["sigma_RN"][:, i].copy(), u_cmd=log["u_cmd"][:, i].copy(),
                              u_app=log["u_app"][:, i].copy(), Omega=log["Omega"][:, i].copy(), scenario_name=s.name,
                              controller=name, fault_times_s=[f.start_s for f in s.faults], events=events,
                              dipole_Am2=log["dipole"][:, i].copy() if "dipole" in log else None))
    return out
