"""The pointing trim around a direct policy (policy/trim.py): what it integrates, where, how far, its time constant
from the training vehicle, its manifest record, and that it removes a trained policy's steady error."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from attitude_rl.config import load_scenario
from attitude_rl.dynamics.mrp import error_angle_deg, mrp_from_axis_angle
from attitude_rl.policy.trim import PointingTrim, flight_as_trained, settling_time_s

ROOT = Path(__file__).resolve().parents[1]


def test_the_trim_integrates_in_fine_pointing_only_and_within_its_limit():
    trim = PointingTrim(2, 1.0, 100.0, band_deg=1.0, limit_deg=0.5)
    small = mrp_from_axis_angle(np.array([1.0, 0.0, 0.0]), math.radians(0.1))
    large = mrp_from_axis_angle(np.array([0.0, 1.0, 0.0]), math.radians(5.0))
    trim.update(np.stack([small, large]))
    assert np.allclose(trim.z[0], small / 100.0) and np.all(trim.z[1] == 0.0)  # a slew does not wind it up
    for _ in range(100_000):
        trim.update(np.stack([small, small]))
    assert error_angle_deg(trim.z) == pytest.approx([0.5, 0.5])  # clamped at the limit


def test_the_policy_is_asked_for_the_trimmed_target():
    trim = PointingTrim(1, 1.0, 100.0, band_deg=1.0, limit_deg=0.5)
    trim.z[:] = mrp_from_axis_angle(np.array([0.0, 0.0, 1.0]), math.radians(0.2))
    sigma_RN = mrp_from_axis_angle(np.array([1.0, 1.0, 0.0]) / math.sqrt(2.0), math.radians(40.0)).reshape(1, 3)
    target = trim.target(sigma_RN)
    assert np.allclose(trim.error(target, target), 0.0, atol=1e-15)
    assert error_angle_deg(trim.error(sigma_RN, target))[0] == pytest.approx(0.2)  # on target: the trim's offset


def test_the_time_constant_comes_from_the_training_vehicle():
    from attitude_rl.config.loading import resolve_scenario
    from attitude_rl.config.train import load_train_config
    from attitude_rl.policy.manifest import Ablations, env_overrides

    cfg = load_train_config(ROOT / "configs/direct/td3hd.yaml")
    taus = {}
    for name in ("paper", "fleet/hr16-750kg-near-limit"):
        path = ROOT / f"scenarios/{name}.yaml"
        sc = resolve_scenario(str(path), env_overrides(cfg.model_copy(update={"scenario": str(path)}), Ablations(),
                                                      False))
        rec = flight_as_trained(cfg, sc)["pointing_trim"]
        assert rec["time_constant_s"] == pytest.approx(40.0 * settling_time_s(load_scenario(path)))
        assert (rec["band_deg"], rec["limit_deg"]) == (1.0, 0.5)
        taus[name] = rec["time_constant_s"]
    assert taus["paper"] == pytest.approx(400.0)  # 40 x the paper vehicle's 4 P / K of 10 s
    assert taus["fleet/hr16-750kg-near-limit"] > 5.0 * taus["paper"]  # a slower vehicle: a slower trim


def test_a_residual_config_refuses_the_trim(tmp_path):
    from attitude_rl.config.train import load_train_config

    f = tmp_path / "c.yaml"
    f.write_text("base: configs/td3hd.yaml\nflight: {pointing_trim: {settling_times: 10}}\n".replace(
        "configs/td3hd.yaml", str(ROOT / "configs/td3hd.yaml")))
    with pytest.raises(ValueError, match="flight.pointing_trim"):
        load_train_config(f)


@pytest.mark.parametrize("bad", [{"pointing_trim": {"time_constant_s": -1.0, "band_deg": 1.0, "limit_deg": 0.5}},
                                 {"pointing_trim": {"time_constant_s": 100.0}}, {"other": 1}, "on",
                                 {"pointing_trim": {"time_constant_s": 1e2, "band_deg": 1.0, "limit_deg": 400.0}}])
def test_a_manifests_wrong_trim_record_is_named(tmp_path, bad):
    from attitude_rl.policy.manifest import PolicyError, read_manifest

    src = ROOT / "policies/fleet/smallsat-150kg-six-wheels/td3hd.json"
    man = json.loads(src.read_text())
    man["flight_as_trained"] = bad
    path = tmp_path / "p.json"
    path.write_text(json.dumps(man))
    with pytest.raises(PolicyError, match="flight_as_trained"):
        read_manifest(path)


def test_the_trim_removes_a_shipped_policys_steady_error_after_the_fault():
    """The 150 kg vehicle's shipped TD3-HD flown on its own case with the trim its manifest records and without
    it: after the friction fault the policy alone holds a steady error the trim takes out."""
    from attitude_rl.experiments.evaluate import summarize_run
    from attitude_rl.experiments.simulate import run_closed_loop
    from attitude_rl.policy.flight import PolicyController, load_actor

    path = ROOT / "policies/fleet/smallsat-150kg-six-wheels/td3hd.npz"
    actor, manifest = load_actor(path)
    assert manifest["flight_as_trained"]["pointing_trim"] is not None
    sc = load_scenario(ROOT / "scenarios/fleet/smallsat-150kg-six-wheels.yaml")
    with_trim = summarize_run(run_closed_loop(sc, PolicyController(actor, manifest, sc)), sc).rms_post_deg
    bare = {**manifest, "flight_as_trained": None}
    without = summarize_run(run_closed_loop(sc, PolicyController(actor, bare, sc)), sc).rms_post_deg
    assert with_trim < 0.5 * without
