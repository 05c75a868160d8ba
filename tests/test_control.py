"""Flight software: allocation, mrpFeedback, FDIR, and the paper scenario's acceptance behaviour."""

import numpy as np
import pytest
from conftest import PAPER, with_updates

from attitude_rl.analysis.metrics import summarize
from attitude_rl.config import load_scenario
from attitude_rl.control import allocate
from attitude_rl.control.fdir import WheelFaultDetector
from attitude_rl.experiments.simulate import run_closed_loop


def test_allocation_realises_the_torque_with_minimum_norm(paper):
    gs = paper.wheels.gs_B
    Lr = np.array([1e-3, -2e-3, 5e-4])
    big = np.full(4, 1.0)
    for avail in ([1, 1, 1, 1], [0, 1, 1, 1], [1, 0, 1, 1]):
        u = allocate(Lr, gs, np.array(avail, bool), big)
        np.testing.assert_allclose(-gs.T @ u, Lr, atol=1e-15)  # the body feels -sum u_i g_i
        assert np.all(u[np.array(avail) == 0] == 0)
    # minimum norm: any null-space motion only adds norm
    u = allocate(Lr, gs, np.ones(4, bool), big)
    null = np.linalg.svd(gs.T)[2][-1]
    assert np.linalg.norm(u) < np.linalg.norm(u + 1e-4 * null)
    # saturation
    assert np.all(np.abs(allocate(100 * Lr, gs, np.ones(4, bool), np.full(4, 0.005))) <= 0.005)


def test_fdir_estimates_delivered_torque_exactly(paper):
    from attitude_rl.dynamics import SpacecraftPlant

    plant = SpacecraftPlant.from_scenario(with_updates(paper, faults=[{"wheel": 2, "kind": "degraded",
                                                                        "factor": 0.5, "start_s": 0}]))
    det = WheelFaultDetector(paper.wheels.gs_B, paper.wheels.per_wheel("js_kgm2"), np.full(4, 1e9))
    u = np.array([0.001, -0.002, 0.003, 0.0])
    det.update(plant.t_s, plant.omega_BN_B[0], plant.Omega[0])
    det.commanded(u)
    plant.advance(u[None])
    det.update(plant.t_s, plant.omega_BN_B[0], plant.Omega[0])
    np.testing.assert_allclose(det.last_residual_nm[0], [0, 0, 0.0015, 0], atol=1e-12)


@pytest.fixture(scope="module")
def paper_runs(paper):
    return {k: summarize(run_closed_loop(paper, k)) for k in ("pd", "pd-fdir", "pd-oracle")}


def test_paper_pd_degrades_after_fault_while_aware_controllers_hold(paper_runs):
    pd, fdir, oracle = paper_runs["pd"], paper_runs["pd-fdir"], paper_runs["pd-oracle"]
    for s in paper_runs.values():  # identical before the fault
        assert s.rms_pre_deg == pytest.approx(pd.rms_pre_deg, rel=1e-9)
    assert pd.rms_post_deg > 2.0 * pd.rms_pre_deg
    assert pd.rms_post_deg > 0.25  # the fault-unaware PD leaves the paper's accuracy band
    for s in (fdir, oracle):
        assert s.rms_post_deg < 1.1 * s.rms_pre_deg
        assert s.settle_post_s == 0.0
    assert 0.0 < fdir.detection_delay_s <= 10.0
    assert oracle.detection_delay_s == 0.0


def test_fdir_no_false_alarm_without_fault(paper):
    traj = run_closed_loop(with_updates(paper, faults=[], simulation={"duration_s": 3000}), "pd-fdir")
    assert traj.events == []


def test_fdir_activates_backup(paper):
    sc = with_updates(paper, wheels={"backup": [3]}, simulation={"duration_s": 4000})
    traj = run_closed_loop(sc, "pd-fdir")
    assert traj.events and traj.events[0]["wheel"] == 0 and traj.events[0]["backup"] == 3
    post = traj.t_s > 3100
    assert np.abs(traj.u_app[post, 3]).max() > 0  # the backup wheel now works
    assert np.all(traj.u_app[traj.t_s < 3000, 3] == 0)  # and was idle before


