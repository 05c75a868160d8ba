"""Magnetic torque bars in the truth model (Basilisk ``MtbEffector`` + ``magneticFieldCenteredDipole``) and their
momentum management in the flight software (``mtbMomentumManagement``)."""

import os

import numpy as np
import pytest
from conftest import with_updates

from attitude_rl.config.scenario import PYRAMID_AXES
from attitude_rl.control.momentum_management import MtbMomentumManagement
from attitude_rl.dynamics.mrp import mrp_to_dcm
from attitude_rl.dynamics.orbit import elements_to_rv
from attitude_rl.dynamics.plant import SpacecraftPlant, centered_dipole_N
from attitude_rl.experiments.simulate import run_closed_loop

BARS = {"directions_B": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "max_dipole_Am2": [0.2, 0.15, 0.1]}
EARTH = np.array([-2318.0, 5817.0, -30926.0]) * 1e-9  # g11, h11, g10 (T)
RADIUS_M = 6371.2e3


def _basilisk():
    if os.environ.get("ATTITUDE_RL_REQUIRE_BASILISK") == "1":
        import Basilisk  # noqa: F401  - in CI a missing Basilisk is a failure, not a skip
    else:
        pytest.importorskip("Basilisk")


@pytest.fixture(scope="module")
def barred(paper):
    return with_updates(paper, faults=[], magnetorquers=BARS)


def test_field_is_a_dipole_of_earths_strength(paper):
    """Along the orbit: |B| between the dipole's equatorial and polar values, (R/r)^3 |m| and 2x that."""
    r = np.stack([elements_to_rv(paper.orbit.model_copy(update={"true_anomaly_deg": f}))[0]
                  for f in np.linspace(0, 360, 73)])
    B = centered_dipole_N(r, EARTH, RADIUS_M)
    base = (RADIUS_M / np.linalg.norm(r, axis=1)) ** 3 * np.linalg.norm(EARTH)
    ratio = np.linalg.norm(B, axis=1) / base
    assert ratio.min() >= 1.0 - 1e-12 and ratio.max() <= 2.0 + 1e-12
    assert ratio.max() > 1.9 and ratio.min() < 1.1  # a near-polar orbit passes over both
    assert 20e-6 < np.linalg.norm(B, axis=1).mean() < 50e-6  # tens of micro-tesla at 500 km


def test_bar_torque_is_m_cross_B(barred):
    """One short step from rest, no other torque: the body's rate change is M^-1 (G_t mu x B_B) dt, with M the
    inertia less the wheels' axial inertias (free wheels, no motor torque)."""
    sc = with_updates(barred, disturbances={"gravity_gradient": False, "constant_torque_nm": [0, 0, 0]},
                      initial={"sigma_BN": [0.1, -0.2, 0.3], "omega_BN_B_rads": [0, 0, 0]})
    plant = SpacecraftPlant.from_scenario(sc)
    B_B = mrp_to_dcm(plant.sigma_BN[0]) @ plant.magnetic_field_N()[0]
    np.testing.assert_allclose(plant.magnetic_field_B()[0], B_B, rtol=1e-12)
    mu = np.array([0.5, -0.1, 0.05])  # the first is clamped to 0.2
    plant.advance(np.zeros((1, 4)), n_sub=1, dipole_Am2=mu[None])
    applied = np.clip(mu, -np.array([0.2, 0.15, 0.1]), [0.2, 0.15, 0.1])
    np.testing.assert_array_equal(plant.dipole_applied_Am2[0], applied)
    torque = np.cross(applied, B_B)
    M = np.asarray(sc.spacecraft.inertia_kgm2) - 4.67e-4 * PYRAMID_AXES.T @ PYRAMID_AXES
    expected = np.linalg.solve(M, torque) * sc.simulation.dt_s
    np.testing.assert_allclose(plant.omega_BN_B[0], expected, rtol=1e-6)
    assert np.abs(expected).max() > 1e-9


