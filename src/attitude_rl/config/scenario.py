"""Scenario schema: the public contract of a scenario YAML file.

Every model refuses unknown keys (``extra="forbid"``) and checks physical sense, so a typo or a non-physical
value is reported with the key that holds it instead of silently simulating something else. Units are in the
key names (``_s``, ``_nm``, ``_rpm``, ``_kgm2``).
"""

from __future__ import annotations

import math
import typing
from typing import Annotated, Literal

import numpy as np
from pydantic import Field, PrivateAttr, ValidationError, field_validator, model_validator

from attitude_rl.config.base import StrictModel
from attitude_rl.config.env import EnvConfig
from attitude_rl.config.presets import WHEEL_PRESETS
from attitude_rl.config.vehicle import (
    REFERENCE_CONTROL_PERIOD_S,
    TASK_KEYS,
    Vehicle,
    dumping_gain_per_s,
    fdir_defaults,
    pd_defaults,
    pid_defaults,
    scaled,
    task_scales,
    vehicle_of,
)

Vec3 = Annotated[list[float], Field(min_length=3, max_length=3)]
PositiveFloat = Annotated[float, Field(gt=0.0)]
NonNegFloat = Annotated[float, Field(ge=0.0)]

MAX_FAULTS = 8  # fault slots the compiled truth model carries per spacecraft
MAX_WHEELS = 6  # compile-time width of the truth model's wheel loops (unused slots: inert wheels)
MAX_MTB = 6  # magnetic torque bars the truth model carries (their dipole commands follow the wheels' rows)
FaultKind = Literal["unresponsive", "degraded", "stuck_torque", "friction"]
FAULT_KINDS: tuple[str, ...] = typing.get_args(FaultKind)  # the one list of fault kinds
ControllerKind = Literal["pd", "pd-fdir", "pd-oracle", "pid-fdir", "pid-oracle"]
CONTROLLER_KINDS: tuple[str, ...] = typing.get_args(ControllerKind)  # the one list of classical controllers
PYRAMID_AXES = np.array([[1, 1, 1], [-1, 1, 1], [-1, -1, 1], [1, -1, 1]], dtype=float) / math.sqrt(3.0)


class SpacecraftConfig(StrictModel):
    """Rigid spacecraft. ``inertia_kgm2`` is the whole spacecraft's about its centre of mass, wheels included."""

    inertia_kgm2: Annotated[list[Vec3], Field(min_length=3, max_length=3)]
    mass_kg: PositiveFloat = 20.0

    @field_validator("inertia_kgm2")
    @classmethod
    def _spd(cls, v: list[list[float]]) -> list[list[float]]:
        inertia = np.asarray(v, dtype=float)
        if not np.allclose(inertia, inertia.T, rtol=0.0, atol=1e-12 * max(1.0, np.abs(inertia).max())):
            raise ValueError("inertia must be symmetric")
        eig = np.linalg.eigvalsh(inertia)
        if eig.min() <= 0.0:
            raise ValueError(f"inertia must be positive definite (eigenvalues {eig.tolist()})")
        # the triangle inequality of principal moments holds for any physical body
        e = np.sort(eig)
        if e[0] + e[1] < e[2] * (1.0 - 1e-9):
            raise ValueError(f"principal moments {e.tolist()} violate the triangle inequality")
        return v


class FrictionConfig(StrictModel):
    """Basilisk's Coulomb + viscous wheel friction (Stribeck off), linearised below 1e-4 rad/s."""

    coulomb_nm: NonNegFloat = 0.0
    viscous_nms: NonNegFloat = 0.0


