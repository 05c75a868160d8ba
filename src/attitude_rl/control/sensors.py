"""What flight software is allowed to see: a measurement, never the truth model's internals."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from attitude_rl.dynamics.linalg import norm
from attitude_rl.dynamics.mrp import mrp_add


@dataclass(frozen=True)
class Measurement:
    """Sensor output at time ``t_s`` (ideal sensors: attitude, body rate, wheel speeds relative to the body)."""

    t_s: float
    sigma_BN: np.ndarray
    omega_BN_B: np.ndarray
    Omega: np.ndarray

    @classmethod
    def from_plant(cls, plant, index: int = 0) -> Measurement:
        return cls(t_s=plant.t_s, sigma_BN=plant.sigma_BN[index], omega_BN_B=plant.omega_BN_B[index],
                   Omega=plant.Omega[index])


ARCSEC = np.pi / (180.0 * 3600.0)


class SensorModel:
    """Star tracker and gyro of a :class:`~attitude_rl.config.scenario.SensorsConfig` (ideal by default)."""

    def __init__(self, cfg):
        self.cfg = cfg
        self.rng = np.random.default_rng(cfg.seed)
        self.bias = np.asarray(cfg.gyro_bias_rad_s, float)

    def measure(self, plant, index: int = 0) -> Measurement:
        m = Measurement.from_plant(plant, index)
        if self.cfg.ideal:
            return m
        # a small rotation of angle vector theta composed with the truth: its MRP is tan(|theta|/4) theta/|theta|
        theta = self.rng.normal(0.0, self.cfg.star_tracker_noise_arcsec * ARCSEC, 3)
        n = norm(theta)
        noise = math.tan(n / 4.0) * theta / n if n > 0 else np.zeros(3)
        sigma = mrp_add(m.sigma_BN, noise)  # [B'N] = [B'B][BN]
        omega = m.omega_BN_B + self.bias + self.rng.normal(0.0, self.cfg.gyro_noise_rad_s, 3)
        return Measurement(t_s=m.t_s, sigma_BN=sigma, omega_BN_B=omega, Omega=m.Omega)
