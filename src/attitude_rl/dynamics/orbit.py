"""Two-body orbit from Keplerian elements, with Basilisk's Earth constants."""

from __future__ import annotations

import math

import numpy as np

MU_EARTH = 3.98600436e14  # m^3/s^2, Basilisk's MU_EARTH (3.986004415e14 in some tables; we follow Basilisk)
REQ_EARTH = 6378.1366e3  # m, Basilisk's REQ_EARTH


def elements_to_rv(orbit, mu: float = MU_EARTH) -> tuple[np.ndarray, np.ndarray]:
    """Inertial position and velocity (m, m/s) from an :class:`OrbitConfig` (as Basilisk's ``elem2rv``).

    ``altitude_km`` is the altitude of the semi-major axis: ``a = REQ_EARTH + altitude``.
    """
    a = REQ_EARTH + orbit.altitude_km * 1e3
    e = orbit.eccentricity
    i, Om, w, f = (math.radians(x) for x in (orbit.inclination_deg, orbit.raan_deg, orbit.arg_periapsis_deg,
                                           orbit.true_anomaly_deg))
    p = a * (1.0 - e * e)
    r = p / (1.0 + e * math.cos(f))
    theta = w + f
    cO, sO, ci, si, ct, st = math.cos(Om), math.sin(Om), math.cos(i), math.sin(i), math.cos(theta), math.sin(theta)
    r_N = r * np.array([cO * ct - sO * st * ci, sO * ct + cO * st * ci, st * si])
    k = -math.sqrt(mu / p)
    cw, sw = math.cos(w), math.sin(w)
    v_N = k * np.array([
        cO * (st + e * sw) + sO * (ct + e * cw) * ci,
        sO * (st + e * sw) - cO * (ct + e * cw) * ci,
        -(ct + e * cw) * si,
    ])
    return r_N, v_N


def position_at(orbit, t_s: float, mu: float = MU_EARTH) -> np.ndarray:
    """Two-body position (m, N) at ``t_s`` after the epoch of an :class:`OrbitConfig` (Kepler's equation by
    Newton's method): what the truth model integrates, to the integrator's error, without perturbations."""
    a = REQ_EARTH + orbit.altitude_km * 1e3
    e = orbit.eccentricity
    f0 = math.radians(orbit.true_anomaly_deg)
    E0 = 2.0 * math.atan2(math.sqrt(1.0 - e) * math.sin(f0 / 2.0), math.sqrt(1.0 + e) * math.cos(f0 / 2.0))
    M = E0 - e * math.sin(E0) + math.sqrt(mu / a**3) * t_s
    E = M
    for _ in range(30):
        E -= (E - e * math.sin(E) - M) / (1.0 - e * math.cos(E))
    f = 2.0 * math.atan2(math.sqrt(1.0 + e) * math.sin(E / 2.0), math.sqrt(1.0 - e) * math.cos(E / 2.0))
    return elements_to_rv(orbit.model_copy(update={"true_anomaly_deg": math.degrees(f)}), mu)[0]