class WheelsConfig(StrictModel):
    """Reaction-wheel array (Basilisk ``BalancedWheels``).

    ``spin_axes`` is ``pyramid`` (four wheels, axes (+-1, +-1, 1)/sqrt(3)) or a list of unit vectors in B.
    Scalars apply to every wheel; a list gives one value per wheel. ``preset`` fills the keys not given
    (see :data:`attitude_rl.config.presets.WHEEL_PRESETS`; its ``friction`` merged key by key with a partial
    ``friction`` given). ``backup`` wheels are idle until the flight
    software detects a fault.
    """

    preset: str | None = None
    spin_axes: Literal["pyramid"] | list[Vec3] = "pyramid"
    js_kgm2: PositiveFloat | list[PositiveFloat] = 4.67e-4
    max_speed_rpm: PositiveFloat | list[PositiveFloat] = 1500.0
    max_torque_nm: PositiveFloat | list[PositiveFloat] = 0.005
    min_torque_nm: NonNegFloat | list[NonNegFloat] = 0.0
    initial_speed_rpm: list[float] | None = None
    friction: FrictionConfig = FrictionConfig()
    backup: list[int] = []

    @model_validator(mode="before")
    @classmethod
    def _apply_preset(cls, data):
        if isinstance(data, dict) and data.get("preset") is not None:
            name = data["preset"]
            if name not in WHEEL_PRESETS:
                raise ValueError(f"unknown wheel preset {name!r}; allowed: {sorted(WHEEL_PRESETS)}")
            merged = dict(WHEEL_PRESETS[name])
            merged.update(data)
            preset_friction, given = WHEEL_PRESETS[name].get("friction"), data.get("friction")
            if isinstance(preset_friction, dict) and isinstance(given, dict):  # key by key: a partial override keeps
                merged["friction"] = {**preset_friction, **given}  # the preset's other friction term
            return merged
        return data

    @field_validator("spin_axes")
    @classmethod
    def _unit_axes(cls, v):
        if v == "pyramid":
            return v
        axes = np.asarray(v, dtype=float)
        if len(axes) < 3:
            raise ValueError(f"at least 3 wheels are needed, got {len(axes)}")
        if len(axes) > MAX_WHEELS:
            raise ValueError(f"at most {MAX_WHEELS} wheels are supported, got {len(axes)}")
        norms = np.linalg.norm(axes, axis=1)
        for i, n in enumerate(norms):
            if abs(n - 1.0) > 1e-6:
                raise ValueError(f"spin axis {i} must be a unit vector (norm {n:.6g})")
        return v

    @property
    def n_wheels(self) -> int:
        return 4 if self.spin_axes == "pyramid" else len(self.spin_axes)

    @property
    def gs_B(self) -> np.ndarray:
        """Spin axes as rows, shape (n_wheels, 3)."""
        if self.spin_axes == "pyramid":
            return PYRAMID_AXES.copy()
        axes = np.asarray(self.spin_axes, dtype=float)
        return axes / np.linalg.norm(axes, axis=1, keepdims=True)

    def per_wheel(self, name: str) -> np.ndarray:
        """A scalar-or-list key as an array of one value per wheel."""
        value = getattr(self, name)
        arr = np.full(self.n_wheels, value, dtype=float) if np.isscalar(value) else np.asarray(value, float)
        return arr

    @model_validator(mode="after")
    def _lengths_and_span(self):
        n = self.n_wheels
        for name in ("js_kgm2", "max_speed_rpm", "max_torque_nm", "min_torque_nm", "initial_speed_rpm"):
            value = getattr(self, name)
            if isinstance(value, list) and len(value) != n:
                raise ValueError(f"{name} has {len(value)} values for {n} wheels")
        for b in self.backup:
            if not 0 <= b < n:
                raise ValueError(f"backup wheel {b} does not exist (wheels 0..{n - 1})")
        active = [i for i in range(n) if i not in self.backup]
        if np.linalg.matrix_rank(self.gs_B[active], tol=1e-6) < 3:
            raise ValueError(
                f"the wheels active at start {active} do not span 3 axes (fewer than 3 independent spin axes)"
            )
        if np.any(self.per_wheel("min_torque_nm") >= self.per_wheel("max_torque_nm")):
            raise ValueError("min_torque_nm must be below max_torque_nm")
        if self.initial_speed_rpm is not None:  # a wheel cannot start beyond the speed it is limited to
            over = np.flatnonzero(np.abs(self.initial_speed_rpm) > self.per_wheel("max_speed_rpm"))
            if len(over):
                k = int(over[0])
                raise ValueError(f"initial_speed_rpm[{k}] = {self.initial_speed_rpm[k]:g} is beyond max_speed_rpm "
                                 f"({self.per_wheel('max_speed_rpm')[k]:g})")
        return self


class OrbitConfig(StrictModel):
    """Keplerian elements; ``altitude_km`` is that of the semi-major axis above Earth's equatorial radius."""

    altitude_km: Annotated[float, Field(gt=100.0)] = 500.0
    eccentricity: Annotated[float, Field(ge=0.0, lt=1.0)] = 0.0
    inclination_deg: Annotated[float, Field(ge=0.0, le=180.0)] = 97.4
    raan_deg: float = 0.0
    arg_periapsis_deg: float = 0.0
    true_anomaly_deg: float = 0.0


