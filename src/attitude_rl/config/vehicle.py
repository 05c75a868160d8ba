"""Vehicle-derived defaults: the classical flight software's gains, time constants and thresholds that a scenario
does not set, derived from the vehicle (its inertia, wheel set and control period) by dynamic similarity with the
reference design tuned on the paper's spacecraft (docs/controllers.md, "Vehicle-derived defaults").

The reference numbers (:data:`REFERENCE`) are those ``scripts/tune_pid.py`` picked on the paper vehicle; each
derived number is the reference number times ratios of vehicle quantities, so on the paper vehicle every ratio is
exactly 1.0 and the derived defaults are the reference numbers to the last bit. The rule:

- ``K`` (attitude gain): the smaller of the rate-loop bound, ``K_ref (I_min / I_min,ref) / (T / T_ref)^2`` (the
  loop's natural frequency against the control period ``T`` kept), and the torque bound, ``K_ref tau / tau_ref``
  (the error at which ``K sigma`` reaches the wheels' torque envelope ``tau`` kept, so a weak-wheeled vehicle is
  not commanded a bandwidth it can only reach in saturation).
- ``P`` (rate gain): the reference damping ratio about the smallest principal axis,
  ``P = P_ref sqrt((K / K_ref)(I_min / I_min,ref))``; with ``K`` at the rate-loop bound this is
  ``P T / I_min = P_ref T_ref / I_min,ref`` (1.11 < 2: the discrete rate loop is stable about every axis).
- ``Ki``: the integral's time constant ``1 / (P Ki)`` kept against the attitude loop's ``4 P / K``.
- ``integral_limit``: the disturbance torque the integral can cancel, ``P Ki limit``, kept as a fraction of ``tau``.
- ``null_space_gain_nms``: the null-motion time constant ``J_s / K_ns`` kept (47 s, >> ``T``), with the smallest
  wheel inertia.
- time constants and windows (``bias_time_s``, ``estimation_window_s``, the FDIR's persistences, the bars' dumping
  rate) kept in control periods.
- ``fdir.threshold_nm``: the same fraction of the weakest wheel's torque limit (4e-5), and at least three standard
  deviations of the torque estimate's gyro noise, ``3 sqrt(2) J_s sigma_gyro / T``.

``tau`` is the torque envelope: the smallest, over the principal axes and over the wheel sets the flight software
can fly (the nominal set and, for each nominal wheel, the set with that wheel dropped and its backup switched in, where
the rest still span three axes), of the torque the minimum-norm allocation delivers along that axis before any wheel
saturates. Everything here needs numpy only (the config layer derives its own defaults)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np


@dataclass(frozen=True)
class Vehicle:
    """The quantities of a vehicle the derived defaults depend on (SI units)."""

    principal_inertia_kgm2: tuple[float, float, float]
    torque_envelope_nm: float  # the minimum-norm allocation's smallest pure-axis torque over the flyable wheel sets
    js_min_kgm2: float
    max_torque_min_nm: float
    control_period_s: float
    gyro_noise_rad_s: float

    @property
    def inertia_min_kgm2(self) -> float:
        return self.principal_inertia_kgm2[0]


@dataclass(frozen=True)
class Reference:
    """The reference design: the paper vehicle's quantities and the gains tuned on it."""

    inertia_min_kgm2: float = 0.18
    torque_envelope_nm: float = 0.0  # filled below from the paper's wheel set (one home: :func:`torque_envelope`)
    js_kgm2: float = 4.67e-4
    max_torque_nm: float = 0.005
    control_period_s: float = 1.0
    pd_K_nm: float = 0.01
    pd_P_nms: float = 0.045
    K_nm: float = 0.08
    P_nms: float = 0.2
    Ki: float = 0.1
    integral_limit: float = 0.01
    null_space_gain_nms: float = 1e-5
    threshold_nm: float = 2.0e-7
    bias_time_s: float = 10.0
    estimation_window_s: float = 20.0
    pid_persistence_s: float = 2.0
    fdir_persistence_s: float = 5.0
    dumping_gain_per_s: float = 1.0e-2


def flyable_sets(gs_B: np.ndarray, backup: list[int]) -> list[np.ndarray]:
    """The wheel sets the flight software flies: the nominal one and, for each nominal wheel lost, the set without
    it and with its backup in, kept where the set still spans three axes."""
    n = len(gs_B)
    nominal = np.ones(n, bool)
    nominal[list(backup)] = False
    sets = [nominal]
    for wheel in np.flatnonzero(nominal):
        s = nominal.copy()
        s[wheel] = False
        spare = next((b for b in backup if b != wheel), None)
        if spare is not None:
            s[spare] = True
        if np.linalg.matrix_rank(gs_B[s], tol=1e-6) == 3:
            sets.append(s)
    return sets


