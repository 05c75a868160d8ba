"""What a policy sees: the observation ``[sigma_BR, omega_BN_B, *features]`` built from what flight software knows,
the one implementation for the training envs and for flight (:class:`~attitude_rl.policy.flight.PolicyController`).

Scaling: a component ``x`` is observed as ``asinh(x / x0) / asinh(x_fs / x0)`` with ``x0`` the resolution that
must stay visible and ``x_fs`` the full scale. It is linear (slope ``1 / (x0 asinh(x_fs / x0))``) below ``x0``
and logarithmic above, so with ``x0 = tan(0.01 deg / 4)`` and ``x_fs = 1`` both a 0.01 deg jitter (obs ~0.09)
and a 90 deg slew (obs ~0.88) are of order 0.1 to 1 for a network, where a linear scale would put 0.01 deg at
1e-4. Rates use ``x0 = 1e-4 deg/s``, ``x_fs = 0.1 rad/s``. Observations are clipped to +-1.5 (float32).

The goal env for HER (:mod:`attitude_rl.envs.goal_env`) observes the rest of this vector and a goal whose rate part
is bounded by ``OMEGA_BOUND``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

OBS_CLIP = 1.5  # observations are clipped to +-OBS_CLIP (float32)
OMEGA_BOUND = 10.0  # rad/s, bound of the rate part of the goal space


def feature_dim(features, n_wheels: int) -> int:
    """The observation's length after ``[sigma_BR, omega_BN_B]`` for ``features`` on ``n_wheels`` wheels."""
    return sum(8 * n_wheels if f == "wheel_geometry" else n_wheels for f in features)


def build_observation(o, sigma_BR, omega_BN_B, Omega, max_speed_rads, failed, prev_action,
                      geometry=None) -> np.ndarray:
    """The task's observation ``[sigma_BR, omega_BN_B, *features]`` (float32, (n, dim)) from what flight software
    knows: the attitude error, the measured rate and wheel speeds, its FDIR flags and its previous action. The
    one implementation, used by the envs and by :class:`~attitude_rl.policy.flight.PolicyController`.

    :param o: the ``env.observation`` section; :param geometry: the vehicle's
        :class:`~attitude_rl.policy.wheel_geometry.WheelGeometry` (for the ``wheel_geometry`` feature)
    """
    sigma_BR = np.atleast_2d(np.asarray(sigma_BR, float))
    n = sigma_BR.shape[0]
    parts = []
    for f in o.features:
        if f == "wheel_speeds":
            parts.append(np.atleast_2d(Omega) / max_speed_rads)
        elif f == "wheel_availability":
            parts.append((~np.atleast_2d(failed)).astype(float))
        elif f == "previous_action":
            parts.append(np.atleast_2d(prev_action).astype(float))
        elif f == "wheel_geometry":
            if geometry is None:
                raise ValueError("the wheel_geometry feature needs the vehicle's WheelGeometry")
            parts.append(geometry.features(np.broadcast_to(failed, (n, geometry.n))))
    out = np.empty((n, 6 + sum(p.shape[1] for p in parts)), np.float32)
    _scaled(sigma_BR, o.sigma_resolution, 1.0, out, 0)
    _scaled(np.atleast_2d(np.asarray(omega_BN_B, float)), o.omega_resolution_rads, o.omega_full_scale_rads, out, 3)
    col = 6
    for part in parts:
        out[:, col:col + part.shape[1]] = np.clip(part, -OBS_CLIP, OBS_CLIP)
        col += part.shape[1]
    return out


@njit(cache=True)
def _scaled(x, resolution, full_scale, out, col):
    """``out[:, col:col+3] = clip(asinh(x / resolution) / asinh(full_scale / resolution))`` (see
    the module docstring)."""
    k = 1.0 / np.arcsinh(full_scale / resolution)
    for i in range(x.shape[0]):
        for c in range(x.shape[1]):
            out[i, col + c] = min(max(np.arcsinh(x[i, c] / resolution) * k, -OBS_CLIP), OBS_CLIP)