def test_bars_at_zero_dipole_leave_the_trajectory_bit_for_bit(paper, barred):
    """Bars declared but never commanded: the same bits as the spacecraft without them (no side effects)."""
    a = SpacecraftPlant.from_scenario(with_updates(paper, faults=[]), n=3)
    b = SpacecraftPlant.from_scenario(barred, n=3)
    rng = np.random.default_rng(0)
    for _ in range(50):
        u = rng.uniform(-0.004, 0.004, (3, 4))
        a.advance(u)
        b.advance(u, dipole_Am2=np.zeros((3, 3)))
    np.testing.assert_array_equal(a.X, b.X)
    with pytest.raises(ValueError, match="without torque bars"):
        a.advance(u, dipole_Am2=np.zeros((3, 3)))


def test_momentum_management_cancels_its_body_torque():
    """G_s du = (G_t mu) x B (the wheels take up the bars' torque), with a wheel out; the dipole pushes the wheel
    momentum down (tau . h <= 0), is perpendicular to B when unsaturated, and clamps."""
    rng = np.random.default_rng(3)
    js = np.full(4, 4.67e-4)
    mm = MtbMomentumManagement(PYRAMID_AXES, js, np.eye(3), np.full(3, 0.2), 3e-3, 0.0)
    B = rng.normal(size=(20, 3)) * 3e-5
    Omega = rng.normal(size=(20, 4)) * 60
    avail = np.ones((20, 4), bool)
    avail[::3, 1] = False
    du, mu = mm.command(B, Omega, avail)
    tau = np.cross(mu, B)
    np.testing.assert_allclose(du @ PYRAMID_AXES, tau, atol=1e-12 * np.abs(tau).max())
    assert np.all(du[~avail] == 0)
    h_B = (js * Omega * avail) @ PYRAMID_AXES
    assert np.all(np.einsum("ni,ni->n", tau, h_B) <= 1e-30)
    _, mu = mm.command(B, Omega * 1e-3, avail)  # small momentum: unsaturated dipoles
    free = np.all(np.abs(mu) < 0.2, axis=1)
    assert free.any() and np.allclose(np.einsum("ni,ni->n", mu[free], B[free]), 0.0, atol=1e-15)
    assert np.all(np.abs(mm.command(B, Omega * 1e4, avail)[1]) <= 0.2)


def test_bars_dump_the_disturbance_momentum(paper):
    """pid-fdir over 6000 s of the paper case with the bars: the wheels hold a fraction of the momentum the
    constant disturbance (3e-6 N m) builds up without them, and pointing stays fine (the bound: a quarter of
    the 0.018 N m s it would reach undumped)."""
    sc = with_updates(paper, faults=[], magnetorquers=BARS,
                      simulation={"duration_s": 6000, "dt_s": 0.1, "control_period_s": 1.0, "log_period_s": 10.0})
    tr = run_closed_loop(sc, "pid-fdir")
    h = (4.67e-4 * tr.Omega[tr.t_s >= 3000]) @ PYRAMID_AXES  # after the initial slew has been taken up
    undumped = np.linalg.norm(paper.disturbances.constant_torque_nm) * 6000
    assert np.linalg.norm(h, axis=1).max() < 0.25 * undumped
    assert tr.err_deg[tr.t_s > 1000].max() < 0.01
    assert not tr.events and tr.dipole_Am2 is not None and np.abs(tr.dipole_Am2).max() > 0


@pytest.mark.basilisk
def test_field_matches_basilisk_along_an_orbit(paper):
    """Basilisk's magneticFieldCenteredDipole (Earth's coefficients) at 73 positions along the orbit against
    ours: relative difference below 1e-12."""
    _basilisk()
    from Basilisk.architecture import messaging
    from Basilisk.simulation import magneticFieldCenteredDipole
    from Basilisk.utilities import SimulationBaseClass, macros

    sim = SimulationBaseClass.SimBaseClass()
    proc = sim.CreateNewProcess("p")
    proc.addTask(sim.CreateNewTask("t", macros.sec2nano(1.0)))
    mag = magneticFieldCenteredDipole.MagneticFieldCenteredDipole()
    mag.g11, mag.h11, mag.g10 = EARTH
    mag.planetRadius = RADIUS_M
    state = messaging.SCStatesMsgPayload()
    msg = messaging.SCStatesMsg().write(state)
    mag.addSpacecraftToModel(msg)
    sim.AddModelToTask("t", mag)
    sim.InitializeSimulation()
    worst = 0.0
    for k, f in enumerate(np.linspace(0, 360, 73)):
        r, _ = elements_to_rv(paper.orbit.model_copy(update={"true_anomaly_deg": f}))
        state.r_BN_N = r.tolist()
        msg.write(state, macros.sec2nano(k + 1.0))
        sim.ConfigureStopTime(macros.sec2nano(k + 1.0))
        sim.ExecuteSimulation()
        theirs = np.asarray(mag.envOutMsgs[0].read().magField_N)
        ours = centered_dipole_N(r, EARTH, RADIUS_M)
        worst = max(worst, np.abs(theirs - ours).max() / np.linalg.norm(ours))
    assert worst < 1e-12, worst