def axis_torque_nm(gs_B: np.ndarray, active: np.ndarray, max_torque_nm: np.ndarray, axis_B: np.ndarray) -> float:
    """The torque the minimum-norm allocation over ``active`` wheels delivers along unit ``axis_B`` before the first
    wheel reaches its limit (0 if the set does not span three axes)."""
    G = gs_B[active].T
    if np.linalg.matrix_rank(G, tol=1e-6) < 3:
        return 0.0
    u = np.linalg.pinv(G) @ axis_B  # wheel torques per N m along the axis
    worst = np.max(np.abs(u) / max_torque_nm[active])
    return float(1.0 / worst) if worst > 0 else math.inf


def torque_envelope(inertia_kgm2, gs_B, max_torque_nm, backup: list[int]) -> float:
    """``tau`` of the module docstring: the smallest minimum-norm torque along a principal axis over the flyable
    wheel sets (computed once per vehicle: scenarios are validated often)."""
    inertia = np.asarray(inertia_kgm2, float)
    gs = np.asarray(gs_B, float)
    limits = np.asarray(max_torque_nm, float)
    return _torque_envelope(inertia.tobytes(), gs.tobytes(), len(gs), limits.tobytes(), tuple(int(b) for b in backup))


@lru_cache(maxsize=1024)
def _torque_envelope(inertia: bytes, gs: bytes, n: int, limits: bytes, backup: tuple[int, ...]) -> float:
    _, axes = np.linalg.eigh(np.frombuffer(inertia, float).reshape(3, 3))
    gs_B = np.frombuffer(gs, float).reshape(n, 3)
    max_torque_nm = np.frombuffer(limits, float)
    return min(axis_torque_nm(gs_B, s, max_torque_nm, axes[:, j])
               for s in flyable_sets(gs_B, list(backup)) for j in range(3))


_PAPER_INERTIA = [[0.30, 0.0, 0.0], [0.0, 0.28, 0.0], [0.0, 0.0, 0.18]]
_PYRAMID = np.array([[1, 1, 1], [-1, 1, 1], [-1, -1, 1], [1, -1, 1]], dtype=float) / math.sqrt(3.0)
REFERENCE = Reference(torque_envelope_nm=torque_envelope(_PAPER_INERTIA, _PYRAMID, np.full(4, 0.005), []))


def vehicle_of(spacecraft, wheels, simulation, sensors) -> Vehicle:
    """The :class:`Vehicle` of a scenario's sections."""
    eig = np.linalg.eigvalsh(np.asarray(spacecraft.inertia_kgm2, float))
    tmax = wheels.per_wheel("max_torque_nm")
    return Vehicle(principal_inertia_kgm2=tuple(float(e) for e in np.sort(eig)),
                   torque_envelope_nm=torque_envelope(spacecraft.inertia_kgm2, wheels.gs_B, tmax, list(wheels.backup)),
                   js_min_kgm2=float(np.min(wheels.per_wheel("js_kgm2"))), max_torque_min_nm=float(np.min(tmax)),
                   control_period_s=float(simulation.control_period_s),
                   gyro_noise_rad_s=float(sensors.gyro_noise_rad_s))


def attitude_gains(v: Vehicle, K_ref: float, P_ref: float, ref: Reference = REFERENCE) -> tuple[float, float]:
    """``(K, P)`` of the rule for a reference pair ``(K_ref, P_ref)`` tuned on the reference vehicle."""
    inertia_ratio = v.inertia_min_kgm2 / ref.inertia_min_kgm2
    period_ratio = v.control_period_s / ref.control_period_s
    scale = min(inertia_ratio / (period_ratio * period_ratio), v.torque_envelope_nm / ref.torque_envelope_nm)
    return K_ref * scale, P_ref * math.sqrt(scale * inertia_ratio)


def pid_defaults(v: Vehicle, K: float | None = None, P: float | None = None, Ki: float | None = None,
                 ref: Reference = REFERENCE) -> dict[str, float]:
    """The derived ``controller.pid`` numbers; ``K``, ``P``, ``Ki`` given by the scenario are used for the
    quantities derived from them (``Ki`` from ``K``/``P``, the limit from ``P Ki``)."""
    K_d, P_d = attitude_gains(v, ref.K_nm, ref.P_nms, ref)
    K = K_d if K is None else K
    P = P_d if P is None else P
    if Ki is None:  # 1 / (P Ki) against 4 P / K
        Ki = ref.Ki * (ref.P_nms / P) * ((K / P) / (ref.K_nm / ref.P_nms))
    limit = ref.integral_limit * (v.torque_envelope_nm / ref.torque_envelope_nm) * ((ref.P_nms * ref.Ki) / (P * Ki))
    periods = v.control_period_s / ref.control_period_s
    return {"K_nm": K, "P_nms": P, "Ki": Ki, "integral_limit": limit,
            "bias_time_s": ref.bias_time_s * periods, "estimation_window_s": ref.estimation_window_s * periods,
            "persistence_s": ref.pid_persistence_s * periods,
            "null_space_gain_nms": ref.null_space_gain_nms * (v.js_min_kgm2 / ref.js_kgm2)}


