"""``pid-fdir`` / ``pid-oracle``: gated integral feedback, fault accommodation, the chatter metric, and the one
fault-parameter distribution of training episodes and campaign cases."""

import numpy as np
import pytest
from conftest import PAPER, ROOT
from typer.testing import CliRunner

from attitude_rl.analysis.metrics import torque_total_variation_nm_per_s
from attitude_rl.cli import app
from attitude_rl.config import load_scenario
from attitude_rl.control.accommodation import MIN_COMMAND_SPREAD_NM, fit_gain_bias
from attitude_rl.control.classical import make_controller
from attitude_rl.control.guidance import TrackingError
from attitude_rl.control.mrp_feedback import MrpFeedback
from attitude_rl.envs.episodes import fault_parameters
from attitude_rl.experiments.evaluate import summarize_run
from attitude_rl.experiments.simulate import run_closed_loop, run_closed_loop_batch


def _short(sc, duration_s):
    return sc.model_copy(update={"simulation": sc.simulation.model_copy(update={"duration_s": duration_s})})


def test_paper_case_pid_fdir_points_at_milli_degrees_and_beats_pd_fdir():
    sc = _short(load_scenario(PAPER), 4500.0)
    pid, pd = (summarize_run(tr, sc) for tr in (run_closed_loop(sc, "pid-fdir"), run_closed_loop(sc, "pd-fdir")))
    assert pid.rms_post_deg < 0.005
    assert pid.rms_post_deg < pd.rms_post_deg / 10
    assert pid.detection_delay_s == pytest.approx(2.0)  # controller.pid.persistence_s


def test_stuck_torque_is_accommodated_far_below_the_pd_peak():
    sc = _short(load_scenario(ROOT / "scenarios" / "rw0-stuck-torque.yaml"), 3600.0)
    trs = run_closed_loop_batch([sc, sc], make_controller([sc, sc], "pid-fdir"))
    pid = summarize_run(trs[0], sc)
    pd = summarize_run(run_closed_loop(sc, "pd-fdir"), sc)
    oracle = summarize_run(run_closed_loop(sc, "pid-oracle"), sc)
    assert pd.max_post_deg > 20.0
    assert pid.max_post_deg < 3.0
    assert oracle.max_post_deg < pid.max_post_deg


def test_degraded_wheel_is_kept_with_its_estimated_gain():
    sc = load_scenario(ROOT / "scenarios" / "rw0-degraded-50.yaml")
    fault = sc.faults[0]
    sc = _short(sc, fault.start_s + 600.0)
    ctl = make_controller(sc, "pid-fdir")
    tr = run_closed_loop(sc, ctl)
    assert ctl.available[0, fault.wheel]  # kept, not dropped
    assert ctl.accommodation.gain[0, fault.wheel] == pytest.approx(fault.factor, abs=0.05)
    assert summarize_run(tr, sc).rms_post_deg < 0.01


def test_fit_gain_bias_reads_each_fault_kind():
    rng = np.random.default_rng(0)
    u = rng.uniform(-2e-6, 2e-6, 20)
    assert fit_gain_bias(u, 0.4 * u) == pytest.approx((0.4, 0.0), abs=1e-12)  # degraded
    assert fit_gain_bias(u, np.full(20, 1e-3)) == pytest.approx((0.0, 1e-3), abs=1e-15)  # stuck torque
    assert fit_gain_bias(u, np.zeros(20)) == pytest.approx((0.0, 0.0), abs=1e-15)  # unresponsive
    assert fit_gain_bias(u, u - 5e-4) == pytest.approx((1.0, -5e-4), abs=1e-9)  # extra friction, one sign
    # a command held nearly constant: gain and bias are not separable -> the cautious reading (drop, mean)
    flat = np.full(20, 1e-3) + rng.normal(0, MIN_COMMAND_SPREAD_NM / 10, 20)
    g, b = fit_gain_bias(flat, 0.5 * flat)
    assert g == 0.0 and b == pytest.approx(0.5e-3, rel=1e-3)


