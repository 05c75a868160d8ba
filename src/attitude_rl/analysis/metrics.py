"""Pointing metrics of a :class:`~attitude_rl.experiments.trajectory.Trajectory` (definitions: docs/metrics.md)."""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

SETTLE_THRESHOLD_DEG = 0.25  # the paper's accuracy band (eq. 10)
STEADY_STATE_WINDOW_S = 2000.0  # the last 2000 s of a run
SATURATION_FRACTION = 0.999  # a wheel counts as saturated at >= 99.9 % of its torque or speed limit


def settle_time(t_s: np.ndarray, err_deg: np.ndarray, t_from: float, t_to: float | None = None,
                threshold_deg: float = SETTLE_THRESHOLD_DEG) -> float:
    """Time after ``t_from`` from which ``err_deg`` stays below ``threshold_deg`` up to ``t_to`` (inf: never).

    Samples are the logged ones; 0 when the error is below the threshold over the whole window.
    """
    t_to = t_s[-1] if t_to is None else t_to
    m = (t_s >= t_from - 1e-9) & (t_s <= t_to + 1e-9)
    tt, ee = t_s[m], err_deg[m]
    if len(tt) == 0:
        return float("nan")
    above = np.nonzero(ee >= threshold_deg)[0]
    if len(above) == 0:
        return 0.0
    last = above[-1]
    if last == len(tt) - 1:
        return float("inf")
    return float(tt[last + 1] - t_from)


def inside_fraction(t_s: np.ndarray, err_deg: np.ndarray, t_from: float, threshold_deg: float) -> float:
    """Fraction of the logged samples from ``t_from`` on with the error below ``threshold_deg`` (NaN: none)."""
    m = t_s >= t_from - 1e-9
    return float(np.mean(err_deg[m] < threshold_deg)) if m.any() else float("nan")


def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(x**2))) if len(x) else float("nan")


def _max(x: np.ndarray) -> float:
    return float(np.max(x)) if len(x) else float("nan")


@dataclass(frozen=True)
class PointingSummary:
    """Headline numbers of one run. Angles in degrees, times in seconds, speeds in rpm."""

    controller: str
    t_acquire_s: float
    rms_pre_deg: float
    max_pre_deg: float
    rms_post_deg: float
    max_post_deg: float
    settle_post_s: float
    peak_wheel_speed_rpm: float
    fault_time_s: float | None
    detection_delay_s: float | None
    steady_state_deg: float = float("nan")
    rate_rms_deg_s: float = float("nan")
    effort_nms: float = float("nan")
    saturated_fraction: float = float("nan")
    torque_tv_nm_per_s: float = float("nan")
    # FDIR declarations before the first fault: false alarms (their count and the first one's time), not a delay
    false_alarms: int = 0
    first_false_alarm_s: float | None = None

    def as_dict(self) -> dict:
        return asdict(self)


def json_safe(x):
    """``x`` for JSON: NaN -> None, +-inf -> "inf" / "-inf" (a run that never settles), anything else as is."""
    if isinstance(x, float) and not np.isfinite(x):
        return None if np.isnan(x) else ("inf" if x > 0 else "-inf")
    return x


def control_effort_nms(t_s: np.ndarray, u_app: np.ndarray) -> float:
    """``int sum_i |u_i| dt`` with ``u_app[k]`` the torque held over the interval ending at ``t_s[k]``."""
    dt = np.diff(t_s)
    return float(np.sum(np.abs(u_app[1:]).sum(axis=1) * dt))


def torque_total_variation_nm_per_s(t_s: np.ndarray, u_cmd: np.ndarray) -> float:
    """Chatter: ``sum_k sum_i |u_i(t_k) - u_i(t_(k-1))| / (t_end - t_0)``, the total variation of the wheel
    torque commands per second of the run (N m/s), over the logged commands (the log period is the control
    period in the shipped scenarios; a coarser log sees less of it). A torque held constant scores 0; a command
    flipping between +-a every control period of T seconds scores ``2 a / T`` per wheel."""
    if len(t_s) < 2:
        return float("nan")
    return float(np.sum(np.abs(np.diff(u_cmd, axis=0))) / (t_s[-1] - t_s[0]))


def saturated_fraction(t_s: np.ndarray, u_app: np.ndarray, Omega: np.ndarray, max_torque_nm, max_speed_rads) -> float:
    """Fraction of time (per interval) in which any wheel is at its torque or speed limit."""
    sat = (np.abs(u_app) >= SATURATION_FRACTION * np.asarray(max_torque_nm)) | (
        np.abs(Omega) >= SATURATION_FRACTION * np.asarray(max_speed_rads))
    dt = np.diff(t_s)
    return float(np.sum(sat[1:].any(axis=1) * dt) / np.sum(dt)) if len(dt) else float("nan")


def summarize(traj, max_torque_nm=None, max_speed_rads=None) -> PointingSummary:
    """Pre-fault window: from acquisition (settled below 0.25 deg) to the first fault; if the run never
    acquires, from the start. Post-fault window: from the first fault to the end. Steady state: the RMS error
    over the last 2000 s. Definitions: docs/metrics.md."""
    t, e = traj.t_s, traj.err_deg
    t_fault = min(traj.fault_times_s) if traj.fault_times_s else None
    t_end_pre = t_fault if t_fault is not None else t[-1] + 1e-9
    t_acq = settle_time(t, e, 0.0, t_to=t_end_pre - 1e-6)  # the window [0, t_fault) excludes t_fault
    start = t_acq if np.isfinite(t_acq) else 0.0
    pre = (t >= start - 1e-9) & (t < t_end_pre - 1e-9)
    post = t >= t_fault - 1e-9 if t_fault is not None else np.zeros_like(t, bool)
    delay, early = None, []
    if traj.events:
        early = sorted(ev["t_s"] for ev in traj.events if t_fault is None or ev["t_s"] < t_fault - 1e-9)
        after = [ev["t_s"] for ev in traj.events if t_fault is not None and ev["t_s"] >= t_fault - 1e-9]
        delay = float(min(after) - t_fault) if after else None
    return PointingSummary(
        controller=traj.controller,
        t_acquire_s=t_acq,
        rms_pre_deg=_rms(e[pre]),
        max_pre_deg=_max(e[pre]),
        rms_post_deg=_rms(e[post]),
        max_post_deg=_max(e[post]),
        settle_post_s=settle_time(t, e, t_fault) if t_fault is not None else float("nan"),
        peak_wheel_speed_rpm=float(np.max(np.abs(traj.Omega)) * 60.0 / (2.0 * np.pi)),
        fault_time_s=t_fault,
        detection_delay_s=delay,
        false_alarms=len(early),
        first_false_alarm_s=float(early[0]) if early else None,
        steady_state_deg=_rms(e[t >= t[-1] - STEADY_STATE_WINDOW_S - 1e-9]),
        rate_rms_deg_s=_rms(np.degrees(np.linalg.norm(traj.omega_BR_B, axis=1))),
        effort_nms=control_effort_nms(t, traj.u_app),
        torque_tv_nm_per_s=torque_total_variation_nm_per_s(t, traj.u_cmd),
        saturated_fraction=(saturated_fraction(t, traj.u_app, traj.Omega, max_torque_nm, max_speed_rads)
                            if max_torque_nm is not None and max_speed_rads is not None else float("nan")),
    )
