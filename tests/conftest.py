import copy
import math
from pathlib import Path

import pytest

from attitude_rl.config import load_scenario, scenario_from_dict

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "scenarios" / "paper.yaml"
S3 = 1.0 / math.sqrt(3.0)

# A scenario "built as the paper's but with other numbers": other inertia (with products of inertia), gains,
# integral action, initial state, target, disturbance, orbit, a fifth (backup) wheel, friction, min torque,
# a control period of 0.5 s and a log period of 2 s.
VARIANT = dict(
    name="xval-variant",
    spacecraft={"inertia_kgm2": [[0.9, 0.02, -0.01], [0.02, 0.7, 0.03], [-0.01, 0.03, 0.5]], "mass_kg": 35.0},
    wheels={"spin_axes": [[S3, S3, S3], [-S3, S3, S3], [-S3, -S3, S3], [S3, -S3, S3], [0, 0, 1]],
            "js_kgm2": 8e-4, "max_speed_rpm": 4000, "max_torque_nm": 0.01, "min_torque_nm": 1e-7,
            "initial_speed_rpm": [100, -50, 30, 0, 0], "friction": {"coulomb_nm": 1e-6, "viscous_nms": 1e-7},
            "backup": [4]},
    orbit={"altitude_km": 650, "eccentricity": 0.01, "inclination_deg": 51.6, "raan_deg": 30,
           "arg_periapsis_deg": 10, "true_anomaly_deg": 45},
    disturbances={"gravity_gradient": True, "constant_torque_nm": [-3e-6, 1e-6, 4e-6]},
    initial={"sigma_BN": [-0.2, 0.3, 0.1], "omega_BN_B_rads": [-0.004, 0.001, 0.003]},
    target={"sigma_RN": [0.05, -0.1, 0.2]},
    faults=[{"wheel": 1, "kind": "unresponsive", "start_s": 1500}],
    simulation={"duration_s": 4000, "dt_s": 0.1, "control_period_s": 0.5, "log_period_s": 2.0},
    controller={"kind": "pd", "K_nm": 0.02, "P_nms": 0.12, "Ki": 0.0005, "integral_limit": 0.01},
)


@pytest.fixture(scope="session")
def paper():
    return load_scenario(PAPER)


@pytest.fixture
def variant_dict():
    return copy.deepcopy(VARIANT)


@pytest.fixture(scope="session")
def variant():
    return scenario_from_dict(copy.deepcopy(VARIANT))


def with_updates(sc, **sections):
    """A copy of scenario ``sc`` with some sections' keys replaced (``simulation={"duration_s": 10}``)."""
    data = sc.model_dump()
    for key, value in sections.items():
        if isinstance(value, dict) and isinstance(data.get(key), dict):
            data[key].update(value)
        else:
            data[key] = value
    return scenario_from_dict(data)


@pytest.fixture(scope="session")
def local_ray():
    """One local Ray for every test that runs a campaign or a sweep on it (a start costs 20-50 s on two cores);
    ``run_campaign`` / ``run_sweep`` leave a Ray they did not start running."""
    import ray

    from attitude_rl.experiments.workers import start_ray

    started = start_ray(None)
    yield
    if started:
        ray.shutdown()