@pytest.mark.basilisk
def test_bar_torque_matches_basilisk(barred):
    """BasiliskPlant with MtbEffector against the truth model under the same random wheel torques and dipoles
    (clamped at different limits per bar) for 300 s: the issue's tolerances (measured: 1e-16)."""
    _basilisk()
    from attitude_rl.backends.basilisk import BasiliskPlant

    rng = np.random.default_rng(1)
    ours, bsk = SpacecraftPlant.from_scenario(barred), BasiliskPlant(barred)
    moved = 0.0
    for _ in range(300):
        u = rng.uniform(-2e-5, 2e-5, 4)
        mu = rng.uniform(-0.3, 0.3, 3)
        ours.advance(u[None], dipole_Am2=mu[None])
        sigma, omega, Omega = bsk.step(u, mu)
        moved = max(moved, np.abs(omega).max())
    np.testing.assert_allclose(sigma, ours.sigma_BN[0], atol=1e-9)
    np.testing.assert_allclose(omega, ours.omega_BN_B[0], atol=1e-11)
    np.testing.assert_allclose(Omega, ours.Omega[0], atol=1e-7)
    # the bars matter at that tolerance: without them the same commands end elsewhere
    plain = SpacecraftPlant.from_scenario(barred)
    rng = np.random.default_rng(1)
    for _ in range(300):
        u = rng.uniform(-2e-5, 2e-5, 4)
        rng.uniform(-0.3, 0.3, 3)
        plain.advance(u[None], dipole_Am2=np.zeros((1, 3)))
    assert np.abs(plain.omega_BN_B[0] - omega).max() > 1e3 * 1e-11


@pytest.mark.slow
def test_paper_24h_with_bars():
    """The issue's acceptance: scenarios/mtb/paper-24h.yaml, pid-fdir: post-fault RMS <= 0.01 deg over the day,
    peak wheel speed below half the limit, only RW0 declared failed."""
    from attitude_rl.config import load_scenario
    from attitude_rl.resources import SCENARIO_DIR

    sc = load_scenario(SCENARIO_DIR / "mtb" / "paper-24h.yaml")
    tr = run_closed_loop(sc, "pid-fdir")
    post = tr.t_s >= 3000
    assert np.sqrt(np.mean(tr.err_deg[post] ** 2)) <= 0.01
    assert np.abs(tr.Omega).max() * 60 / (2 * np.pi) < 750
    assert {e["wheel"] for e in tr.events} == {0}


def test_flight_policy_dumps_through_its_pid_base():
    """td3hd-flight on a spacecraft with bars: its pid-fdir base's momentum management commands them."""
    from attitude_rl.config import load_scenario
    from attitude_rl.resources import SCENARIO_DIR

    sc = load_scenario(SCENARIO_DIR / "mtb" / "rw1-fault.yaml")
    sc = sc.model_copy(update={"simulation": sc.simulation.with_duration(200.0)})
    tr = run_closed_loop(sc, "td3hd-flight")
    assert tr.dipole_Am2 is not None and np.abs(tr.dipole_Am2[1:]).max() > 0
    assert np.all(np.abs(tr.dipole_Am2) <= 0.2)


def test_basilisk_env_backend_refuses_bars_rather_than_ignoring_them(barred):
    from attitude_rl.envs.task import AttitudeTask

    with pytest.raises(ValueError, match="torque bars"):
        AttitudeTask(barred, n=1, backend="basilisk")
