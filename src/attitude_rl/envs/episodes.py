"""Episode initial conditions: drawn from the training distribution (``env.episode``) or the scenario's own."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from attitude_rl.config.scenario import FaultConfig, Scenario
from attitude_rl.dynamics.mrp import mrp_add, mrp_from_axis_angle, mrp_to_dcm
from attitude_rl.dynamics.orbit import elements_to_rv
from attitude_rl.dynamics.plant import PlantParams
from attitude_rl.units import RPM


@dataclass
class Episode:
    """Everything that differs between episodes, in episode time (``t = 0`` at reset)."""

    sigma_BN: np.ndarray
    omega_BN_B: np.ndarray
    Omega: np.ndarray
    r_N: np.ndarray
    v_N: np.ndarray
    sigma_RN: np.ndarray
    faults: list[FaultConfig]
    steps: int
    star_tracker_noise_arcsec: float = 0.0  # the episode's sensors (env.episode.max_*; 0: ideal)
    gyro_noise_rad_s: float = 0.0
    gyro_bias_rad_s: np.ndarray = field(default_factory=lambda: np.zeros(3))
    plant: PlantParams | None = None  # the truth's parameters when randomised (None: the scenario's)


def scenario_episode(sc: Scenario) -> Episode:
    """The scenario's fixed case (``episode.mode: eval``): its initial state, faults and duration."""
    r, v = elements_to_rv(sc.orbit)
    w0 = sc.wheels.initial_speed_rpm
    Omega = np.zeros(sc.wheels.n_wheels) if w0 is None else np.asarray(w0, float) * RPM
    steps = int(round(sc.simulation.duration_s / sc.simulation.control_period_s))
    s = sc.sensors
    return Episode(np.asarray(sc.initial.sigma_BN, float), np.asarray(sc.initial.omega_BN_B_rads, float), Omega,
                   r, v, np.asarray(sc.target.sigma_RN, float), list(sc.faults), steps,
                   s.star_tracker_noise_arcsec, s.gyro_noise_rad_s, np.asarray(s.gyro_bias_rad_s, float))


def fault_parameters(kind: str, rng: np.random.Generator, max_torque_nm: float) -> dict:
    """The random parameter of a fault of ``kind``: the one distribution of the training episodes and the
    campaign's cases. Degraded: factor U(0.2, 0.8); stuck torque: +-U(0.1, 0.5) of the wheel's torque limit;
    friction: extra Coulomb friction U(0.05, 0.3) of it; unresponsive: none."""
    if kind == "degraded":
        return {"factor": float(rng.uniform(0.2, 0.8))}
    if kind == "stuck_torque":
        return {"torque_nm": float(rng.choice([-1.0, 1.0]) * rng.uniform(0.1, 0.5) * max_torque_nm)}
    if kind == "friction":
        return {"coulomb_nm": float(rng.uniform(0.05, 0.3) * max_torque_nm)}
    return {}


def _random_fault(sc: Scenario, rng: np.random.Generator, steps: int) -> FaultConfig:
    ep = sc.env.episode
    kind = ep.fault_kinds[int(rng.integers(len(ep.fault_kinds)))]
    wheel = int(rng.integers(sc.wheels.n_wheels))
    period = sc.simulation.control_period_s
    lo, hi = ep.fault_time_fraction
    start = float(rng.integers(int(lo * steps), max(int(lo * steps), int(hi * steps)) + 1)) * period
    params = fault_parameters(kind, rng, float(sc.wheels.per_wheel("max_torque_nm")[wheel]))
    return FaultConfig(wheel=wheel, kind=kind, start_s=start, **params)


