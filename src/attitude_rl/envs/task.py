"""The attitude MDP for ``n`` spacecraft at once: the one implementation behind :class:`AttitudeEnv` (n = 1),
:class:`AttitudeGoalEnv` and the vectorised env. It owns a plant (the truth), the flight software that an
agent is allowed to rely on (wheel FDIR: its failure flags, never the truth's), episode bookkeeping, the
observation and the reward."""

from __future__ import annotations

import numpy as np
from numba import njit

from attitude_rl.config.scenario import Scenario, ensure_derived
from attitude_rl.control.fdir import WheelFaultDetector
from attitude_rl.control.sensors import ARCSEC, Measurement
from attitude_rl.dynamics.mrp import mrp_add, mrp_sub_rows
from attitude_rl.dynamics.plant import SpacecraftPlant
from attitude_rl.envs.episodes import Episode, randomises_plant, sample_episode
from attitude_rl.envs.rewards import N_TERMS, kernel_args, reward_terms, terms_kernel
from attitude_rl.envs.spaces import error_angle_deg, mrp_sub_batch
from attitude_rl.policy.action_layer import ActionLayer, pid_base
from attitude_rl.policy.observation import build_observation, feature_dim
from attitude_rl.policy.wheel_geometry import WheelGeometry
from attitude_rl.units import RPM