class MagnetorquersConfig(StrictModel):
    """Magnetic torque bars (Basilisk ``MtbEffector``): bar ``i`` along the unit vector ``directions_B[i]`` makes
    the dipole ``mu_i g_i`` (A m^2, clamped to ``+-max_dipole_Am2``), and the body feels ``sum_i mu_i g_i x B_B``.
    ``max_dipole_Am2``: one number for every bar or one per bar."""

    directions_B: Annotated[list[Vec3], Field(min_length=1, max_length=MAX_MTB)] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0],
                                                                                    [0.0, 0.0, 1.0]]
    max_dipole_Am2: PositiveFloat | list[PositiveFloat] = 0.2

    @field_validator("directions_B")
    @classmethod
    def _unit(cls, v):
        for i, d in enumerate(v):
            n = math.sqrt(sum(x * x for x in d))
            if abs(n - 1.0) > 1e-6:
                raise ValueError(f"directions_B[{i}] must be a unit vector (norm {n:.6g})")
        return v

    @model_validator(mode="after")
    def _per_bar(self):
        if isinstance(self.max_dipole_Am2, list) and len(self.max_dipole_Am2) != len(self.directions_B):
            raise ValueError(f"max_dipole_Am2 has {len(self.max_dipole_Am2)} values for {len(self.directions_B)} "
                             "bars")
        return self

    @property
    def n_bars(self) -> int:
        return len(self.directions_B)

    @property
    def gt_B(self) -> np.ndarray:
        """Bar directions as rows, shape (n_bars, 3)."""
        g = np.asarray(self.directions_B, float)
        return g / np.linalg.norm(g, axis=1, keepdims=True)

    @property
    def max_dipoles_Am2(self) -> np.ndarray:
        m = self.max_dipole_Am2
        return np.full(self.n_bars, float(m)) if not isinstance(m, list) else np.asarray(m, float)


class MagneticFieldConfig(StrictModel):
    """Earth's field along the orbit: Basilisk's ``magneticFieldCenteredDipole`` (first three IGRF
    coefficients, no planet rotation: the dipole is fixed in N, as Basilisk computes it without a planet
    ephemeris). Defaults: Basilisk's Earth values (``simSetPlanetEnvironment.centeredDipoleMagField``)."""

    model: Literal["centered_dipole"] = "centered_dipole"
    g10_nT: float = -30926.0
    g11_nT: float = -2318.0
    h11_nT: float = 5817.0
    radius_km: PositiveFloat = 6371.2


class DisturbancesConfig(StrictModel):
    gravity_gradient: bool = True
    constant_torque_nm: Vec3 = [0.0, 0.0, 0.0]


class InitialConfig(StrictModel):
    sigma_BN: Vec3 = [0.0, 0.0, 0.0]
    omega_BN_B_rads: Vec3 = [0.0, 0.0, 0.0]

    @field_validator("sigma_BN")
    @classmethod
    def _mrp(cls, v):
        if not all(math.isfinite(x) for x in v):
            raise ValueError("sigma_BN must be finite")
        return v


class RetargetConfig(StrictModel):
    t_s: NonNegFloat
    sigma_RN: Vec3


MAX_RETARGETS = 1000  # guidance looks the schedule up at every control step


class TargetConfig(StrictModel):
    """Inertially fixed reference attitude, optionally re-targeted at given times (piecewise constant). Two
    re-targets at the same time are refused (which one holds would depend on their order in the list)."""

    sigma_RN: Vec3 = [0.0, 0.0, 0.0]
    schedule: Annotated[list[RetargetConfig], Field(max_length=MAX_RETARGETS)] = []

    @model_validator(mode="after")
    def _distinct_times(self):
        seen: dict[float, int] = {}
        for i, r in enumerate(self.schedule):
            if r.t_s in seen:
                raise ValueError(f"schedule.{seen[r.t_s]} and schedule.{i} both re-target at t_s = {r.t_s:g}; give "
                                 "each time once")
            seen[r.t_s] = i
        return self


class FaultConfig(StrictModel):
    """One fault of the truth model. Controllers are never told.

    kinds: ``unresponsive`` (no motor torque, the wheel coasts), ``degraded`` (torque x ``factor`` in [0, 1)),
    ``stuck_torque`` (applies ``torque_nm`` whatever is commanded), ``friction`` (extra ``coulomb_nm`` /
    ``viscous_nms``). Active on ``start_s <= t < end_s`` (``end_s`` null: permanent).
    """

    wheel: Annotated[int, Field(ge=0)]
    kind: FaultKind
    start_s: NonNegFloat
    end_s: PositiveFloat | None = None
    factor: Annotated[float, Field(ge=0.0, lt=1.0)] | None = None
    torque_nm: float | None = None
    coulomb_nm: NonNegFloat | None = None
    viscous_nms: NonNegFloat | None = None

    @model_validator(mode="after")
    def _params(self):
        needed = {"degraded": ("factor",), "stuck_torque": ("torque_nm",)}.get(self.kind, ())
        for key in needed:
            if getattr(self, key) is None:
                raise ValueError(f"a {self.kind} fault needs {key}")
        if self.kind == "friction" and self.coulomb_nm is None and self.viscous_nms is None:
            raise ValueError("a friction fault needs coulomb_nm and/or viscous_nms")
        allowed = {"degraded": {"factor"}, "stuck_torque": {"torque_nm"}, "friction": {"coulomb_nm", "viscous_nms"}}
        for key in ("factor", "torque_nm", "coulomb_nm", "viscous_nms"):
            if getattr(self, key) is not None and key not in allowed.get(self.kind, set()):
                raise ValueError(f"{key} does not apply to a {self.kind} fault")
        if self.end_s is not None and self.end_s <= self.start_s:
            raise ValueError("end_s must be after start_s")
        return self