def test_integral_gate_stops_wind_up_in_slews():
    I = np.diag([0.3, 0.28, 0.18])
    gs = np.eye(3)
    law = MrpFeedback(0.08, 0.2, I, gs, np.full(3, 1e-4), Ki=0.1, integral_limit=1.0, gate_rad=np.radians(1.0))
    z3 = np.zeros(3)

    def err(angle_deg):
        return TrackingError(np.array([np.tan(np.radians(angle_deg) / 4), 0, 0]), z3, z3, z3)

    for t in range(10):
        law.torque(float(t), err(30.0), z3, z3, np.ones(3, bool))
    assert np.all(law.int_sigma == 0.0)  # 30 deg off: no integration
    for t in range(10, 20):
        law.torque(float(t), err(0.5), z3, z3, np.ones(3, bool))
    assert law.int_sigma[0, 0] > 0.0  # inside the gate: it integrates
    ungated = MrpFeedback(0.08, 0.2, I, gs, np.full(3, 1e-4), Ki=0.1, integral_limit=1.0)
    for t in range(10):
        ungated.torque(float(t), err(30.0), z3, z3, np.ones(3, bool))
    assert ungated.int_sigma[0, 0] > 0.0  # Basilisk's law (no gate) winds up


def test_torque_total_variation():
    t = np.arange(11.0)
    assert torque_total_variation_nm_per_s(t, np.full((11, 4), 3e-3)) == 0.0
    flip = np.where(np.arange(11) % 2 == 0, 1e-3, -1e-3)[:, None] * np.ones((1, 2))
    assert torque_total_variation_nm_per_s(t, flip) == pytest.approx(2 * 2e-3)  # 2a/T per wheel, two wheels


def test_training_episodes_and_campaign_cases_draw_faults_from_one_distribution():
    from attitude_rl.experiments.campaign import CampaignSpec, draw_case

    rng = np.random.default_rng(1)
    factors = [fault_parameters("degraded", rng, 5e-3)["factor"] for _ in range(2000)]
    assert 0.2 <= min(factors) and max(factors) <= 0.8
    stuck = np.array([fault_parameters("stuck_torque", rng, 5e-3)["torque_nm"] for _ in range(2000)])
    assert np.all((np.abs(stuck) >= 0.1 * 5e-3) & (np.abs(stuck) <= 0.5 * 5e-3)) and (stuck < 0).any()
    spec = CampaignSpec(controllers=("pd",), scenarios=("scenarios/paper.yaml",), seeds=(3,), runs=40)
    for k in range(40):
        f = draw_case(spec, k).fault
        if f.kind == "degraded":
            assert 0.2 <= f.factor <= 0.8


@pytest.mark.parametrize("kind", ["pid-fdir", "pid-oracle"])
def test_cli_simulate_flies_the_pid_kinds(kind, tmp_path):
    sc = tmp_path / "short.yaml"
    sc.write_text((ROOT / "scenarios" / "paper.yaml").read_text().replace("duration_s: 8000", "duration_s: 3300"))
    r = CliRunner().invoke(app, ["simulate", str(sc), "-c", kind])
    assert r.exit_code == 0, r.output
    assert kind in r.output and "torque TV" in r.output


def test_pid_fdir_on_another_vehicle_uses_the_scenario_gains():
    """The HR16 scenario's own controller.pid (its PD gains + the gated integral) beats pd-fdir after the fault."""
    sc = _short(load_scenario(ROOT / "scenarios" / "hr16-rw0-fault.yaml"), 4500.0)
    assert sc.controller.pid.K_nm == sc.controller.K_nm
    pid, pd = (summarize_run(run_closed_loop(sc, k), sc) for k in ("pid-fdir", "pd-fdir"))
    assert pid.rms_post_deg < pd.rms_post_deg / 3


