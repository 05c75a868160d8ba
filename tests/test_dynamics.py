"""Truth model physics: conservation laws, analytic spin-up, faults, limits, batch == single, divergence."""

import numpy as np
import pytest
from conftest import with_updates

from attitude_rl.dynamics import SimulationDiverged, SpacecraftPlant
from attitude_rl.dynamics.mrp import mrp_from_axis_angle

AXES3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]


def test_torque_free_with_spinning_wheels_conserves_momentum_and_energy(paper):
    sc = with_updates(paper, disturbances={"gravity_gradient": False, "constant_torque_nm": [0, 0, 0]},
                      initial={"sigma_BN": [0.2, -0.1, 0.3], "omega_BN_B_rads": [0.005, -0.01, 0.008]},
                      wheels={"initial_speed_rpm": [200, -150, 100, 250]}, faults=[])
    plant = SpacecraftPlant.from_scenario(sc)
    H0, T0 = plant.angular_momentum_N()[0], plant.kinetic_energy()[0]
    for _ in range(8000):
        plant.advance(np.zeros((1, 4)))
    H1, T1 = plant.angular_momentum_N()[0], plant.kinetic_energy()[0]
    assert plant.t_s == pytest.approx(8000.0)
    assert abs(np.linalg.norm(H1) - np.linalg.norm(H0)) / np.linalg.norm(H0) < 1e-10
    np.testing.assert_allclose(H1, H0, rtol=0, atol=1e-10 * np.linalg.norm(H0))
    assert abs(T1 - T0) / T0 < 1e-10
    # the motion is not trivial: the body really tumbled and the MRP switched sets
    assert np.linalg.norm(plant.omega_BN_B[0] - sc.initial.omega_BN_B_rads) > 1e-4


def test_analytic_wheel_spin_up(paper):
    Izz, Js, u = 0.18, 4.67e-4, 0.002
    sc = with_updates(paper, wheels={"spin_axes": AXES3, "initial_speed_rpm": [0, 0, 0], "max_speed_rpm": 1e5},
                      disturbances={"gravity_gradient": False, "constant_torque_nm": [0, 0, 0]},
                      initial={"sigma_BN": [0, 0, 0], "omega_BN_B_rads": [0, 0, 0]}, faults=[])
    plant = SpacecraftPlant.from_scenario(sc)
    T = 20  # a 126 deg rotation, so the short MRP set holds throughout
    for _ in range(T):
        plant.advance(np.array([[0.0, 0.0, u]]))
    alpha = -u / (Izz - Js)  # body angular acceleration about z
    np.testing.assert_allclose(plant.omega_BN_B[0], [0, 0, alpha * T], atol=1e-15)
    np.testing.assert_allclose(plant.Omega[0], [0, 0, (u / Js - alpha) * T], rtol=1e-12)
    theta = 0.5 * alpha * T**2
    np.testing.assert_allclose(plant.sigma_BN[0], mrp_from_axis_angle(np.array([0, 0, 1.0]), theta), atol=1e-12)
    np.testing.assert_allclose(plant.u_applied_nm[0], [0, 0, u])


def _one_period(sc, u_cmd, steps_before=0):
    plant = SpacecraftPlant.from_scenario(sc)
    for _ in range(steps_before):
        plant.advance(np.zeros((1, sc.wheels.n_wheels)))
    O0 = plant.Omega[0].copy()
    plant.advance(np.asarray(u_cmd)[None, :])
    return plant, O0


FAULTS = {
    "unresponsive": ({}, lambda u: 0.0),
    "degraded": ({"factor": 0.3}, lambda u: 0.3 * u),
    "stuck_torque": ({"torque_nm": -0.0015}, lambda u: -0.0015),
    "friction": ({"viscous_nms": 0.0, "coulomb_nm": 4e-4}, lambda u: u),
}


@pytest.mark.parametrize("wheel", [0, 1, 2, 3])
@pytest.mark.parametrize("kind", list(FAULTS))
def test_fault_matrix(paper, wheel, kind):
    params, expected = FAULTS[kind]
    u_cmd = np.array([0.001, -0.002, 0.0025, -0.0005])
    fault = {"wheel": wheel, "kind": kind, "start_s": 2.0, "end_s": 3.0, **params}
    sc = with_updates(paper, faults=[fault], wheels={"initial_speed_rpm": [300, 300, 300, 300]})
    # before the fault window, nominal
    plant, _ = _one_period(sc, u_cmd, steps_before=1)
    np.testing.assert_allclose(plant.u_applied_nm[0], u_cmd)
    # inside the window
    plant, O0 = _one_period(sc, u_cmd, steps_before=2)
    want = u_cmd.copy()
    want[wheel] = expected(u_cmd[wheel])
    np.testing.assert_allclose(plant.u_applied_nm[0], want, atol=1e-15)
    nominal, O0n = _one_period(with_updates(sc, faults=[]), u_cmd, steps_before=2)
    if kind == "friction":  # the wheel loses (coulomb / Js) * 1 s of speed relative to nominal
        dO = (plant.Omega[0] - O0) - (nominal.Omega[0] - O0n)
        np.testing.assert_allclose(dO[wheel], -4e-4 / 4.67e-4, rtol=0.02)
    else:
        assert not np.allclose(plant.omega_BN_B, nominal.omega_BN_B, rtol=0, atol=1e-12)
    # after the window (end_s = 3 s), nominal again
    plant, _ = _one_period(sc, u_cmd, steps_before=3)
    np.testing.assert_allclose(plant.u_applied_nm[0], u_cmd)