MAX_INTEGRATION_STEPS = 20_000_000  # duration_s / dt_s: 250x the paper case, about half an hour of one core
MAX_LOG_ROWS = 2_000_000  # duration_s / log_period_s: a telemetry of a few hundred MB


class SimulationConfig(StrictModel):
    duration_s: PositiveFloat = 8000.0
    dt_s: PositiveFloat = 0.1
    control_period_s: PositiveFloat = 1.0
    log_period_s: PositiveFloat = 1.0

    @model_validator(mode="after")
    def _periods(self):
        self.check_size()
        if self.dt_s > self.control_period_s:
            raise ValueError(f"dt_s ({self.dt_s}) must not exceed control_period_s ({self.control_period_s})")
        if self.duration_s < self.control_period_s:  # not one control step: nothing to fly or to measure
            raise ValueError(f"duration_s ({self.duration_s:g}) must be at least control_period_s "
                             f"({self.control_period_s:g})")
        for name in ("control_period_s", "log_period_s"):
            ratio = getattr(self, name) / self.dt_s
            if abs(ratio - round(ratio)) > 1e-9 * ratio:
                raise ValueError(f"{name} must be a whole number of dt_s steps")
        ratio = self.duration_s / self.control_period_s  # the run is flown in whole control steps
        if abs(ratio - round(ratio)) > 1e-9 * ratio:
            raise ValueError(f"duration_s ({self.duration_s:g}) must be a whole number of control_period_s "
                             f"({self.control_period_s:g}) steps: it would be flown as {round(ratio):d} of them, "
                             f"{round(ratio) * self.control_period_s:g} s")
        if self.log_period_s > self.duration_s:
            raise ValueError(f"log_period_s ({self.log_period_s:g}) must not exceed duration_s "
                             f"({self.duration_s:g}): the telemetry would hold t = 0 only")
        return self

    def with_duration(self, duration_s: float) -> SimulationConfig:
        """This configuration over another horizon, validated as a file's would be (``ValueError`` with the
        reason otherwise)."""
        try:
            return type(self).model_validate({**self.model_dump(), "duration_s": duration_s})
        except ValidationError as exc:
            raise ValueError(exc.errors()[0]["msg"].removeprefix("Value error, ")) from None

    def check_size(self) -> None:
        """Refuse, before anything runs, a run that cannot finish or whose telemetry cannot fit in memory."""
        n = self.duration_s / self.dt_s
        if n > MAX_INTEGRATION_STEPS:
            raise ValueError(f"duration_s / dt_s = {n:.3g} integration steps, over the limit of "
                             f"{MAX_INTEGRATION_STEPS:,} (raise dt_s or shorten duration_s)")
        rows = self.duration_s / self.log_period_s
        if rows > MAX_LOG_ROWS:
            raise ValueError(f"duration_s / log_period_s = {rows:.3g} telemetry rows, over the limit of "
                             f"{MAX_LOG_ROWS:,} (raise log_period_s or shorten duration_s)")

    def steps(self, period_s: float) -> int:
        return int(round(period_s / self.dt_s))


class SensorsConfig(StrictModel):
    """Attitude sensors seen by the flight software (the truth is never noisy). Star tracker: white noise of
    ``star_tracker_noise_arcsec`` (1 sigma per axis, a small rotation composed with the true attitude). Gyro:
    white noise ``gyro_noise_rad_s`` (1 sigma per axis per sample) plus a constant ``gyro_bias_rad_s``. Wheel
    speeds: ideal (tachometers). Magnetometer (only with ``magnetorquers``): the field model in B plus white noise
    ``magnetometer_noise_nT``. ``seed`` makes the noise reproducible (the magnetometer draws from its own stream,
    so adding bars leaves the attitude sensors' numbers as they were)."""

    star_tracker_noise_arcsec: NonNegFloat = 0.0
    gyro_noise_rad_s: NonNegFloat = 0.0
    gyro_bias_rad_s: Vec3 = [0.0, 0.0, 0.0]
    seed: Annotated[int, Field(ge=0)] = 0  # numpy seeds are non-negative
    magnetometer_noise_nT: NonNegFloat = 0.0  # white, 1 sigma per axis (only with magnetorquers)

    @property
    def ideal(self) -> bool:
        """The attitude sensors are ideal (the magnetometer has its own noise stream)."""
        return self.star_tracker_noise_arcsec == 0 and self.gyro_noise_rad_s == 0 and not any(self.gyro_bias_rad_s)


