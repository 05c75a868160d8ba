"""Cross-validation against Basilisk itself (installed in CI from PyPI as ``bsk``; never skipped there)."""

import os

import numpy as np
import pytest
from conftest import with_updates

from attitude_rl.experiments.simulate import run_closed_loop

pytestmark = pytest.mark.basilisk
if os.environ.get("ATTITUDE_RL_REQUIRE_BASILISK") == "1":
    import Basilisk  # noqa: F401  - in CI a missing Basilisk is a failure, not a skip
else:
    pytest.importorskip("Basilisk")

from attitude_rl.backends.basilisk import BasiliskPlant, run_closed_loop_basilisk  # noqa: E402

SIGMA_TOL, OMEGA_TOL, WHEEL_TOL = 1e-6, 1e-8, 1e-4  # the tolerances


def _compare(sc, kind):
    ours = run_closed_loop(sc, kind)
    bsk = run_closed_loop_basilisk(sc, kind)
    np.testing.assert_allclose(bsk.t_s, ours.t_s, atol=1e-9)
    d_sigma = np.abs(bsk.sigma_BN - ours.sigma_BN).max()
    d_omega = np.abs(bsk.omega_BN_B - ours.omega_BR_B).max()  # inertial target: omega_BR = omega_BN
    d_wheel = np.abs(bsk.Omega - ours.Omega).max()
    assert d_sigma <= SIGMA_TOL and d_omega <= OMEGA_TOL and d_wheel <= WHEEL_TOL, (d_sigma, d_omega, d_wheel)
    return ours, bsk


@pytest.fixture(scope="module")
def paper_4500(paper):
    return with_updates(paper, simulation={"duration_s": 4500})


@pytest.mark.parametrize("kind", ["pd", "pd-oracle"])
def test_paper_scenario_matches_basilisk(paper_4500, kind):
    ours, _ = _compare(paper_4500, kind)
    assert ours.t_s[-1] >= 4000 and 3000 < ours.t_s[-1]  # the fault is inside the window


@pytest.mark.parametrize("kind", ["pd", "pd-oracle"])
def test_other_numbers_match_basilisk(variant, kind):
    """Other inertia, gains (with Ki), initial state, target, disturbance, orbit, 5 wheels with a backup,
    friction and minimum torque, 0.5 s control period."""
    _compare(variant, kind)


def test_comparison_is_sensitive(paper_4500):
    """The tolerances are far below the effect of the fault: pd and pd-oracle differ by over 100x more."""
    pd = run_closed_loop(paper_4500, "pd")
    oracle_bsk = run_closed_loop_basilisk(paper_4500, "pd-oracle")
    assert np.abs(pd.sigma_BN - oracle_bsk.sigma_BN).max() > 100 * SIGMA_TOL


def test_rl_style_stepping_matches(paper):
    """BasiliskPlant (write command, advance, read) against the truth model under the same command sequence."""
    from attitude_rl.dynamics import SpacecraftPlant

    sc = with_updates(paper, faults=[{"wheel": 0, "kind": "unresponsive", "start_s": 30}])
    rng = np.random.default_rng(1)
    ours, bsk = SpacecraftPlant.from_scenario(sc), BasiliskPlant(sc)
    for _ in range(60):
        u = rng.uniform(-0.004, 0.004, 4)
        ours.advance(u[None])
        sigma, omega, Omega = bsk.step(u)
    np.testing.assert_allclose(sigma, ours.sigma_BN[0], atol=SIGMA_TOL)
    np.testing.assert_allclose(omega, ours.omega_BN_B[0], atol=OMEGA_TOL)
    np.testing.assert_allclose(Omega, ours.Omega[0], atol=WHEEL_TOL)


def test_env_basilisk_backend_matches_numba_backend():
    """The same seeded episode and action sequence on both backends of AttitudeEnv."""
    from attitude_rl.envs import AttitudeEnv

    cfg = {"episode": {"fault_probability": 1.0, "fault_kinds": ["unresponsive"], "fault_time_fraction": [0.2, 0.4],
                       "steps": 60}}
    envs = [AttitudeEnv(env=cfg, backend=b) for b in ("numba", "basilisk")]
    obs = [e.reset(seed=7)[0] for e in envs]
    np.testing.assert_allclose(obs[0], obs[1], atol=1e-9)
    rng = np.random.default_rng(2)
    for _ in range(60):
        a = rng.uniform(-0.5, 0.5, 4).astype(np.float32)
        outs = [e.step(a) for e in envs]
        np.testing.assert_allclose(outs[0][0], outs[1][0], atol=1e-6)
        assert outs[0][1] == pytest.approx(outs[1][1], abs=1e-9)
        t0, t1 = envs[0].task, envs[1].task
        np.testing.assert_allclose(t0._sigma_BN, t1._sigma_BN, atol=SIGMA_TOL)
        np.testing.assert_allclose(t0._omega, t1._omega, atol=OMEGA_TOL)
        np.testing.assert_allclose(t0._Omega, t1._Omega, atol=WHEEL_TOL)
    assert any(f.kind == "unresponsive" for f in envs[1].task._bsk_faults)


def test_env_basilisk_backend_refuses_other_faults():
    from attitude_rl.envs import AttitudeEnv

    env = AttitudeEnv(env={"episode": {"fault_probability": 1.0, "fault_kinds": ["degraded"]}}, backend="basilisk")
    with pytest.raises(ValueError, match="only 'unresponsive'"):
        env.reset(seed=0)
