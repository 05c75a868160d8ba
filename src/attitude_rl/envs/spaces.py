"""Observation scaling and batched attitude-error helpers shared by the environments.

Scaling: a component ``x`` is observed as ``asinh(x / x0) / asinh(x_fs / x0)`` with ``x0`` the resolution that
must stay visible and ``x_fs`` the full scale. It is linear (slope ``1 / (x0 asinh(x_fs / x0))``) below ``x0``
and logarithmic above, so with ``x0 = tan(0.01 deg / 4)`` and ``x_fs = 1`` both a 0.01 deg jitter (obs ~0.09)
and a 90 deg slew (obs ~0.88) are of order 0.1 to 1 for a network, where a linear scale would put 0.01 deg at
1e-4. Rates use ``x0 = 1e-4 deg/s``, ``x_fs = 0.1 rad/s``. Observations are clipped to +-1.5 (float32). The
observation itself is built in :mod:`attitude_rl.policy.observation`.
"""

from __future__ import annotations

import numpy as np

from attitude_rl.dynamics.mrp import error_angle_deg, mrp_sub_rows
from attitude_rl.policy.observation import OBS_CLIP

__all__ = ["OBS_CLIP", "error_angle_deg", "mrp_sub_batch"]



def mrp_sub_batch(sigma_BN: np.ndarray, sigma_RN: np.ndarray) -> np.ndarray:
    """Relative attitude ``sigma_BR`` (short set) for arrays of shape (..., 3), as Basilisk's ``subMRP``."""
    s1 = np.asarray(sigma_BN, float)
    shape = np.broadcast_shapes(s1.shape, np.shape(sigma_RN))
    a = np.ascontiguousarray(np.broadcast_to(s1, shape).reshape(-1, 3))
    b = np.ascontiguousarray(np.broadcast_to(np.asarray(sigma_RN, float), shape).reshape(-1, 3))
    out = np.empty_like(a)
    mrp_sub_rows(a, b, out)
    return out.reshape(shape)


def refuse_reset_options(options: dict | None) -> None:
    """``reset(options=...)``: these environments take none (the episode distribution is the config's
    ``env.episode``), so an option is refused rather than ignored without a word."""
    if options:
        raise ValueError(f"reset options {sorted(map(str, options))}: this environment takes none; the episodes it "
                         "draws are set by its config (env.episode: initial errors, fault kinds and probability)")