def test_saturation_min_torque_and_speed_limit(paper):
    sc = with_updates(paper, wheels={"min_torque_nm": 1e-4, "initial_speed_rpm": [1500, -1500, 0, 0]},
                      faults=[])
    plant, _ = _one_period(sc, np.array([0.02, 0.003, 5e-5, -0.02]))
    # RW1 at -limit pushed towards 0: allowed; RW2 below min torque: 0; RW3 saturated at -max_torque
    np.testing.assert_allclose(plant.u_applied_nm[0][1:], [0.003, 0.0, -0.005])
    # RW0 at +limit pushed further: blocked whenever |Omega| >= limit (Basilisk's rule), so it only chatters
    # at the limit: a small mean torque and a speed within one step's increment of the limit
    omax = 1500 * 2 * np.pi / 60
    assert 0.0 <= plant.u_applied_nm[0][0] <= 0.2 * 0.005
    assert abs(plant.Omega[0][0]) <= omax + 2 * 0.005 / 4.67e-4 * 0.1
    plant, _ = _one_period(sc, np.array([-0.002, -0.003, 0.0, 0.0]))
    np.testing.assert_allclose(plant.u_applied_nm[0][:2], [-0.002, 0.0])


def test_batch_equals_single(paper):
    rng = np.random.default_rng(0)
    n = 300  # above the parallel threshold
    batch = SpacecraftPlant.from_scenario(paper, n=n)
    sig = rng.uniform(-0.3, 0.3, (n, 3))
    w = rng.uniform(-0.01, 0.01, (n, 3))
    Om = rng.uniform(-50, 50, (n, 4))
    batch.set_state(sig, w, Om, batch.r_BN_N, batch.v_BN_N)
    kinds = ["unresponsive", "degraded", "stuck_torque", "friction"]
    faults = [[{"wheel": i % 4, "kind": kinds[i % 4], "start_s": float(i % 7), **FAULTS[kinds[i % 4]][0]}]
              for i in range(n)]
    from attitude_rl.config.scenario import FaultConfig

    for i in range(n):
        batch.set_faults([FaultConfig(**f) for f in faults[i]], index=slice(i, i + 1))
    U = rng.uniform(-0.005, 0.005, (10, n, 4))
    for k in range(10):
        batch.advance(U[k])
    for i in (0, 1, 2, 3, 150, 299):
        single = SpacecraftPlant.from_scenario(with_updates(paper, faults=faults[i]))
        single.set_state(sig[i], w[i], Om[i], single.r_BN_N, single.v_BN_N)
        for k in range(10):
            single.advance(U[k, i][None])
        np.testing.assert_array_equal(single.X[:, 0], batch.X[:, i])


def test_divergence_raises_with_time_and_state(paper):
    sc = with_updates(paper, initial={"sigma_BN": [0, 0, 0], "omega_BN_B_rads": [300.0, -200.0, 100.0]},
                      disturbances={"gravity_gradient": False, "constant_torque_nm": [0, 0, 0]})
    plant = SpacecraftPlant.from_scenario(sc)
    with pytest.raises(SimulationDiverged, match=r"t = \d+\.\d+ s.*omega_BN_B=\[") as exc:
        for _ in range(10000):
            plant.advance(np.zeros((1, 4)))
    assert "nan" not in str(exc.value).split("state at")[1].lower()  # the reported state is the last finite one


def test_orbit_matches_basilisk_elem2rv(variant):
    om = pytest.importorskip("Basilisk.utilities.orbitalMotion")
    from attitude_rl.dynamics.orbit import MU_EARTH, REQ_EARTH, elements_to_rv

    o = variant.orbit
    el = om.ClassicElements()
    el.a, el.e = REQ_EARTH + o.altitude_km * 1e3, o.eccentricity
    el.i, el.Omega, el.omega, el.f = (np.radians(x) for x in (o.inclination_deg, o.raan_deg,
                                                              o.arg_periapsis_deg, o.true_anomaly_deg))
    r_b, v_b = om.elem2rv(MU_EARTH, el)
    r, v = elements_to_rv(o)
    np.testing.assert_allclose(r, r_b, rtol=1e-12)
    np.testing.assert_allclose(v, v_b, rtol=1e-12)