def pd_defaults(v: Vehicle, ref: Reference = REFERENCE) -> dict[str, float]:
    """The derived ``controller.K_nm`` / ``P_nms`` of the PD (the paper's baseline design, scaled by the rule)."""
    K, P = attitude_gains(v, ref.pd_K_nm, ref.pd_P_nms, ref)
    return {"K_nm": K, "P_nms": P}


def fdir_defaults(v: Vehicle, ref: Reference = REFERENCE) -> dict[str, float]:
    """The derived ``controller.fdir`` threshold and persistence."""
    noise = 3.0 * math.sqrt(2.0) * v.js_min_kgm2 * v.gyro_noise_rad_s / v.control_period_s
    return {"threshold_nm": max(ref.threshold_nm * (v.max_torque_min_nm / ref.max_torque_nm), noise),
            "persistence_s": ref.fdir_persistence_s * v.control_period_s / ref.control_period_s}


def dumping_gain_per_s(v: Vehicle, ref: Reference = REFERENCE) -> float:
    """The bars' momentum-dumping gain: the reference dumping time in control periods."""
    return ref.dumping_gain_per_s * ref.control_period_s / v.control_period_s


def describe(v: Vehicle) -> str:
    """One line of the vehicle's quantities (for ``tune`` and error messages)."""
    I = v.principal_inertia_kgm2  # noqa: E741
    return (f"principal inertia {I[0]:.4g}/{I[1]:.4g}/{I[2]:.4g} kg m^2, torque envelope {v.torque_envelope_nm:.4g} "
            f"N m, smallest wheel Js {v.js_min_kgm2:.4g} kg m^2, control period {v.control_period_s:g} s")


__all__ = ["REFERENCE", "Reference", "Vehicle", "attitude_gains", "describe", "dumping_gain_per_s",
           "fdir_defaults", "flyable_sets", "pd_defaults", "pid_defaults", "torque_envelope", "vehicle_of"]


# ---------------------------------------------------------------------------------------------------------------
# The RL task's vehicle-sized numbers (the env section): docs/envs.md, "Task quantities in vehicle units"


def momentum_envelope(inertia_kgm2, gs_B, max_momentum_nms, backup: list[int]) -> float:
    """The smallest wheel momentum the minimum-norm distribution holds along a principal axis before a wheel reaches
    its speed limit, over the flyable wheel sets (as :func:`torque_envelope`, with ``J_s Omega_max`` per wheel)."""
    return torque_envelope(inertia_kgm2, gs_B, max_momentum_nms, backup)


@dataclass(frozen=True)
class TaskScales:
    """Ratios of a vehicle's scales to the paper vehicle's (each exactly 1.0 on the paper vehicle).

    ``rate``: the momentum-limited body rate ``h / I_max`` (the fastest rate the wheels can take out of the body);
    ``authority``: the fraction of the torque envelope a direct action commands, ``min(1, I_min / (T^2 tau))``
    against the paper vehicle's (the classical gains' torque bound: a body the wheels out-accelerate beyond the
    paper vehicle's per control period gets the paper vehicle's acceleration per period);
    ``resolution``: the rate one control period at the commanded envelope makes, ``authority tau T / I_min``;
    ``time``: control periods of :func:`task_time_s` (a slew at the scaled rate limit, then the attitude loop's
    settling); ``hold``: control periods per decision of a direct task, the whole paper-vehicle periods that
    ``time`` holds (1 up to twice the paper vehicle's time scale; a residual's: 1, it is re-decided with its base
    every period); ``wheel_speed``: the slowest wheel's speed limit; ``js``: the smallest wheel inertia."""

    rate: float
    resolution: float
    time: float
    authority: float
    wheel_speed: float
    js: float
    hold: float = 1.0


@dataclass(frozen=True)
class _TaskVehicle:
    rate_rads: float
    resolution_rads: float
    control_period_s: float
    max_speed_rpm: float
    js_kgm2: float


