"""The paper case as an ensemble: ``N`` seeded variations of one scenario, flown as one batch per controller.

A single closed-loop run of a saturating, chattering policy is one sample of a chaotic process: a change in the
last bit of one torque can move its post-fault RMS by tens of percent. The ensemble reports what a reader can
trust, the mean and a 95 % interval of each metric over variations that a mission would not tell apart:

- initial attitude: the scenario's, rotated about a uniformly random axis by an angle uniform in
  ``[0, attitude_spread_deg]`` (default 10 deg);
- initial body rate: the scenario's plus a normal error of ``rate_spread_rads`` per axis (default 5e-4 rad/s,
  a quarter of the paper's 2e-3 rad/s);
- fault time: each fault of the scenario moved by the same offset, uniform in ``+-fault_window_s`` (default
  300 s; the paper's fault at 3000 s falls in [2700, 3300] s); same wheel, same kind.

Variation ``k`` is drawn from ``numpy.random.default_rng([seed, k])``, so the ensemble does not depend on ``N``
for its first members (docs/metrics.md, "The paper ensemble").
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from attitude_rl.analysis.metrics import PointingSummary
from attitude_rl.analysis.statistics import bootstrap_mean_ci
from attitude_rl.config.scenario import Scenario
from attitude_rl.dynamics.mrp import mrp_add, mrp_from_axis_angle

ENSEMBLE_METRICS = ("rms_pre_deg", "rms_post_deg", "max_post_deg", "settle_post_s", "steady_state_deg",
                    "effort_nms", "torque_tv_nm_per_s", "peak_wheel_speed_rpm", "detection_delay_s")
DEFAULT_SIZE = 32
DEFAULT_SEED = 2026


@dataclass(frozen=True)
class EnsembleSpec:
    size: int = DEFAULT_SIZE
    seed: int = DEFAULT_SEED
    attitude_spread_deg: float = 10.0
    rate_spread_rads: float = 5e-4
    fault_window_s: float = 300.0


def random_rotation(sigma: np.ndarray, rng: np.random.Generator, max_angle_deg: float) -> np.ndarray:
    """``sigma`` rotated about a uniformly random axis by an angle uniform in ``[0, max_angle_deg]`` (fixed-order
    arithmetic: the same MRP on every CPU)."""
    axis = rng.normal(size=3)
    axis /= math.sqrt(float(axis[0] ** 2 + axis[1] ** 2 + axis[2] ** 2))
    angle = math.radians(float(rng.uniform(0.0, max_angle_deg)))
    return mrp_add(np.asarray(sigma, float), mrp_from_axis_angle(axis, angle))


def ensemble_scenarios(sc: Scenario, spec: EnsembleSpec = EnsembleSpec()) -> list[Scenario]:
    """The ``spec.size`` variations of ``sc`` (see the module docstring)."""
    out = []
    for k in range(spec.size):
        rng = np.random.default_rng([spec.seed, k])
        sigma = random_rotation(sc.initial.sigma_BN, rng, spec.attitude_spread_deg)
        omega = np.asarray(sc.initial.omega_BN_B_rads, float) + rng.normal(0.0, spec.rate_spread_rads, 3)
        shift = float(rng.uniform(-spec.fault_window_s, spec.fault_window_s))
        faults = [f.model_copy(update={"start_s": max(f.start_s + shift, 0.0),
                                       "end_s": None if f.end_s is None else f.end_s + shift}) for f in sc.faults]
        out.append(sc.model_copy(update={
            "name": f"{sc.name}-ensemble-{k}",
            "initial": sc.initial.model_copy(update={"sigma_BN": sigma.tolist(), "omega_BN_B_rads": omega.tolist()}),
            "faults": faults,
            "sensors": sc.sensors.model_copy(update={"seed": (sc.sensors.seed or 0) + 1 + k}),
        }))
    return out


@dataclass(frozen=True)
class MetricStats:
    """Mean and 95 % bootstrap interval of one metric over the ensemble members where it is finite."""

    mean: float
    low: float
    high: float
    n_finite: int
    n: int


def ensemble_stats(summaries: list[PointingSummary]) -> dict[str, MetricStats]:
    """Per metric of :data:`ENSEMBLE_METRICS`: :class:`MetricStats` (a settle time that never came, a
    detection that never happened, do not enter the mean; ``n_finite`` counts the members that do)."""
    out = {}
    for key in ENSEMBLE_METRICS:
        vals = np.array([np.nan if getattr(s, key) is None else float(getattr(s, key)) for s in summaries])
        m, lo, hi = bootstrap_mean_ci(vals)
        out[key] = MetricStats(m, lo, hi, int(np.isfinite(vals).sum()), len(vals))
    return out