class FdirConfig(StrictModel):
    """Wheel fault detection from telemetry (see docs/truth-model.md, section FDIR).

    A wheel is suspected when the torque it delivered over the last control period, estimated from measured
    wheel and body rates, differs from the command by more than ``threshold_nm + relative * |u_cmd|``; it is
    declared failed after ``persistence_s`` of continuous suspicion. A key left out (None) is derived from the
    vehicle when the scenario is loaded (:mod:`attitude_rl.config.vehicle`, docs/controllers.md).
    """

    threshold_nm: NonNegFloat | None = None  # None: derived from the vehicle (config/vehicle.py)
    relative: NonNegFloat = 0.25
    persistence_s: NonNegFloat | None = None  # None: derived (5 control periods)


class PidConfig(StrictModel):
    """``pid-fdir`` / ``pid-oracle``: mrpFeedback with gated integral feedback and fault accommodation
    (docs/controllers.md). A key left out is derived from the vehicle when the scenario is loaded
    (:func:`attitude_rl.config.vehicle.pid_defaults`: the gains ``scripts/tune_pid.py`` tuned on the paper vehicle,
    scaled by its inertia, torque envelope, wheel inertia and control period); ``attitude-rl tune`` tunes them for
    a vehicle and writes them in.

    ``gate_deg``: the integral of ``K sigma_BR`` grows only while the pointing error is below it (no wind-up
    during slews and re-targets; it keeps the disturbance estimate it had). ``min_gain``: a wheel found to
    deliver less than this fraction of its command is dropped (its backup switched in); above it the wheel is
    kept with its estimated gain. ``persistence_s``: the FDIR's persistence for these controllers.
    ``bias_time_s``: time constant of the estimate of the torque a faulty wheel
    delivers beyond ``gain x command`` (a stuck torque, extra friction), fed forward to the other wheels.
    ``null_space_gain_nms``: Basilisk ``rwNullSpace`` momentum management over the wheels in use (0: off):
    ``-K N Omega`` added to the commands damps the wheel speeds' null-space part with time constant ``J_s / K``
    and no body torque, so the momentum state at a later fault no longer depends on how earlier slews (their
    saturated, not minimum-norm, commands, or a flight-mode residual) left it. Derived default: a time constant of
    47 s with the smallest wheel inertia (1e-5 N m s on the paper's wheels: ``scripts/tune_pid.py
    --null-space-gains`` on the tuning seeds, docs/controllers.md).
    """

    # None: derived from the vehicle when the scenario is loaded (attitude_rl.config.vehicle.pid_defaults)
    K_nm: PositiveFloat | None = None
    P_nms: PositiveFloat | None = None
    Ki: PositiveFloat | None = None
    integral_limit: PositiveFloat | None = None
    gate_deg: PositiveFloat = 1.0
    min_gain: Annotated[float, Field(gt=0.0, lt=1.0)] = 0.3
    bias_time_s: PositiveFloat | None = None
    estimation_window_s: PositiveFloat | None = None
    # the FDIR's persistence for these kinds (the scenario's controller.fdir otherwise): a stuck wheel's torque
    # acts on the body unopposed until it is declared, so isolation time costs pointing directly
    persistence_s: NonNegFloat | None = None
    null_space_gain_nms: NonNegFloat | None = None


class ResidualMonitorConfig(StrictModel):
    """Runtime assurance of a flight-mode residual (:mod:`attitude_rl.policy.monitor`): the residual
    over ``pid-fdir`` is withdrawn while its filtered action rate (mean over the wheels of ``|a_k - a_(k-1)|``,
    first-order filter of ``time_s``) exceeds ``max_action_rate`` (None: no monitor), until the measured error is
    below ``rearm_deg`` (None: the residual gate's lower angle). Default: ``scripts/tune_monitor.py`` on the
    campaign's tuning cases (docs/controllers.md)."""

    max_action_rate: PositiveFloat | None = 0.1
    time_s: PositiveFloat = 10.0
    rearm_deg: PositiveFloat | None = None


class MomentumManagementConfig(StrictModel):
    """Basilisk ``mtbMomentumManagement`` (used when the scenario declares ``magnetorquers``): the wheel momentum
    error ``h = J_s (Omega - bias)`` of the wheels in use is fed back through the bars, ``tau = -gain_per_s G_s h``
    (least-squares dipoles for the part perpendicular to the measured field, clamped), and the wheels are given
    the torque that cancels the bars' body torque (so the attitude loop does not see it). ``gain_per_s`` 0: off.
    Default: ``scripts/tune_mtb.py`` on the campaign's tuning seeds (docs/controllers.md)."""

    gain_per_s: NonNegFloat | None = None  # None: derived (1e-2 /s at a 1 s control period)
    wheel_speed_bias_rpm: float | list[float] = 0.0


