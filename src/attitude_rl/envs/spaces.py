"""Observation scaling and batched attitude-error helpers shared by the environments.

Scaling: a component ``x`` is observed as ``asinh(x / x0) / asinh(x_fs / x0)`` with ``x0`` the resolution that
must stay visible and ``x_fs`` the full scale. It is linear (slope ``1 / (x0 asinh(x_fs / x0))``) below ``x0``
and logarithmic above, so with ``x0 = tan(0.01 deg / 4)`` and ``x_fs = 1`` both a 0.01 deg jitter (obs ~0.09)
and a 90 deg slew (obs ~0.88) are of order 0.1 to 1 for a network, where a linear scale would put 0.01 deg at
1e-4. Rates use ``x0 = 1e-4 deg/s``, ``x_fs = 0.1 rad/s``. Observations are clipped to +-1.5 (float32).
"""

from __future__ import annotations

import numpy as np
from numba import njit

OBS_CLIP = 1.5


def log_scale(x: np.ndarray, resolution: float, full_scale: float) -> np.ndarray:
    return np.arcsinh(x / resolution) / np.arcsinh(full_scale / resolution)


@njit(cache=True)
def mrp_sub_rows(s1, s2, out):
    """``out[k] = sigma_BR`` of rows ``s1[k]`` (BN) and ``s2[k]`` (RN), short set."""
    for k in range(s1.shape[0]):
        a0, a1, a2 = s1[k, 0], s1[k, 1], s1[k, 2]
        b0, b1, b2 = s2[k, 0], s2[k, 1], s2[k, 2]
        n1 = a0 * a0 + a1 * a1 + a2 * a2
        n2 = b0 * b0 + b1 * b1 + b2 * b2
        den = 1.0 + n1 * n2 + 2.0 * (a0 * b0 + a1 * b1 + a2 * b2)
        if abs(den) < 1e-5:  # near 360 deg: use the shadow set of the first
            a0, a1, a2 = -a0 / n1, -a1 / n1, -a2 / n1
            n1 = a0 * a0 + a1 * a1 + a2 * a2
            den = 1.0 + n1 * n2 + 2.0 * (a0 * b0 + a1 * b1 + a2 * b2)
        o0 = ((1.0 - n2) * a0 - (1.0 - n1) * b0 + 2.0 * (a1 * b2 - a2 * b1)) / den
        o1 = ((1.0 - n2) * a1 - (1.0 - n1) * b1 + 2.0 * (a2 * b0 - a0 * b2)) / den
        o2 = ((1.0 - n2) * a2 - (1.0 - n1) * b2 + 2.0 * (a0 * b1 - a1 * b0)) / den
        oo = o0 * o0 + o1 * o1 + o2 * o2
        f = -1.0 / oo if oo > 1.0 else 1.0
        out[k, 0], out[k, 1], out[k, 2] = f * o0, f * o1, f * o2


def mrp_sub_batch(sigma_BN: np.ndarray, sigma_RN: np.ndarray) -> np.ndarray:
    """Relative attitude ``sigma_BR`` (short set) for arrays of shape (..., 3), as Basilisk's ``subMRP``."""
    s1 = np.asarray(sigma_BN, float)
    shape = np.broadcast_shapes(s1.shape, np.shape(sigma_RN))
    a = np.ascontiguousarray(np.broadcast_to(s1, shape).reshape(-1, 3))
    b = np.ascontiguousarray(np.broadcast_to(np.asarray(sigma_RN, float), shape).reshape(-1, 3))
    out = np.empty_like(a)
    mrp_sub_rows(a, b, out)
    return out.reshape(shape)


def error_angle_deg(sigma_BR: np.ndarray) -> np.ndarray:
    """Principal angle ``4 atan |sigma|`` in degrees of short-set MRPs, shape (...)."""
    return np.degrees(4.0 * np.arctan(np.linalg.norm(sigma_BR, axis=-1)))