@pytest.mark.parametrize("kind,params", [("degraded", {"factor": 0.2}), ("stuck_torque", {"torque_nm": 0.002})])
def test_fdir_detects_other_faults(paper, kind, params):
    sc = with_updates(paper, faults=[{"wheel": 1, "kind": kind, "start_s": 1000, **params}],
                      simulation={"duration_s": 1200})
    traj = run_closed_loop(sc, "pd-fdir")
    assert traj.events and traj.events[0]["wheel"] == 1 and 1000 <= traj.events[0]["t_s"] <= 1030


def test_fdir_with_friction_and_min_torque_wheels():
    """HR16 wheels (Coulomb friction, min torque): no false alarm before the fault, RW0 found after it."""
    from conftest import ROOT

    from attitude_rl.config import load_scenario

    sc = with_updates(load_scenario(ROOT / "scenarios" / "hr16-rw0-fault.yaml"), simulation={"duration_s": 3100})
    traj = run_closed_loop(sc, "pd-fdir")
    assert [e["wheel"] for e in traj.events] == [0]
    assert 3000 <= traj.events[0]["t_s"] <= 3010


def test_sensor_model_statistics_and_ideal_default(paper):
    from attitude_rl.config.scenario import SensorsConfig
    from attitude_rl.control.sensors import ARCSEC, Measurement, SensorModel
    from attitude_rl.dynamics import SpacecraftPlant
    from attitude_rl.dynamics.mrp import mrp_sub, principal_angle

    plant = SpacecraftPlant.from_scenario(paper)
    truth = Measurement.from_plant(plant)
    ideal = SensorModel(SensorsConfig()).measure(plant)
    assert np.array_equal(ideal.sigma_BN, truth.sigma_BN) and np.array_equal(ideal.omega_BN_B, truth.omega_BN_B)
    bias = np.array([1e-5, -2e-5, 1.5e-5])
    cfg = SensorsConfig(star_tracker_noise_arcsec=10.0, gyro_noise_rad_s=1e-5, gyro_bias_rad_s=list(bias))
    model = SensorModel(cfg)
    meas = [model.measure(plant) for _ in range(4000)]
    angles = np.array([principal_angle(mrp_sub(m.sigma_BN, truth.sigma_BN)) for m in meas]) / ARCSEC
    assert np.sqrt(np.mean(angles**2)) == pytest.approx(10.0 * np.sqrt(3.0), rel=0.05)  # 3 axes of 10 arcsec
    dw = np.array([m.omega_BN_B - truth.omega_BN_B for m in meas])
    np.testing.assert_allclose(dw.mean(axis=0), bias, atol=4 * 1e-5 / np.sqrt(4000))
    np.testing.assert_allclose(dw.std(axis=0), 1e-5, rtol=0.05)


def test_fdir_with_noisy_sensors(paper):
    from conftest import ROOT

    from attitude_rl.config import load_scenario

    sc = load_scenario(ROOT / "scenarios" / "sensor-noise.yaml")
    quiet = run_closed_loop(with_updates(sc, faults=[], simulation={"duration_s": 2500}), "pd-fdir")
    assert quiet.events == []  # no false alarm from sensor noise
    traj = run_closed_loop(with_updates(sc, simulation={"duration_s": 3200}), "pd-fdir")
    assert [e["wheel"] for e in traj.events] == [0] and 3000 <= traj.events[0]["t_s"] <= 3010


