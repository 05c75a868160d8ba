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


def ensemble_values(summaries: list[PointingSummary]) -> dict[str, np.ndarray]:
    """Per metric of :data:`ENSEMBLE_METRICS`: its value on each member (NaN where it has none: a settle time
    that never came, a detection that never happened)."""
    return {key: np.array([np.nan if getattr(s, key) is None else float(getattr(s, key)) for s in summaries])
            for key in ENSEMBLE_METRICS}


def ensemble_stats(summaries: list[PointingSummary] | dict[str, np.ndarray]) -> dict[str, MetricStats]:
    """Per metric of :data:`ENSEMBLE_METRICS`: :class:`MetricStats` over the members where it is finite
    (``n_finite`` counts them). ``summaries``: the members' summaries, or their :func:`ensemble_values`."""
    values = summaries if isinstance(summaries, dict) else ensemble_values(summaries)
    out = {}
    for key, vals in values.items():
        m, lo, hi = bootstrap_mean_ci(vals)
        out[key] = MetricStats(m, lo, hi, int(np.isfinite(vals).sum()), len(vals))
    return out


@dataclass(frozen=True)
class PairedStats:
    """A controller against a reference on the same ensemble members: the mean of the per-member difference
    (controller - reference) with its 95 % bootstrap interval, the same for the relative difference
    ((controller - reference) / |reference|, members with a zero reference left out), and on how many members
    the controller is lower / higher (members where either value is not finite are left out)."""

    mean_diff: float
    low: float
    high: float
    mean_rel: float
    rel_low: float
    rel_high: float
    n_lower: int
    n_higher: int
    n_paired: int


def paired_stats(values: dict[str, np.ndarray], reference: dict[str, np.ndarray]) -> dict[str, PairedStats]:
    """Per metric present in both: :class:`PairedStats` of ``values`` against ``reference`` (each from
    :func:`ensemble_values` over the same members). Pairing removes what the members share (their initial state,
    fault time and sensor noise): two means whose intervals overlap can still differ on every member."""
    out = {}
    for key, x in values.items():
        r = reference.get(key)
        if r is None or len(r) != len(x):
            continue
        ok = np.isfinite(x) & np.isfinite(r)
        d = x[ok] - r[ok]
        m, lo, hi = bootstrap_mean_ci(d)
        nz = ok & (r != 0)
        rel, rel_lo, rel_hi = bootstrap_mean_ci((x[nz] - r[nz]) / np.abs(r[nz]))
        out[key] = PairedStats(m, lo, hi, rel, rel_lo, rel_hi, int((d < 0).sum()), int((d > 0).sum()), int(ok.sum()))
    return out