class ControllerConfig(StrictModel):
    """Basilisk ``mrpFeedback`` (control law type 0) gains and the fault-handling variant (``pid``: the settings
    of the ``pid-*`` kinds); ``momentum_management``: the bars' momentum dumping (only with magnetorquers). Gains a
    scenario leaves out are derived from its vehicle when it is loaded (docs/controllers.md, "Vehicle-derived
    defaults"); a number given wins."""

    kind: ControllerKind = "pd"
    K_nm: PositiveFloat | None = None  # None: derived from the vehicle (attitude_rl.config.vehicle.pd_defaults)
    P_nms: PositiveFloat | None = None
    Ki: PositiveFloat | None = None
    integral_limit: PositiveFloat = 1.0
    fdir: FdirConfig = FdirConfig()
    pid: PidConfig = PidConfig()
    residual_monitor: ResidualMonitorConfig = ResidualMonitorConfig()
    momentum_management: MomentumManagementConfig = MomentumManagementConfig()


class Scenario(StrictModel):
    """A whole closed-loop scenario: plant, disturbances, initial state, target, faults, timing, controller."""

    name: str
    spacecraft: SpacecraftConfig
    wheels: WheelsConfig = WheelsConfig()
    orbit: OrbitConfig = OrbitConfig()
    disturbances: DisturbancesConfig = DisturbancesConfig()
    magnetorquers: MagnetorquersConfig | None = None  # none: no bars (the paper's spacecraft)
    magnetic_field: MagneticFieldConfig = MagneticFieldConfig()
    initial: InitialConfig = InitialConfig()
    target: TargetConfig = TargetConfig()
    faults: list[FaultConfig] = []
    simulation: SimulationConfig = SimulationConfig()
    sensors: SensorsConfig = SensorsConfig()
    controller: ControllerConfig = ControllerConfig()
    env: EnvConfig = EnvConfig()
    _derived: dict[str, float] = PrivateAttr(default_factory=dict)  # controller keys filled from the vehicle

    @model_validator(mode="after")
    def _cross(self):
        n = self.wheels.n_wheels
        for k, fault in enumerate(self.faults):
            if fault.wheel >= n:
                raise ValueError(f"faults.{k}.wheel: wheel {fault.wheel} does not exist (wheels 0..{n - 1})")
            limit = self.wheels.per_wheel("max_torque_nm")[fault.wheel]
            if fault.kind == "stuck_torque" and abs(fault.torque_nm) > limit:
                raise ValueError(f"faults.{k}.torque_nm: |{fault.torque_nm}| exceeds the wheel's max_torque_nm")
        if len(self.faults) > MAX_FAULTS:
            raise ValueError(f"at most {MAX_FAULTS} faults per scenario, got {len(self.faults)}")
        check_fault_overlap(self.faults)
        bias = self.controller.momentum_management.wheel_speed_bias_rpm
        if isinstance(bias, list) and len(bias) != n:
            raise ValueError(f"controller.momentum_management.wheel_speed_bias_rpm has {len(bias)} values for {n} "
                             "wheels")
        check_wheel_mass(self.spacecraft, self.wheels)
        controller = derive_controller(self)
        self._derived = _derived_values(self.controller, controller)
        object.__setattr__(self, "controller", controller)
        env, as_given = derive_env(self)
        self._derived.update(as_given)
        object.__setattr__(self, "env", env)
        return self

    def model_dump(self, *, derived: bool = False, **kwargs) -> dict:
        """The scenario as data, with the keys derived from the vehicle (and unchanged since) left out as None, as
        the file left them: loading the dump derives them again, from the vehicle it then holds. ``derived``: with
        the derived numbers instead (what is flown, for a report)."""
        data = super().model_dump(**kwargs)
        if derived:
            return data
        sections: dict[str, list[tuple[str, object, object]]] = {}
        for dotted, value in self._derived.items():
            flown, dumped = value if isinstance(value, tuple) else (value, None)
            sections.setdefault(dotted.rpartition(".")[0], []).append((dotted.rpartition(".")[2], flown, dumped))
        for section, items in sections.items():
            node = data
            for part in section.split("."):
                node = node.get(part) if isinstance(node, dict) else None
            # a section changed since (a tuning candidate) keeps all its numbers: its derived keys depend on the
            # ones given (Ki on K and P), so leaving some out would not give back the same section
            if isinstance(node, dict) and all(node.get(k) == v and _get(self, f"{section}.{k}".strip(".")) == v
                                              for k, v, _ in items):
                for k, _, dumped in items:
                    node[k] = dumped
        return data

    @property
    def derived_keys(self) -> list[str]:
        """The keys the scenario left out (or gave in paper-vehicle units), filled from its vehicle (dotted, e.g.
        ``controller.pid.K_nm``, ``env.termination.max_rate_deg_s``)."""
        return sorted(k for k, v in self._derived.items() if _get(self, k) == (v[0] if isinstance(v, tuple) else v))

    @property
    def vehicle(self) -> Vehicle:
        """The quantities the vehicle-derived defaults come from (:mod:`attitude_rl.config.vehicle`)."""
        return vehicle_of(self.spacecraft, self.wheels, self.simulation, self.sensors)


