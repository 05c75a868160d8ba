"""Metrics against hand-computed trajectories."""

import numpy as np
import pytest

from attitude_rl.analysis.metrics import control_effort_nms, saturated_fraction, settle_time, summarize
from attitude_rl.experiments.trajectory import Trajectory


def _traj(err_deg, t=None, u=None, Omega=None, omega=None, faults=(), events=()):
    err = np.asarray(err_deg, float)
    n = len(err)
    t = np.arange(n, dtype=float) if t is None else np.asarray(t, float)
    sig = np.zeros((n, 3))
    sig[:, 0] = np.tan(np.radians(err) / 4)  # a rotation about x by err degrees
    u = np.zeros((n, 2)) if u is None else np.asarray(u, float)
    Omega = np.zeros((n, 2)) if Omega is None else np.asarray(Omega, float)
    omega = np.zeros((n, 3)) if omega is None else np.asarray(omega, float)
    return Trajectory(t_s=t, sigma_BR=sig, omega_BR_B=omega, sigma_BN=sig, sigma_RN=np.zeros((n, 3)), u_cmd=u,
                      u_app=u, Omega=Omega, controller="test", fault_times_s=list(faults), events=list(events))


def test_err_deg_is_the_principal_angle():
    np.testing.assert_allclose(_traj([0.0, 0.1, 1.0, 90.0]).err_deg, [0.0, 0.1, 1.0, 90.0], atol=1e-12)


def test_settle_time_by_hand():
    t = np.arange(8.0)
    e = np.array([5.0, 1.0, 0.2, 0.3, 0.2, 0.1, 0.1, 0.1])
    assert settle_time(t, e, 0.0) == 4.0  # below 0.25 from t = 4 on (t = 3 was above)
    assert settle_time(t, e, 4.0) == 0.0  # never above in [4, 7]
    assert settle_time(t, np.append(e[:-1], 0.5), 0.0) == np.inf  # above at the end: not settled


def test_summary_by_hand():
    # 0..9 s: acquisition (settles at t = 2), fault at t = 6, error 1 deg from 6 to 8, back to 0.1 at t = 9
    e = [3.0, 0.5, 0.2, 0.2, 0.2, 0.2, 1.0, 1.0, 1.0, 0.1]
    s = summarize(_traj(e, faults=[6.0], events=[{"wheel": 0, "t_s": 11.0, "backup": None}]))
    assert s.t_acquire_s == 2.0
    assert s.rms_pre_deg == pytest.approx(0.2)  # t = 2..5
    assert s.max_pre_deg == pytest.approx(0.2)
    assert s.rms_post_deg == pytest.approx(np.sqrt((3 * 1.0 + 0.01) / 4))
    assert s.max_post_deg == pytest.approx(1.0)
    assert s.settle_post_s == 3.0  # from t = 6 to t = 9
    assert s.detection_delay_s == 5.0
    assert s.steady_state_deg == pytest.approx(np.sqrt(np.mean(np.square(e))))  # run shorter than 2000 s


def test_effort_rate_and_saturation_by_hand():
    t = np.array([0.0, 1.0, 3.0, 4.0])
    u = np.array([[0.0, 0.0], [0.001, -0.002], [0.005, 0.0], [0.0, 0.0]])
    Omega = np.array([[0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [0.0, 10.0]])
    # held torques: 0.003 N m over 1 s, 0.005 over 2 s, 0 over 1 s
    assert control_effort_nms(t, u) == pytest.approx(0.003 + 0.010)
    # saturated: interval (1, 3] (RW0 at 5 mN m) and (3, 4] (RW1 at its 10 rad/s limit): 3 of 4 s
    assert saturated_fraction(t, u, Omega, [0.005, 0.005], [10.0, 10.0]) == pytest.approx(0.75)
    omega = np.zeros((4, 3))
    omega[:, 2] = np.radians([0.0, 1.0, 1.0, 1.0])
    s = summarize(_traj([0.1] * 4, t=t, u=u, Omega=Omega, omega=omega), [0.005, 0.005], [10.0, 10.0])
    assert s.rate_rms_deg_s == pytest.approx(np.sqrt(3 / 4))
    assert s.effort_nms == pytest.approx(0.013) and s.saturated_fraction == pytest.approx(0.75)
