"""Observation scaling and batched attitude-error helpers shared by the environments.

Scaling: a component ``x`` is observed as ``asinh(x / x0) / asinh(x_fs / x0)`` with ``x0`` the resolution that
must stay visible and ``x_fs`` the full scale. It is linear (slope ``1 / (x0 asinh(x_fs / x0))``) below ``x0``
and logarithmic above, so with ``x0 = tan(0.01 deg / 4)`` and ``x_fs = 1`` both a 0.01 deg jitter (obs ~0.09)
and a 90 deg slew (obs ~0.88) are of order 0.1 to 1 for a network, where a linear scale would put 0.01 deg at
1e-4. Rates use ``x0 = 1e-4 deg/s``, ``x_fs = 0.1 rad/s``. Observations are clipped to +-1.5 (float32).
"""

from __future__ import annotations

import numpy as np

OBS_CLIP = 1.5


def log_scale(x: np.ndarray, resolution: float, full_scale: float) -> np.ndarray:
    return np.arcsinh(x / resolution) / np.arcsinh(full_scale / resolution)


def mrp_sub_batch(sigma_BN: np.ndarray, sigma_RN: np.ndarray) -> np.ndarray:
    """Relative attitude ``sigma_BR`` (short set) for arrays of shape (..., 3), as Basilisk's ``subMRP``."""
    s1 = np.asarray(sigma_BN, float)
    s2 = np.broadcast_to(np.asarray(sigma_RN, float), s1.shape)
    n1 = np.sum(s1 * s1, -1, keepdims=True)
    n2 = np.sum(s2 * s2, -1, keepdims=True)
    den = 1.0 + n1 * n2 + 2.0 * np.sum(s1 * s2, -1, keepdims=True)
    near = np.abs(den) < 1e-5  # near 360 deg: use the shadow set of the first
    if np.any(near):
        s1 = np.where(near, -s1 / n1, s1)
        n1 = np.sum(s1 * s1, -1, keepdims=True)
        den = 1.0 + n1 * n2 + 2.0 * np.sum(s1 * s2, -1, keepdims=True)
    out = ((1.0 - n2) * s1 - (1.0 - n1) * s2 + 2.0 * np.cross(s1, s2)) / den
    o2 = np.sum(out * out, -1, keepdims=True)
    return np.where(o2 > 1.0, -out / o2, out)


def error_angle_deg(sigma_BR: np.ndarray) -> np.ndarray:
    """Principal angle ``4 atan |sigma|`` in degrees of short-set MRPs, shape (...)."""
    return np.degrees(4.0 * np.arctan(np.linalg.norm(sigma_BR, axis=-1)))