def _get(obj, dotted: str):
    for part in dotted.split("."):
        obj = getattr(obj, part)
    return obj


def _derived_values(given: ControllerConfig, filled: ControllerConfig) -> dict[str, float]:
    """``{"controller.<key>": value}`` of each key None in ``given`` and set in ``filled``."""
    out = {}
    a, b = given.model_dump(), filled.model_dump()
    for key, value in b.items():
        if isinstance(value, dict):
            out.update({f"controller.{key}.{k}": v for k, v in value.items()
                        if a[key].get(k) is None and v is not None})
        elif a.get(key) is None and value is not None:
            out[f"controller.{key}"] = value
    return out


def _fill(section: StrictModel, values: dict) -> StrictModel:
    """``section`` with the keys it leaves as None set to ``values``'."""
    missing = {k: v for k, v in values.items() if getattr(section, k) is None}
    return section.model_copy(update=missing) if missing else section


def derive_controller(sc: Scenario) -> ControllerConfig:
    """``sc.controller`` with every key the scenario left out filled from its vehicle (a number given wins)."""
    c = sc.controller
    fields = [c.K_nm, c.P_nms, c.fdir.threshold_nm, c.fdir.persistence_s, c.momentum_management.gain_per_s,
              *(getattr(c.pid, k) for k in ("K_nm", "P_nms", "Ki", "integral_limit", "bias_time_s",
                                            "estimation_window_s", "persistence_s", "null_space_gain_nms"))]
    if all(f is not None for f in fields):
        return c
    v = sc.vehicle
    pid = _fill(c.pid, pid_defaults(v, c.pid.K_nm, c.pid.P_nms, c.pid.Ki))
    return _fill(c, pd_defaults(v)).model_copy(update={
        "pid": pid, "fdir": _fill(c.fdir, fdir_defaults(v)),
        "momentum_management": _fill(c.momentum_management, {"gain_per_s": dumping_gain_per_s(v)})})


def ensure_derived(sc: Scenario) -> Scenario:
    """``sc``, or when a section was swapped in after loading (``model_copy``) with vehicle-sized keys left None,
    ``sc`` validated again so that they are derived from its vehicle."""
    env = sc.env
    missing = any(getattr(getattr(env, section) if section else env, key) is None for section, key in TASK_KEYS)
    c = sc.controller
    missing |= any(v is None for v in (c.K_nm, c.P_nms, c.pid.K_nm, c.fdir.threshold_nm))
    return type(sc).model_validate(sc.model_dump()) if missing else sc


def derive_env(sc: Scenario) -> tuple[EnvConfig, dict]:
    """``sc.env`` with its vehicle-sized keys (:data:`~attitude_rl.config.vehicle.TASK_KEYS`) in the vehicle's
    units: a key left out is the paper vehicle's number scaled; a key given is used as given, or scaled too when
    ``env.in_reference_units``. Also ``{"env.<key>": (flown, dumped)}`` for the dump (None for a derived key, the
    number as given for a scaled one)."""
    env = sc.env
    scales = task_scales(sc.spacecraft, sc.wheels, sc.simulation, sc.controller.pid,
                         direct=env.action_mode == "direct")
    updates: dict[str, dict] = {}
    record = {}
    for (section, key), (reference, _) in TASK_KEYS.items():
        node = getattr(env, section) if section else env
        given = getattr(node, key)
        if given is not None and not env.in_reference_units:
            continue
        value = scaled(reference if given is None else given, (section, key), scales)
        updates.setdefault(section, {})[key] = value
        record["env." + (f"{section}.{key}" if section else key)] = (value, given)
    top = updates.pop("", {})
    if env.in_reference_units and env.disturbance_rejection_s is not None:
        # the observer's time constant in the paper vehicle's control periods (its rate noise is per period)
        tau = env.disturbance_rejection_s * sc.simulation.control_period_s / REFERENCE_CONTROL_PERIOD_S
        top["disturbance_rejection_s"] = tau
        record["env.disturbance_rejection_s"] = (tau, env.disturbance_rejection_s)
    if env.in_reference_units and env.episode.mode == "train":
        for key, own in own_case_coverage(sc).items():
            given = getattr(env.episode, key)
            flown = updates.get("episode", {}).get(key, given)
            if own > flown:
                updates.setdefault("episode", {})[key] = own
                dotted = f"env.episode.{key}"
                record[dotted] = (own, record.get(dotted, (None, given))[1])  # the number as the file gave it
        kinds = list(env.episode.fault_kinds)
        missing = [k for k in own_fault_kinds(sc) if k not in kinds]
        if missing:
            updates.setdefault("episode", {})["fault_kinds"] = kinds + missing
            record["env.episode.fault_kinds"] = (kinds + missing, kinds)
    sections = {name: getattr(env, name).model_copy(update=values) for name, values in updates.items()}
    return env.model_copy(update={**sections, **top}), record


