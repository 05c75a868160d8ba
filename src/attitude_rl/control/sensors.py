"""What flight software is allowed to see: a measurement, never the truth model's internals."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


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
