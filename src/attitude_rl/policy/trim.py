"""Pointing trim: integral action around a trained direct policy, in flight software (``flight.pointing_trim``).

A memoryless policy settles where its own output balances the torques on the body; where that output is not zero
at zero error (the policy's bias, which differs with the wheels in use: after a fault, another), the equilibrium is
a steady pointing error. The disturbance rejection of the action layer does not remove it (the body feels no
unmodelled torque: the policy's own command holds it there). The trim does, as the integral of a PID: the attitude
the policy is asked to reach, ``sigma_DN = sigma_RN (+) sigma_DR`` with ``sigma_DR = -z``, is moved by the
integral of the measured error,

    z <- clip(z + sigma_BR * T_d / tau, |z| <= tan(limit / 4))   while the error is within ``band``,

so that at rest ``sigma_BR = 0`` whatever the policy's bias (``z`` converges to it with time constant ``tau``).
The policy sees the trimmed target: a goal-conditioned policy (HER) its desired goal ``sigma_DN``, any other the
error to it, ``sigma_BD``. ``T_d``: the decision interval. ``tau``: ``settling_times`` x the settling time
``4 P / K`` of the vehicle's attitude loop (its derived ``controller.pid`` gains: 10 s on the paper vehicle, so
400 s there with the recipe's 40, the best of 5, 10, 20, 40 and 80 on the validation episodes of the fleet's runs;
a slower vehicle gets a slower trim), on the vehicle the policy trained for.
``band`` = 4 x and ``limit`` = 2 x ``reward.accuracy_deg`` (1 deg and 0.5 deg with the default 0.25 deg): the trim
integrates only in fine pointing (not during a slew: no wind-up) and corrects a bias, not a slew.

The training episodes do not see it (the policy is trained to reach the goal it is given; HER trains it on goals
all around the target): it is flight software like the FDIR, recorded in the manifest (``flight_as_trained``) and
flown wherever the policy is flown, in the validation that chooses its checkpoint too (docs/policies.md, "Pointing
trim").
"""

from __future__ import annotations

import math

import numpy as np

from attitude_rl.dynamics.mrp import error_angle_deg, mrp_add, mrp_sub_rows

BAND_ACCURACIES = 4.0  # the trim integrates while the error is within this many reward.accuracy_deg
LIMIT_ACCURACIES = 2.0  # and shifts the target by at most this many


def settling_time_s(sc) -> float:
    """The settling time ``4 P / K`` of scenario ``sc``'s attitude loop (its derived ``controller.pid`` gains)."""
    from attitude_rl.config.scenario import ensure_derived

    pid = ensure_derived(sc).controller.pid
    return 4.0 * float(pid.P_nms) / float(pid.K_nm)


def flight_as_trained(tcfg, sc) -> dict | None:
    """The manifest's ``flight_as_trained``: the trim of training config ``tcfg`` resolved on the (resolved)
    training scenario ``sc`` (its time constant, band and limit), or None when the config has no trim."""
    trim = tcfg.flight.pointing_trim
    if trim is None:
        return None
    accuracy = float(sc.env.reward.accuracy_deg)
    return {"pointing_trim": {"time_constant_s": float(trim.settling_times) * settling_time_s(sc),
                              "band_deg": BAND_ACCURACIES * accuracy, "limit_deg": LIMIT_ACCURACIES * accuracy}}


class PointingTrim:
    """The trim of the module docstring for ``n`` spacecraft (rows)."""

    def __init__(self, n: int, decision_period_s: float, time_constant_s: float, band_deg: float,
                 limit_deg: float):
        values = {"time_constant_s": time_constant_s, "band_deg": band_deg, "limit_deg": limit_deg}
        for key, v in values.items():
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"pointing_trim.{key} is {v!r}: a positive number expected")
        if not limit_deg < 360.0:
            raise ValueError(f"pointing_trim.limit_deg is {limit_deg!r}: below 360 deg expected")
        self.gain = float(decision_period_s) / float(time_constant_s)
        self.band_deg = float(band_deg)
        self.limit = math.tan(math.radians(float(limit_deg)) / 4.0)  # as an MRP norm
        self.z = np.zeros((n, 3))

    @classmethod
    def from_manifest(cls, manifest: dict, n: int, decision_period_s: float) -> PointingTrim | None:
        trim = (manifest.get("flight_as_trained") or {}).get("pointing_trim")
        if trim is None:
            return None
        return cls(n, decision_period_s, trim["time_constant_s"], trim["band_deg"], trim["limit_deg"])

    def reset(self) -> None:
        self.z[:] = 0.0

    def update(self, sigma_BR: np.ndarray) -> None:
        """One decision's integration of the measured errors ``sigma_BR`` (rows), where within the band."""
        sigma_BR = np.atleast_2d(np.asarray(sigma_BR, float))
        inside = (error_angle_deg(sigma_BR) < self.band_deg)[:, None]
        z = np.where(inside, self.z + sigma_BR * self.gain, self.z)
        norm = np.sqrt(np.sum(z * z, axis=1, keepdims=True))
        self.z = np.where(norm > self.limit, z * (self.limit / np.where(norm > 0.0, norm, 1.0)), z)

    def target(self, sigma_RN: np.ndarray) -> np.ndarray:
        """The trimmed targets ``sigma_DN`` (rows) of the references ``sigma_RN`` (rows)."""
        sigma_RN = np.broadcast_to(np.asarray(sigma_RN, float), self.z.shape)
        return np.stack([mrp_add(np.ascontiguousarray(r), -np.ascontiguousarray(z))
                         for r, z in zip(sigma_RN, self.z, strict=True)])

    def error(self, sigma_BN: np.ndarray, sigma_DN: np.ndarray) -> np.ndarray:
        """The errors ``sigma_BD`` (rows) to the trimmed targets ``sigma_DN`` (rows, :meth:`target`)."""
        out = np.empty(self.z.shape)
        mrp_sub_rows(np.ascontiguousarray(np.atleast_2d(np.asarray(sigma_BN, float))),
                     np.ascontiguousarray(sigma_DN), out)
        return out