class AttitudeTask:
    """:param scenario: plant, faults, timing and the ``env`` section; :param n: spacecraft;
    :param backend: ``"numba"`` (the project's truth model) or ``"basilisk"`` (n = 1 only)."""

    def __init__(self, scenario: Scenario, n: int = 1, backend: str = "numba"):
        if backend not in ("numba", "basilisk"):
            raise ValueError(f"unknown backend {backend!r}; allowed: numba, basilisk")
        if backend == "basilisk" and n != 1:
            raise ValueError("the Basilisk backend steps one spacecraft")
        if backend == "basilisk" and scenario.magnetorquers is not None:  # its env has no magnetometer yet
            raise ValueError("the Basilisk env backend does not fly torque bars (magnetorquers); use the numba one, "
                             "or a scenario without them")
        self.scenario = sc = ensure_derived(scenario)
        self.cfg = sc.env
        self.n = n
        self.backend = backend
        w = sc.wheels
        self.n_wheels = w.n_wheels
        self.max_torque_nm = w.per_wheel("max_torque_nm")
        self.max_speed_rads = w.per_wheel("max_speed_rpm") * RPM
        self.backup = list(w.backup)
        self.plant = SpacecraftPlant.from_scenario(sc, n=n) if backend == "numba" else None
        self._bsk = None
        self.pid = pid_base(sc, [sc] * n)
        # the flight software's one wheel FDIR: the pid-fdir base's own, else the env's
        self.fdir = self.pid.fdir if self.pid is not None else WheelFaultDetector.from_scenario(sc, n=n)
        self.action_layer = ActionLayer.from_scenario(sc)
        self._u_base: np.ndarray | None = None  # the pid-fdir base's torques for the next step (flight mode)
        # sensors of each episode (star tracker arcsec, gyro noise rad/s, gyro bias rad/s); ideal: no draws at all
        self._st_arcsec = np.zeros(n)
        self._gyro_sigma = np.zeros(n)
        self._gyro_bias = np.zeros((n, 3))
        self._noise_rng: np.random.Generator | None = None
        self._noisy = False  # some episode's sensors are not ideal
        self._randomised = randomises_plant(self.cfg.episode) and self.plant is not None
        self.period_s = sc.simulation.control_period_s
        self.hold_steps = self.cfg.action_hold_steps or 1  # control periods per decision
        self.decision_period_s = self.period_s * self.hold_steps
        self.sigma_RN = np.zeros((n, 3))
        self.steps = np.zeros(n, np.int64)
        self.max_steps = np.zeros(n, np.int64)
        self.t_reset = np.zeros(n)
        self.e_prev_deg = np.zeros(n)
        self.prev_action = np.zeros((n, self.n_wheels), np.float32)
        frac = self.cfg.termination.wheel_speed_fraction
        self._wheel_limit_rads = self.max_speed_rads * frac if frac is not None else np.full(self.n_wheels, np.inf)
        self.obs_dim = 6 + feature_dim(self.cfg.observation.features, self.n_wheels)
        self.geometry = (WheelGeometry.from_scenario(sc) if "wheel_geometry" in self.cfg.observation.features
                         else None)
        self._sigma_BN = np.zeros((n, 3))
        self._omega = np.zeros((n, 3))
        self._Omega = np.zeros((n, self.n_wheels))
        self._sigma_BR = np.zeros((n, 3))  # of the truth (the reward's)
        self._meas = Measurement(0.0, self._sigma_BN, self._omega, self._Omega)  # what flight software sees
        self._meas_sigma_BR = self._sigma_BR

    # --- state ---------------------------------------------------------------------------------------
    @property
    def t_s(self) -> float:
        if self.plant is not None:
            return self.plant.t_s
        return 0.0 if self._bsk is None else self._bsk.t_s

    def _read_state(self) -> None:
        if self.plant is not None:
            X = self.plant.X
            self._sigma_BN = X[0:3].T.copy()
            self._omega = X[3:6].T.copy()
            self._Omega = X[12:12 + self.n_wheels].T.copy()
        else:
            s, w, O = self._bsk.state
            self._sigma_BN, self._omega, self._Omega = s[None], w[None], O[None]
        self._measure()

    def _measure(self) -> None:
        """The sensors' view of the state just read (the truth itself when every episode's sensors are ideal)."""
        sigma, omega = self._sigma_BN, self._omega
        if self._noisy:
            rng = self._noise_rng
            theta = rng.normal(size=(self.n, 3)) * (self._st_arcsec * ARCSEC)[:, None]
            omega = omega + self._gyro_bias + rng.normal(size=(self.n, 3)) * self._gyro_sigma[:, None]
            sigma = np.empty_like(sigma)
            _star_tracker(self._sigma_BN, theta, sigma)
        B = self.plant.magnetic_field_B() if self.plant is not None and self.plant.has_bars else None
        self._meas = Measurement(self.t_s, sigma, omega, self._Omega, B)

    def _after_measurement(self) -> None:
        """The measured attitude error, and the pid-fdir base's torques for the next step."""
        self._meas_sigma_BR = (self._sigma_BR if self._meas.sigma_BN is self._sigma_BN
                               else mrp_sub_batch(self._meas.sigma_BN, self.sigma_RN))
        if self.pid is not None:
            self._u_base = self.pid.command(self._meas)

    @property
    def base_torque_nm(self) -> np.ndarray | None:
        """The ``pid-fdir`` base's wheel torques (n, n_wheels) for the next step (flight mode), else None."""
        return self._u_base

    @property
    def measured_sigma_BR(self) -> np.ndarray:
        """The attitude error (n, 3) as the flight software measures it now."""
        return self._meas_sigma_BR

    @property
    def measurement(self) -> Measurement:
        """What the flight software (policy, base controller, FDIR) sees now: the truth through the episode's
        sensors."""
        return self._meas

    @property
    def fsw_failed(self) -> np.ndarray:
        """Wheels the flight software believes failed (from FDIR), shape (n, n_wheels)."""
        return self.fdir.failed

    # --- episodes ------------------------------------------------------------------------------------
    def reset(self, index: np.ndarray, rngs: list[np.random.Generator]) -> None:
        """Start new episodes for the spacecraft in ``index`` (one generator each)."""
        for k, rng in zip(index, rngs, strict=True):
            self._start(int(k), sample_episode(self.scenario, rng))
        self.action_layer.reset_rows(np.asarray(index, np.int64))
        self._noisy = bool(self._st_arcsec.any() or self._gyro_sigma.any() or self._gyro_bias.any())
        if self._noisy and self._noise_rng is None:
            self._noise_rng = np.random.default_rng(rngs[0].integers(2**63))  # seeded by the first env's stream
        self._read_state()
        self._sigma_BR = mrp_sub_batch(self._sigma_BN, self.sigma_RN)
        self.e_prev_deg[index] = error_angle_deg(self._sigma_BR[index])
        m = self._meas
        self.fdir.restart(index, self.t_s, m.omega_BN_B[index], m.Omega[index])
        if self.pid is not None:
            self.pid.reset_rows(index)
        self._after_measurement()

    def _start(self, k: int, ep: Episode) -> None:
        t0 = self.t_s
        if self.backend == "basilisk":
            from attitude_rl.backends.basilisk import BasiliskPlant

            sc = self.scenario.model_copy(update={
                "initial": self.scenario.initial.model_copy(update={"sigma_BN": ep.sigma_BN.tolist(),
                                                                    "omega_BN_B_rads": ep.omega_BN_B.tolist()}),
                "wheels": self.scenario.wheels.model_copy(update={"initial_speed_rpm": (ep.Omega / RPM).tolist()}),
                "faults": ep.faults,
            })
            self._bsk = BasiliskPlant(sc, r_N=ep.r_N, v_N=ep.v_N)
            self._bsk_faults = list(ep.faults)
            t0 = 0.0
        else:
            self.plant.set_state(ep.sigma_BN, ep.omega_BN_B, ep.Omega, ep.r_N, ep.v_N, index=slice(k, k + 1))
            if self._randomised:
                self.plant.set_params(ep.plant or self.plant.params, index=slice(k, k + 1))
            shifted = [f.model_copy(update={"start_s": f.start_s + t0,
                                            "end_s": None if f.end_s is None else f.end_s + t0}) for f in ep.faults]
            self.plant.set_faults(shifted, index=slice(k, k + 1))
        self.sigma_RN[k] = ep.sigma_RN
        self.steps[k] = 0
        self.max_steps[k] = ep.steps
        self.t_reset[k] = t0
        self.prev_action[k] = 0.0
        self._st_arcsec[k], self._gyro_sigma[k] = ep.star_tracker_noise_arcsec, ep.gyro_noise_rad_s
        self._gyro_bias[k] = ep.gyro_bias_rad_s

    # --- stepping ------------------------------------------------------------------------------------
    def step(self, action: np.ndarray):
        """Apply normalised actions (n, n_wheels) for ``hold_steps`` control periods; returns ``(reward, terms,
        terminated, truncated, applied)``: the reward and the loss-of-control test at the end of the hold, from the
        error at its start (so a decision is judged as one step of the paper's MDP)."""
        m = self._meas
        action = np.asarray(action, np.float32)
        if action.size != self.n * self.n_wheels:
            raise ValueError(f"an action is one entry per wheel ({self.n_wheels}) for each of the {self.n} "
                             f"spacecraft; got an array of shape {action.shape}")
        action = action.reshape(self.n, self.n_wheels)
        if not np.isfinite(action).all():  # it would reach the wheels as a NaN torque and the truth model diverge
            k = int(np.flatnonzero(~np.isfinite(action).all(axis=1))[0])
            raise ValueError(f"the action of spacecraft {k} at t = {m.t_s:.3f} s is not finite: {action[k].tolist()}")
        for j in range(self.hold_steps):  # the action held for hold_steps control periods, its layer every period
            if j:
                self._sigma_BR = mrp_sub_batch(self._sigma_BN, self.sigma_RN)
                self._after_measurement()
                m = self._meas
            a, u = self.action_layer(action, self.fdir.failed,
                                     self._Omega, self._meas_sigma_BR, m.omega_BN_B, m.t_s, self._u_base,
                                     None if self.pid is None else self.pid.available)
            self.fdir.commanded(u)  # what was really commanded (in flight mode: the base's torques plus the residual)
            dipole = self.pid.dipole_Am2 if self.pid is not None and self._meas.B_B_T is not None else None
            if self.plant is not None:
                self.plant.advance(u, dipole_Am2=dipole)  # the bars: the pid-fdir base's momentum management
            else:
                self._bsk.step(u[0], None if dipole is None else dipole[0])
            self._read_state()
            m = self._meas
            if self.pid is not None:
                self.pid.observe(m)  # its FDIR update, accommodation and declarations
            else:
                self.fdir.update(m.t_s, m.omega_BN_B, m.Omega)
        r = self.cfg.reward
        term = self.cfg.termination
        e = np.empty(self.n)
        terms = np.empty((self.n, N_TERMS))
        terminated = np.empty(self.n, np.bool_)
        _evaluate(self._sigma_BN, self._omega, self.sigma_RN, self.e_prev_deg, a, self.prev_action,
                  *kernel_args(r, term), term.max_rate_deg_s, self._wheel_limit_rads, self._Omega, self._sigma_BR, e,
                  terms, terminated)
        self._after_measurement()
        reward = terms[:, 0] + terms[:, 1] + terms[:, 2] + terms[:, 3]
        self.e_prev_deg = e
        self.prev_action = a
        self.steps += self.hold_steps  # control periods
        truncated = (self.steps >= self.max_steps) & ~terminated
        return reward, dict(zip(reward_terms(r.kind), terms.T, strict=True)), terminated, truncated, a

    # --- observation ---------------------------------------------------------------------------------
    def observation(self) -> np.ndarray:
        """``[sigma_BR, omega_BR, *features]`` scaled (see :mod:`attitude_rl.policy.observation`), float32 (n, dim)."""
        m = self._meas
        return build_observation(self.cfg.observation, self._meas_sigma_BR, m.omega_BN_B, m.Omega,
                                 self.max_speed_rads, self.fdir.failed, self.prev_action, self.geometry)


