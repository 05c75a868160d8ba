"""Batched attitude-error helpers and the reset-options rule shared by the environments. What a policy observes
(the asinh scaling, the features, the clip) is built in :mod:`attitude_rl.policy.observation`."""

from __future__ import annotations

import numpy as np

from attitude_rl.dynamics.mrp import error_angle_deg, mrp_sub_rows

__all__ = ["error_angle_deg", "mrp_sub_batch"]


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