def own_fault_kinds(sc: Scenario) -> list[str]:
    """The kinds of the scenario's own faults, in order of appearance: a task in reference units trains on them
    beside its configured ``episode.fault_kinds`` (the 150 kg vehicle's own case is a friction fault; the configs'
    kinds are the paper's, unresponsive only). On the paper vehicle (RW0 unresponsive) nothing changes."""
    return list(dict.fromkeys(f.kind for f in sc.faults))


def own_case_coverage(sc: Scenario) -> dict[str, float]:
    """What the training episodes must reach to cover the scenario's own case: its initial attitude error (deg,
    rounded up to a whole degree) and its largest initial body-rate component (deg/s). A task given in reference
    units (``env.in_reference_units``) widens ``episode.max_initial_angle_deg`` and ``max_initial_rate_deg_s`` to
    them, so a vehicle whose own case starts farther out than the paper vehicle's trains where it will fly; on the
    paper vehicle (37 deg, 0.17 deg/s against 60 deg, 0.2 deg/s) nothing changes."""
    def quaternion(sigma) -> np.ndarray:
        s = np.asarray(sigma, float)
        s2 = float(s @ s)
        return np.concatenate([[1.0 - s2], 2.0 * s]) / (1.0 + s2)

    # the angle between the initial attitude and the target: 2 acos |q_RN . q_BN| (numpy only: config's layer)
    cos_half = min(1.0, abs(float(quaternion(sc.initial.sigma_BN) @ quaternion(sc.target.sigma_RN))))
    angle = float(math.ceil(math.degrees(2.0 * math.acos(cos_half)) - 1e-9))
    rate = float(np.degrees(np.max(np.abs(np.asarray(sc.initial.omega_BN_B_rads, float)))))
    return {"max_initial_angle_deg": min(180.0, angle), "max_initial_rate_deg_s": rate}


def check_wheel_mass(spacecraft: SpacecraftConfig, wheels: WheelsConfig) -> None:
    """Refuse a spacecraft lighter than its own wheels: ``inertia_kgm2`` (wheels included, as Basilisk defines it)
    must exceed the wheels' spin inertia along every direction, ``sum_i Js_i g_i g_i^T``."""
    js = wheels.per_wheel("js_kgm2")
    G = wheels.gs_B
    J_w = (G.T * js) @ G
    margin = np.linalg.eigvalsh(np.asarray(spacecraft.inertia_kgm2, float) - J_w)
    if margin.min() <= 0.0:
        raise ValueError(f"spacecraft.inertia_kgm2 (smallest principal moment "
                         f"{np.linalg.eigvalsh(np.asarray(spacecraft.inertia_kgm2, float)).min():.4g} kg m^2) does not "
                         f"exceed the wheels' own spin inertia (wheels.js_kgm2 {js.tolist()} along their axes, up to "
                         f"{np.linalg.eigvalsh(J_w).max():.4g} kg m^2): the inertia includes the wheels, so it must "
                         "be larger")


def check_fault_overlap(faults) -> None:
    """One fault per wheel at a time: two active together would act in list order (silently). Consecutive
    faults on a wheel (the first with ``end_s`` <= the next one's ``start_s``) are allowed."""
    by_wheel: dict[int, list[tuple[int, FaultConfig]]] = {}
    for k, f in enumerate(faults):
        by_wheel.setdefault(f.wheel, []).append((k, f))
    for wheel, items in by_wheel.items():
        items.sort(key=lambda kf: kf[1].start_s)
        for (i, a), (j, b) in zip(items[:-1], items[1:], strict=True):
            end = float("inf") if a.end_s is None else a.end_s
            if b.start_s < end:
                raise ValueError(f"faults.{j}: overlaps faults.{i} on wheel {wheel} ({a.kind} from {a.start_s:g} s "
                                 f"{'on' if a.end_s is None else f'to {a.end_s:g} s'}, {b.kind} from {b.start_s:g} s); "
                                 "a wheel has one fault at a time: end the first (end_s) before the next starts")