def test_null_space_momentum_management_makes_a_fault_independent_of_the_wheels_null_space_speed():
    """``controller.pid.null_space_gain_nms``: without it, wheels started +-100 rpm along the pyramid's null
    space (no body torque) meet the fault with other speeds and point differently after it (> 1 %); with it (on
    by default, the tuned 1e-5 N m s),
    the null-space part has decayed by the fault and the post-fault RMS is the same to 1e-4; the body never sees
    the null torque (the pointing before the fault stays within 1 %), and the wheels end with no null-space speed."""
    base = _short(load_scenario(PAPER), 3600.0)
    null = np.array([1.0, -1.0, 1.0, -1.0]) / 2.0  # the pyramid's null-space direction (G @ null = 0)
    assert np.allclose(base.wheels.gs_B.T @ null, 0.0)

    def fly(k_rpm, gain):
        c = base.controller
        sc = base.model_copy(update={
            "wheels": base.wheels.model_copy(update={"initial_speed_rpm": [k_rpm, -k_rpm, k_rpm, -k_rpm]}),
            "controller": c.model_copy(update={"pid": c.pid.model_copy(update={"null_space_gain_nms": gain})})})
        tr = run_closed_loop(sc, "pid-fdir")
        return summarize_run(tr, sc), tr

    (off_lo, _), (off_hi, _) = fly(-100.0, 0.0), fly(100.0, 0.0)
    default = base.controller.pid.null_space_gain_nms
    assert default > 0
    (on_lo, tr_lo), (on_hi, _) = fly(-100.0, default), fly(100.0, default)
    assert abs(off_hi.rms_post_deg / off_lo.rms_post_deg - 1.0) > 0.01
    assert on_hi.rms_post_deg == pytest.approx(on_lo.rms_post_deg, rel=1e-4)
    assert on_lo.rms_pre_deg == pytest.approx(off_lo.rms_pre_deg, rel=0.01)
    i = int(np.searchsorted(tr_lo.t_s, 2990.0))
    start = abs(float(np.array([-100.0, 100.0, -100.0, 100.0]) * 2 * np.pi / 60 @ null))  # 20.9 rad/s
    assert abs(float(tr_lo.Omega[i] @ null)) < 1e-3 * start


def test_null_space_damping_above_the_torque_limit_leaves_the_attitude_loop_its_torque():
    """Wheels whose momentum is large against their torque (the paper's with 100 x its J_s: 1400 rpm takes 1400 s
    to stop at 5 mN m) started +-1400 rpm along the null space, with the null-space time constant kept (1e-3 N m s:
    a 147 mN m command against 5 mN m): the damping is scaled into the room the attitude command leaves
    (``add_within_limits``), and the paper case's slew and hold are those of the wheels started at rest (to 0.01
    deg). Clipped wheel by wheel, the sum's signs were the null command's and the body got no attitude torque
    until the null speed had gone (the error grew from 37 to 178 deg). The null speed is damped all the same."""
    base = _short(load_scenario(PAPER), 1500.0)
    null = np.array([1.0, -1.0, 1.0, -1.0]) / 2.0
    c = base.controller

    def fly(k_rpm):
        sc = base.model_copy(update={
            "wheels": base.wheels.model_copy(update={"initial_speed_rpm": [k_rpm, -k_rpm, k_rpm, -k_rpm],
                                                     "js_kgm2": 100 * base.wheels.js_kgm2}),
            "controller": c.model_copy(update={"pid": c.pid.model_copy(update={"null_space_gain_nms": 1e-3})})})
        return run_closed_loop(sc, "pid-fdir")

    rest, spun = fly(0.0), fly(1400.0)
    after = rest.t_s >= 200.0
    assert np.max(rest.err_deg[after]) < 0.1
    assert np.max(np.abs(spun.err_deg[after] - rest.err_deg[after])) < 0.01
    limits = np.asarray(base.wheels.per_wheel("max_torque_nm"))
    assert np.all(np.abs(spun.u_cmd) <= limits * (1 + 1e-12))
    start = 1400.0 * 2 * np.pi / 60 * 2  # rad/s along the unit null vector
    assert abs(float(spun.Omega[-1] @ null)) < 0.01 * start


def test_pid_fdir_holds_a_vehicle_whose_wheels_start_far_along_the_null_space():
    """The drawn HR16-wheeled vehicle of ``tests/scenarios/hr16-wheels-spun-along-the-null-space.yaml``: with the
    damping clipped wheel by wheel the error grew from 82 to 172 deg before it turned (RMS 132 deg before the
    fault, 10.8 after); scaled into the attitude command's room, 0.16 and 0.19 deg."""
    sc = load_scenario(ROOT / "tests" / "scenarios" / "hr16-wheels-spun-along-the-null-space.yaml")
    s = summarize_run(run_closed_loop(sc, "pid-fdir"), sc)
    assert s.rms_pre_deg < 1.0
    assert s.rms_post_deg < 1.0
