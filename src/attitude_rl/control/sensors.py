"""What flight software is allowed to see: a measurement, never the truth model's internals."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from attitude_rl.dynamics.linalg import norm
from attitude_rl.dynamics.mrp import mrp_add


@dataclass(frozen=True)
class Measurement:
    """Sensor output at time ``t_s`` (ideal sensors: attitude, body rate, wheel speeds relative to the body;
    ``B_B_T`` the magnetometer's field in body axes, T, on a spacecraft with torque bars, else None)."""

    t_s: float
    sigma_BN: np.ndarray
    omega_BN_B: np.ndarray
    Omega: np.ndarray
    B_B_T: np.ndarray | None = None

    @classmethod
    def from_plant(cls, plant, index: int = 0) -> Measurement:
        B = plant.magnetic_field_B(index) if getattr(plant, "has_bars", False) else None
        return cls(t_s=plant.t_s, sigma_BN=plant.sigma_BN[index], omega_BN_B=plant.omega_BN_B[index],
                   Omega=plant.Omega[index], B_B_T=B)


ARCSEC = np.pi / (180.0 * 3600.0)


class SensorModel:
    """Star tracker and gyro of a :class:`~attitude_rl.config.scenario.SensorsConfig` (ideal by default), for
    one spacecraft or a batch: ``cfgs`` one config per spacecraft (each with its own noise stream, seeded by
    its ``seed``; the same numbers as the spacecraft flown alone)."""

    def __init__(self, cfg, *more):
        self.cfgs = [cfg, *more]
        self.rngs = [np.random.default_rng(c.seed) for c in self.cfgs]
        self.ideal = all(c.ideal for c in self.cfgs)
        # the magnetometer's own streams: the attitude sensors draw the numbers they drew without one
        self.mag_rngs = [np.random.default_rng([c.seed, 1]) for c in self.cfgs]

    def _magnetometer(self, plant) -> np.ndarray | None:
        """The field in B (n, 3), T, with each spacecraft's noise; None without torque bars."""
        if not getattr(plant, "has_bars", False):
            return None
        B = plant.magnetic_field_B()
        for k in range(len(self.cfgs)):
            B[k] += self._magnetometer_noise(k)
        return B

    def _magnetometer_noise(self, k: int) -> np.ndarray | float:
        """Spacecraft ``k``'s magnetometer noise, T (0 without: no draw from its stream)."""
        sd = self.cfgs[k].magnetometer_noise_nT
        return self.mag_rngs[k].normal(0.0, sd * 1e-9, 3) if sd > 0 else 0.0

    @property
    def cfg(self):
        return self.cfgs[0]

    def measure(self, plant, index: int = 0) -> Measurement:
        """Spacecraft ``index``'s measurement (vectors of shape (3,))."""
        m = Measurement.from_plant(plant, index)
        if m.B_B_T is not None:
            m = replace(m, B_B_T=m.B_B_T + self._magnetometer_noise(index))
        return m if self.cfgs[index].ideal else self._noisy(m, index)

    def measure_all(self, plant) -> Measurement:
        """Every spacecraft's measurement as rows (n, ...)."""
        m = Measurement(t_s=plant.t_s, sigma_BN=plant.sigma_BN.copy(), omega_BN_B=plant.omega_BN_B.copy(),
                        Omega=plant.Omega.copy(), B_B_T=self._magnetometer(plant))
        if self.ideal:
            return m
        for k, c in enumerate(self.cfgs):
            if not c.ideal:
                one = self._noisy(Measurement(m.t_s, m.sigma_BN[k], m.omega_BN_B[k], m.Omega[k]), k)
                m.sigma_BN[k], m.omega_BN_B[k] = one.sigma_BN, one.omega_BN_B
        return m

    def _noisy(self, m: Measurement, k: int) -> Measurement:
        cfg, rng = self.cfgs[k], self.rngs[k]
        # a small rotation of angle vector theta composed with the truth: its MRP is tan(|theta|/4) theta/|theta|
        theta = rng.normal(0.0, cfg.star_tracker_noise_arcsec * ARCSEC, 3)
        n = norm(theta)
        noise = math.tan(n / 4.0) * theta / n if n > 0 else np.zeros(3)
        sigma = mrp_add(m.sigma_BN, noise)  # [B'N] = [B'B][BN]
        omega = m.omega_BN_B + np.asarray(cfg.gyro_bias_rad_s, float) + rng.normal(0.0, cfg.gyro_noise_rad_s, 3)
        return Measurement(t_s=m.t_s, sigma_BN=sigma, omega_BN_B=omega, Omega=m.Omega, B_B_T=m.B_B_T)