@njit(cache=True)
def _star_tracker(sigma_BN, theta, out):
    """Rows ``out[k]``: the true attitude seen through a small rotation of angle vector ``theta[k]`` (rad), as
    :class:`~attitude_rl.control.sensors.SensorModel`: ``[B'N] = [B'B][BN]``."""
    for k in range(sigma_BN.shape[0]):
        t = theta[k]
        n = np.sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2])
        noise = np.tan(n / 4.0) * t / n if n > 0 else np.zeros(3)
        out[k] = mrp_add(sigma_BN[k], noise)


@njit(cache=True)
def _evaluate(sigma_BN, omega, sigma_RN, e_prev, action, prev_action, kind, rate_limit, penalty, accuracy,
              bonus, effort_weight, rate_weight, rate_resolution, alive, max_rate, wheel_limit, Omega, sigma_BR, e,
              terms, terminated):
    """One compiled pass after a step: attitude error, reward terms and the loss-of-control test (the body rate;
    a wheel at ``wheel_limit`` only where ``termination.wheel_speed_fraction`` is set, else infinite)."""
    mrp_sub_rows(sigma_BN, sigma_RN, sigma_BR)
    rate = np.empty(sigma_BN.shape[0])
    for i in range(sigma_BN.shape[0]):
        e[i] = np.degrees(4.0 * np.arctan(np.sqrt(sigma_BR[i, 0] ** 2 + sigma_BR[i, 1] ** 2 + sigma_BR[i, 2] ** 2)))
        rate[i] = np.degrees(np.sqrt(omega[i, 0] ** 2 + omega[i, 1] ** 2 + omega[i, 2] ** 2))
        lost = rate[i] > max_rate
        for j in range(Omega.shape[1]):
            lost |= abs(Omega[i, j]) >= wheel_limit[j]
        terminated[i] = lost
    terms_kernel(e_prev, e, rate, action, prev_action, kind, rate_limit, penalty, accuracy, bonus, effort_weight,
                 rate_weight, rate_resolution, alive, terms)