def test_fdir_wheel_held_at_rest_by_static_friction():
    """A wheel at or near zero speed (within what its friction takes away in a period, coulomb T / Js = 0.01 rad/s
    here) under a command smaller than its Coulomb friction may be held by static friction: healthy, resting or
    chattering about zero; one that stays at rest under a command the friction cannot hold is declared failed."""
    from attitude_rl.control.fdir import WheelFaultDetector

    gs = np.eye(3)
    chatter = [-3e-4, -1.1e-3, -2e-4, -9e-4, -6e-4]  # rad/s, one sign: judged every period

    def declared(u_nm, speeds=(0.0,)):
        det = WheelFaultDetector(gs, 0.05, 600.0, coulomb_nm=5e-4, threshold_nm=1e-6, persistence_s=5.0)
        events = []
        for k in range(30):
            events += det.update(float(k), np.zeros(3), np.array([0.0, 0.0, speeds[k % len(speeds)]]))
            det.commanded(np.array([0.0, 0.0, u_nm]))
        return events

    assert declared(1e-4) == [] and declared(-4e-4) == [] and declared(-3e-4, chatter) == []
    assert declared(2e-3) == [(0, 2)] and declared(-2e-3, chatter) == [(0, 2)]
    # a wheel spinning (beyond the band) is judged with its sliding friction: held at a speed, it has failed
    assert declared(1e-4, (0.05,)) == [(0, 2)]


@pytest.mark.parametrize("path", ["docs/results/fleet-wide/held-out/hr16-750kg-near-limit-held-out-0.yaml",
                                  "tests/scenarios/hr16-wheel-chattering-at-zero-speed.yaml"])
def test_fdir_no_false_alarm_on_a_wheel_resting_at_zero_speed(path):
    """HR16-wheeled vehicles drawn outside the fleet, one wheel resting (RW2, 1e-4 N m commands) or chattering
    (RW3, 3e-4 N m) at zero speed in fine pointing: only RW0 is declared, after its fault."""
    from conftest import ROOT

    from attitude_rl.config import load_scenario

    sc = load_scenario(ROOT / path)
    traj = run_closed_loop(with_updates(sc, simulation={"duration_s": 1700}), "pid-fdir")
    assert [e["wheel"] for e in traj.events] == [0]
    assert 1500 <= traj.events[0]["t_s"] <= 1510


def test_add_within_limits_keeps_the_body_torque_and_every_wheel_within_its_limit():
    """``add_within_limits``: the body torque ``G u`` of the command is kept to rounding, every wheel ends within
    its limit, and the null-space command is scaled as one vector, as far as the tightest wheel allows (a wheel
    at its limit in that direction, unless the whole command fits)."""
    from attitude_rl.control.null_space import add_within_limits, null_space_projector

    rng = np.random.default_rng(3)
    sc = load_scenario(PAPER)
    gs = np.asarray(sc.wheels.gs_B, float)
    lim = np.asarray(sc.wheels.per_wheel("max_torque_nm"))
    P = null_space_projector(gs, np.ones(len(gs), bool))
    u = rng.uniform(-1, 1, (200, len(gs))) * lim
    u_null = (P @ rng.normal(0, 1, (200, len(gs))).T).T * lim * rng.choice([0.01, 1.0, 30.0], (200, 1))
    out = add_within_limits(u, u_null, lim)
    assert np.all(np.abs(out) <= lim * (1 + 1e-12))
    assert np.allclose(out @ gs, u @ gs, atol=1e-15)
    alpha = np.array([np.dot(o - a, b) / np.dot(b, b) for o, a, b in zip(out, u, u_null, strict=True)])
    assert np.allclose(out - u, alpha[:, None] * u_null, atol=1e-15)
    assert np.all((alpha > -1e-12) & (alpha < 1.0 + 1e-12))
    partial = alpha < 1.0 - 1e-9
    assert partial.any() and (~partial).any()
    assert np.allclose(np.max(np.abs(out[partial]) / lim, axis=1), 1.0)
    clipped = np.clip(u + u_null, -lim, lim)  # the wheel-by-wheel clip loses body torque where it binds
    assert np.max(np.abs(clipped @ gs - u @ gs)) > 1e-3
