"""A healthy wheel at its speed limit is saturated, not failed: an FDIR that judged every period would declare the
wheels that a constant disturbance has run up to their limit failed, in a day-long run of the paper case."""

import numpy as np
import pytest
import yaml
from conftest import PAPER

from attitude_rl.config import scenario_from_dict
from attitude_rl.experiments.simulate import run_closed_loop
from attitude_rl.units import RPM


def _no_fault(duration_s: float, torque_nm=None, log_period_s: float = 10.0):
    d = yaml.safe_load(PAPER.read_text())
    d["faults"] = []
    d["simulation"] = {**d["simulation"], "duration_s": duration_s, "log_period_s": log_period_s}
    if torque_nm is not None:
        d["disturbances"] = {**d["disturbances"], "constant_torque_nm": torque_nm}
    return scenario_from_dict(d)


@pytest.mark.parametrize("controller", ["pid-fdir", "pd-fdir"])
def test_wheels_run_up_to_their_limit_by_a_disturbance_are_not_declared_failed(controller):
    sc = _no_fault(3000.0, torque_nm=[1e-4, -6e-5, 8e-5])  # ~30x the paper's: the wheels saturate within the run
    traj = run_closed_loop(sc, controller)
    limit = sc.wheels.per_wheel("max_speed_rpm") * RPM
    assert (np.abs(traj.Omega).max(axis=0) >= limit * (1 - 1e-6)).any()  # some wheel reached its limit
    assert traj.events == [], traj.events


@pytest.mark.slow
def test_a_day_of_the_paper_case_without_a_fault_declares_no_wheel_failed():
    traj = run_closed_loop(_no_fault(86400.0, log_period_s=60.0), "pid-fdir")
    assert traj.events == []