def sample_episode(sc: Scenario, rng: np.random.Generator) -> Episode:
    """A training episode: random error axis and angle, rates, wheel speeds (about the scenario's initial speeds),
    orbit phase and fault."""
    ep = sc.env.episode
    if ep.mode == "eval":
        return scenario_episode(sc)
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    if ep.initial_angle_distribution == "log_uniform" and ep.max_initial_angle_deg > ep.min_initial_angle_deg:
        angle_deg = math.exp(rng.uniform(math.log(ep.min_initial_angle_deg), math.log(ep.max_initial_angle_deg)))
        rate_bound = ep.max_initial_rate_deg_s * angle_deg / ep.max_initial_angle_deg  # near the goal: near rest
    else:
        angle_deg = rng.uniform(0.0, ep.max_initial_angle_deg)
        rate_bound = ep.max_initial_rate_deg_s
    angle = np.radians(angle_deg)
    sigma_RN = np.asarray(sc.target.sigma_RN, float)
    sigma_BN = mrp_add(sigma_RN, mrp_from_axis_angle(axis, angle))  # [BN] = [BR][RN]
    omega = np.radians(rng.uniform(-rate_bound, rate_bound, 3))
    # about the scenario's own wheel speeds (its operating point: a vehicle whose wheels start near their limit
    # trains there), within the wheels' limits
    w0 = sc.wheels.initial_speed_rpm
    Omega = rng.uniform(-1.0, 1.0, sc.wheels.n_wheels) * ep.max_initial_wheel_speed_rpm * RPM
    if w0 is not None and np.any(np.asarray(w0, float) != 0.0):
        limit = sc.wheels.per_wheel("max_speed_rpm") * RPM
        Omega = np.clip(np.asarray(w0, float) * RPM + Omega, -limit, limit)
    orbit = sc.orbit
    if ep.random_orbit_phase:
        orbit = orbit.model_copy(update={"true_anomaly_deg": float(rng.uniform(0.0, 360.0))})
    r, v = elements_to_rv(orbit)
    faults = [_random_fault(sc, rng, ep.steps)] if rng.uniform() < ep.fault_probability else []
    out = Episode(sigma_BN, omega, Omega, r, v, sigma_RN, faults, ep.steps)
    if ep.max_star_tracker_noise_arcsec > 0 or ep.max_gyro_noise_rad_s > 0 or ep.max_gyro_bias_rad_s > 0:
        # drawn only when asked for, so the ideal-sensor episodes keep their random stream
        out.star_tracker_noise_arcsec = float(rng.uniform(0.0, ep.max_star_tracker_noise_arcsec))
        out.gyro_noise_rad_s = float(rng.uniform(0.0, ep.max_gyro_noise_rad_s))
        out.gyro_bias_rad_s = rng.uniform(-1.0, 1.0, 3) * ep.max_gyro_bias_rad_s
    if randomises_plant(ep):
        out.plant = random_plant(sc, rng)
    return out


def randomises_plant(ep) -> bool:
    """Whether the ``env.episode`` settings ``ep`` randomise the truth's physical parameters."""
    return (ep.inertia_variation > 0 or ep.inertia_axis_deg > 0 or ep.torque_limit_variation > 0
            or ep.disturbance_scale != [1.0, 1.0])


def random_plant(sc: Scenario, rng: np.random.Generator) -> PlantParams:
    """The scenario's plant with the randomised inertia, torque limits and disturbance of ``env.episode``: the
    principal moments scaled (redrawn until they satisfy the triangle inequality of a rigid body), the principal
    axes turned by a random rotation (products of inertia), the torque limits and the disturbance scaled."""
    ep = sc.env.episode
    p = PlantParams.from_scenario(sc)
    moments, axes = np.linalg.eigh(p.inertia_kgm2)
    for _ in range(100):
        m = moments * rng.uniform(1.0 - ep.inertia_variation, 1.0 + ep.inertia_variation, 3)
        if np.all(2.0 * m <= m.sum()):
            break
    else:
        m = moments
    axis = rng.normal(size=3)
    angle = np.radians(rng.uniform(0.0, ep.inertia_axis_deg))
    turn = mrp_to_dcm(mrp_from_axis_angle(axis / np.linalg.norm(axis), angle))
    R = turn @ axes
    inertia = R @ np.diag(m) @ R.T
    lo, hi = ep.disturbance_scale
    return replace(p, inertia_kgm2=0.5 * (inertia + inertia.T),
                   max_torque_nm=p.max_torque_nm * rng.uniform(1.0 - ep.torque_limit_variation,
                                                               1.0 + ep.torque_limit_variation, p.n_wheels),
                   constant_torque_nm=p.constant_torque_nm * rng.uniform(lo, hi))