def _task_vehicle(inertia_kgm2, gs_B, max_torque_nm, js_kgm2, max_speed_rpm, backup, control_period_s):
    eig = np.sort(np.linalg.eigvalsh(np.asarray(inertia_kgm2, float)))
    js = np.asarray(js_kgm2, float)
    speed = np.asarray(max_speed_rpm, float)
    h = momentum_envelope(inertia_kgm2, gs_B, js * speed * (2.0 * math.pi / 60.0), backup)
    tau = torque_envelope(inertia_kgm2, gs_B, max_torque_nm, backup)
    return _TaskVehicle(rate_rads=h / float(eig[2]), resolution_rads=tau * control_period_s / float(eig[0]),
                        control_period_s=float(control_period_s), max_speed_rpm=float(np.min(speed)),
                        js_kgm2=float(np.min(js)))


_REF_TASK = _task_vehicle(_PAPER_INERTIA, _PYRAMID, np.full(4, 0.005), np.full(4, 4.67e-4), np.full(4, 1500.0), [],
                          1.0)


REFERENCE_CONTROL_PERIOD_S = _REF_TASK.control_period_s  # the paper vehicle's control period (1 s)

SLEW_DEG = 60.0  # the slew of the time scale: the direct configs' largest initial error


def task_time_s(rate_limit_deg_s: float, K_nm: float, P_nms: float) -> float:
    """The time scale of the task: a ``SLEW_DEG`` slew at the rate limit, then the attitude loop's settling time
    ``4 P / K`` (70 s on the paper vehicle: 60 s + 10 s)."""
    return SLEW_DEG / rate_limit_deg_s + 4.0 * P_nms / K_nm


def task_scales(spacecraft, wheels, simulation, pid, direct: bool = True) -> TaskScales:
    """The :class:`TaskScales` of a scenario's sections (``pid``: its ``controller.pid``, derived or given);
    ``direct``: of a direct task (else a residual's, whose base commands the whole envelope: authority 1)."""
    v = _task_vehicle(spacecraft.inertia_kgm2, wheels.gs_B, wheels.per_wheel("max_torque_nm"),
                      wheels.per_wheel("js_kgm2"), wheels.per_wheel("max_speed_rpm"), list(wheels.backup),
                      simulation.control_period_s)
    r = _REF_TASK
    rate = v.rate_rads / r.rate_rads
    t = task_time_s(1.0 * rate, pid.K_nm, pid.P_nms) / task_time_s(1.0, REFERENCE.K_nm, REFERENCE.P_nms)
    resolution = v.resolution_rads / r.resolution_rads
    authority = min(1.0, 1.0 / (resolution * (v.control_period_s / r.control_period_s))) if direct else 1.0
    time = t * (r.control_period_s / v.control_period_s)
    return TaskScales(rate=rate, resolution=resolution * authority, authority=authority, time=time,
                      wheel_speed=v.max_speed_rpm / r.max_speed_rpm, js=v.js_kgm2 / r.js_kgm2,
                      hold=float(max(1, math.floor(time))) if direct else 1.0)


# (section, key) -> (the paper vehicle's number, the scale it goes by)
TASK_KEYS: dict[tuple[str, str], tuple[float, str]] = {
    ("observation", "omega_resolution_rads"): (1.745e-6, "resolution"),
    ("observation", "omega_full_scale_rads"): (0.1, "rate"),
    ("reward", "rate_limit_deg_s"): (1.0, "rate"),
    ("reward", "rate_resolution_deg_s"): (0.01, "resolution"),
    ("termination", "max_rate_deg_s"): (10.0, "rate"),
    ("episode", "max_initial_rate_deg_s"): (0.2, "rate"),
    ("episode", "max_initial_wheel_speed_rpm"): (300.0, "wheel_speed"),
    ("episode", "steps"): (100, "time"),
    ("", "null_space_gain_nms"): (0.0, "js"),
    ("", "torque_authority"): (1.0, "authority"),
    ("", "action_hold_steps"): (1, "hold"),
}
MAX_ACTION_HOLD_STEPS = 100  # env.action_hold_steps' bound (config/env.py)
MAX_EPISODE_STEPS = 5000  # a derived episode length is capped here (a vehicle 25x slower than the paper's)


def scaled(value: float, key: tuple[str, str], scales: TaskScales):
    """``value`` (a number for the paper vehicle) in the vehicle's units; an episode length stays a whole number of
    steps (exact for the paper vehicle)."""
    factor = getattr(scales, TASK_KEYS[key][1])
    if key == ("episode", "steps"):
        return int(value) if factor == 1.0 else max(1, min(MAX_EPISODE_STEPS, int(math.ceil(value * factor))))
    if key == ("", "action_hold_steps"):  # whole control periods
        return max(1, min(MAX_ACTION_HOLD_STEPS, int(math.floor(value * factor))))
    return value * factor
