"""The fleet-wide policy: the wheel_geometry feature, the drawn vehicles, the fleet env and its per-vehicle reward,
the shared per-wheel actor and its flight on vehicles of any wheel count."""

from __future__ import annotations

import numpy as np
import pytest

from attitude_rl.config.loading import resolve_scenario
from attitude_rl.config.train import TrainConfig, load_train_config
from attitude_rl.config.vehicle_distribution import draw_vehicle, fleet_vehicles
from attitude_rl.policy.wheel_geometry import PER_WHEEL, WheelGeometry, expand_shared, padded_observation

CONFIG = "configs/fleet-wide/td3hd.yaml"
FLEET = ["scenarios/paper.yaml", "scenarios/fleet/cubesat-1u-three-wheels.yaml",
         "scenarios/fleet/cubesat-3u-orthogonal-backup.yaml", "scenarios/fleet/smallsat-150kg-six-wheels.yaml"]


def _env(cfg):
    from attitude_rl.policy.manifest import Ablations, env_overrides

    return env_overrides(cfg, Ablations(), False)


@pytest.fixture(scope="module")
def cfg():
    return load_train_config(CONFIG)


def _blocks(row, n):
    return row[n:].reshape(n, PER_WHEEL)


@pytest.mark.parametrize("file", FLEET)
def test_geometry_rows_invert_the_wheels_in_use(cfg, file):
    sc = resolve_scenario(file, _env(cfg))
    g = WheelGeometry.from_scenario(sc)
    n = g.n
    for failed in (np.zeros(n, bool), np.eye(n, dtype=bool)[0]):
        row = g.features(failed)[0]
        used = row[:n] > 0.5
        b, p = _blocks(row, n)[:, 0:3], _blocks(row, n)[:, 3:6]
        assert np.allclose(b[used].T @ p[used], np.eye(3), atol=1e-9)  # the rows are the wheels' inverse
        assert np.all(_blocks(row, n)[~used] == 0.0)
        assert np.allclose(_blocks(row, n)[used, 6], g.c)


def test_a_flagged_wheel_leaves_and_the_backup_joins(cfg):
    sc = resolve_scenario("scenarios/fleet/cubesat-3u-orthogonal-backup.yaml", _env(cfg))
    g = WheelGeometry.from_scenario(sc)
    backup = sc.wheels.backup[0]
    nominal = g.features(np.zeros(4, bool))[0][:4]
    assert nominal[backup] == 0.0 and nominal.sum() == 3
    after = g.features(np.eye(4, dtype=bool)[0])[0][:4]
    assert after[0] == 0.0 and after[backup] == 1.0


def test_the_feature_is_in_the_vehicles_units(cfg):
    """The paper vehicle's direct task reads c = 0; a slower vehicle (HR16) a rate unit that turns it less."""
    paper = WheelGeometry.from_scenario(resolve_scenario("scenarios/paper.yaml", _env(cfg)))
    hr16 = WheelGeometry.from_scenario(resolve_scenario("scenarios/fleet/hr16-750kg-near-limit.yaml", _env(cfg)))
    assert paper.c == pytest.approx(0.0, abs=1e-12)
    assert hr16.c < -0.5


def test_drawn_vehicles_stay_within_the_spread_and_derive_their_own_defaults():
    template = resolve_scenario("scenarios/fleet/cubesat-6u-pyramid30.yaml")
    rng = np.random.default_rng(3)
    for _ in range(5):
        sc = draw_vehicle(template, rng, (1.0, 1.5), (0.0, 10.0))
        ratio = sc.wheels.per_wheel("max_torque_nm")[0] / template.wheels.per_wheel("max_torque_nm")[0]
        assert 1 / 1.5 - 1e-12 <= ratio <= 1.5 + 1e-12
        tilt = np.degrees(np.arccos(np.clip(np.sum(sc.wheels.gs_B * template.wheels.gs_B, axis=1), -1, 1)))
        assert np.all(tilt <= 10.0 + 1e-9)
        assert sc.controller.pid.K_nm != template.controller.pid.K_nm  # derived again, from the drawn vehicle
    out = draw_vehicle(template, rng, (1.6, 2.0), (12.0, 20.0))
    r = out.wheels.per_wheel("js_kgm2")[0] / template.wheels.per_wheel("js_kgm2")[0]
    assert r >= 1.6 - 1e-12 or r <= 1 / 1.6 + 1e-12  # held-out: outside the training spread


def test_fleet_vehicles_are_the_templates_and_their_draws():
    t = [resolve_scenario(f) for f in FLEET[:2]]
    vs = fleet_vehicles(t, 2, seed=0, spread=1.5, rotation_deg=10.0)
    assert [v.name for v in vs][::3] == [x.name for x in t] and len(vs) == 6
    again = fleet_vehicles(t, 2, seed=0, spread=1.5, rotation_deg=10.0)
    assert all(a.model_dump() == b.model_dump() for a, b in zip(vs, again, strict=True))


def test_fleet_config_is_refused_where_it_cannot_work(cfg):
    data = cfg.model_dump()
    with pytest.raises(ValueError, match="fleet: a fleet-wide policy is TD3-HD"):
        TrainConfig.model_validate({**data, "algo": "ppo"})
    env = {**data["env"], "observation": {"features": ["wheel_availability"]}}
    with pytest.raises(ValueError, match="wheel_geometry"):
        TrainConfig.model_validate({**data, "env": env})
    with pytest.raises(ValueError, match="split evenly"):
        TrainConfig.model_validate({**data, "n_envs": 50})


@pytest.fixture(scope="module")
def small(cfg):
    """A fleet config of four vehicles, one env each, and its (untrained) model."""
    from attitude_rl.agents.factory import make_env, make_model

    c = cfg.model_copy(update={"n_envs": 4, "fleet": cfg.fleet.model_copy(
        update={"vehicles": FLEET, "drawn_per_vehicle": 0})})
    env = make_env(c, seed=0)
    return c, env, make_model(c, env, 0, steps=1000)


def test_fleet_env_rewards_each_transition_on_its_own_vehicle(small):
    _, env, _ = small
    env.reset()
    for _ in range(3):
        obs, reward, _, infos = env.step(np.random.default_rng(0).uniform(-1, 1, (env.num_envs, env.slots)))
    again = env.compute_reward(obs["achieved_goal"], obs["desired_goal"], np.array(infos))
    assert np.allclose(again, reward, rtol=1e-6)
    assert [i["vehicle"] for i in infos] == [0, 1, 2, 3]
    # the 1U (three wheels) reads zeros in its last three slots
    ob = obs["observation"][1]
    assert np.all(ob[3 + 3:3 + 6] == 0) and np.all(ob[3 + 6 + 3 * PER_WHEEL:] == 0)


def test_shared_actor_is_one_network_for_every_wheel(small):
    """Swapping two wheels of a vehicle swaps their actions: no wheel has parameters of its own."""
    import torch as th

    _, env, model = small
    obs = env.reset()
    feats = model.policy.actor.extract_features({k: th.as_tensor(v) for k, v in obs.items()},
                                                model.policy.actor.features_extractor)
    slots = env.slots
    perm = np.arange(slots)
    perm[[0, 1]] = [1, 0]
    x = feats.clone()
    x[:, 6:6 + slots] = feats[:, 6:6 + slots][:, perm]
    blocks = feats[:, 6 + slots:].reshape(-1, slots, PER_WHEEL)
    x[:, 6 + slots:] = blocks[:, perm].reshape(len(x), -1)
    with th.no_grad():
        a, b = model.policy.actor.mu(feats), model.policy.actor.mu(x)
    assert th.allclose(a[:, perm], b, atol=1e-6)


def test_flight_expands_the_shared_network_to_the_vehicles_wheels(small):
    """The data-only file's one head, expanded to one per wheel, gives the torch actor's actions on the padded
    observation, on vehicles of three and six wheels."""
    from attitude_rl.agents.export import arrays_from_model
    from attitude_rl.agents.trusted import TorchActor
    from attitude_rl.policy.compiled import CompiledPolicy

    _, env, model = small
    arrays = arrays_from_model(model)
    assert arrays.n_heads == 1 and arrays.action_dim == 1
    torch_actor = TorchActor(model)
    env.reset()
    for k, sub in enumerate(env.envs):
        own = sub._obs()
        n = sub.task.n_wheels
        compiled = CompiledPolicy(expand_shared(arrays, n)).act(own)
        padded = {**own, "observation": padded_observation(own["observation"], n, env.slots)}
        ref = torch_actor.act(padded)[:, :n]
        assert compiled.shape == (1, n)
        assert np.allclose(compiled, ref, atol=1e-5), k


def test_fleet_policy_flies_a_vehicle_it_was_not_trained_on(small, tmp_path):
    """A PolicyController flies the fleet-wide policy on a drawn vehicle in that vehicle's own units."""
    from attitude_rl.agents.trusted import TorchActor
    from attitude_rl.experiments.simulate import run_closed_loop_batch
    from attitude_rl.experiments.validation import training_manifest
    from attitude_rl.policy.flight import PolicyController

    c, _, model = small
    template = resolve_scenario("scenarios/fleet/microsat-50kg-five-wheels-mtb.yaml")
    sc = draw_vehicle(template, np.random.default_rng(1), (1.6, 2.0), (12.0, 20.0))
    sc = sc.model_copy(update={"simulation": sc.simulation.with_duration(20.0)})
    ctl = PolicyController(TorchActor(model), training_manifest(c), [sc])
    assert ctl.sc.wheels.n_wheels == 5
    assert ctl.sc.env.observation.omega_resolution_rads == pytest.approx(
        resolve_scenario(sc, _env(c)).env.observation.omega_resolution_rads)
    tr = run_closed_loop_batch([sc], ctl)[0]
    assert np.all(np.isfinite(tr.sigma_BN))


def test_fleet_policy_trim_is_resolved_on_the_vehicle_flown(small):
    """The pointing trim around a fleet-wide policy takes the time constant of the vehicle it flies."""
    from attitude_rl.agents.trusted import TorchActor
    from attitude_rl.experiments.validation import training_manifest
    from attitude_rl.policy.flight import PolicyController
    from attitude_rl.policy.trim import settling_time_s

    c, _, model = small
    gains = {}
    for f in ("scenarios/paper.yaml", "scenarios/fleet/hr16-750kg-near-limit.yaml"):
        sc = resolve_scenario(f)
        ctl = PolicyController(TorchActor(model), training_manifest(c), [sc])
        decision_s = ctl.hold_steps * sc.simulation.control_period_s
        tau = c.flight.pointing_trim.settling_times * settling_time_s(ctl.sc)
        assert ctl.trim.gain == pytest.approx(decision_s / tau)
        gains[f] = tau
    assert gains["scenarios/fleet/hr16-750kg-near-limit.yaml"] > 5 * gains["scenarios/paper.yaml"]


def test_a_missing_fleet_vehicle_is_named(tmp_path):
    from attitude_rl.config.loading import ScenarioError
    from attitude_rl.resources import CONFIG_DIR

    bad = tmp_path / "fleet.yaml"
    bad.write_text(f"base: {CONFIG_DIR / 'fleet-wide' / 'td3hd.yaml'}\n"
                   "fleet: {vehicles: [scenarios/paper.yaml, scenarios/fleet/no-such-vehicle.yaml]}\n")
    with pytest.raises(ScenarioError, match=r"fleet\.vehicles\.1: scenario file scenarios/fleet/no-such-vehicle"):
        load_train_config(bad)


SHIPPED = "policies/fleet-wide/td3hd.npz"


def test_shipped_fleet_policy_is_its_config_its_export_and_its_table():
    """The shipped fleet-wide policy: trained from the committed config (by content), its .npz the export of its
    zip, chosen by the fleet validation rule over its seeds, and flying the 1U's own case to its table's number."""
    import csv
    import json
    from pathlib import Path

    from attitude_rl.agents.export import arrays_from_model, build_model_from_weights
    from attitude_rl.config import load_scenario
    from attitude_rl.experiments.best_checkpoint import FLEET_VALIDATION_RULE
    from attitude_rl.experiments.evaluate import summarize_run
    from attitude_rl.experiments.simulate import run_closed_loop
    from attitude_rl.policy.compiled import PolicyArrays, file_sha256
    from attitude_rl.policy.flight import PolicyController
    from attitude_rl.policy.manifest import config_sha256

    path = Path(SHIPPED)
    man = json.loads(path.with_suffix(".json").read_text())
    assert man["policy_file"]["sha256"] == file_sha256(path) and path.stat().st_size < 1_000_000
    committed = load_train_config(CONFIG).model_dump()
    committed["scenario"] = "scenarios/paper.yaml"
    assert TrainConfig.model_validate(man["config"]).model_dump() == committed
    assert man["config_sha256"] == config_sha256(man["config"])
    assert man["checkpoint_rule"] == FLEET_VALIDATION_RULE
    chosen = [s["checkpoint"]["validation_rms_post_mean_deg"] for s in man["seeds"]]
    assert len(chosen) >= 2 and man["seeds"][int(np.argmin(chosen))]["seed"] == man["seed"]
    a = PolicyArrays.from_npz(path)
    b = arrays_from_model(build_model_from_weights(path.with_suffix(".zip"), man))
    for (Wa, ba, ka), (Wb, bb, kb) in zip(a.layers, b.layers, strict=True):
        np.testing.assert_array_equal(Wa, Wb)
        np.testing.assert_array_equal(ba, bb)
        assert ka == kb
    row = next(r for r in csv.DictReader(open("docs/results/fleet-wide/own.csv"))
               if r["vehicle"] == "cubesat-1u-three-wheels")
    sc = load_scenario("scenarios/fleet/cubesat-1u-three-wheels.yaml")
    rms = summarize_run(run_closed_loop(sc, PolicyController.from_file(path, sc)), sc).rms_post_deg
    assert rms == float(row["fleet_td3hd"]) and rms < float(row["pd"])


@pytest.mark.slow
def test_shipped_fleet_policy_beats_the_pd_on_every_fleet_vehicle_and_held_out_one():
    """The table's claim, flown again: below each vehicle's PD after the fault, own cases and held-out vehicles."""
    import csv
    from pathlib import Path

    from attitude_rl.config import load_scenario
    from attitude_rl.experiments.evaluate import summarize_run
    from attitude_rl.experiments.simulate import run_closed_loop
    from attitude_rl.policy.flight import PolicyController
    from attitude_rl.resources import SCENARIO_DIR, locate

    folder = Path("docs/results/fleet-wide")
    cases = [(locate(f"scenarios/{'fleet/' if r['vehicle'] != 'paper' else ''}{r['vehicle']}.yaml", SCENARIO_DIR), r)
             for r in csv.DictReader(open(folder / "own.csv"))]
    cases += [(folder / "held-out" / f"{r['vehicle']}.yaml", r) for r in csv.DictReader(open(folder / "held-out.csv"))]
    assert len(cases) >= 21
    for file, row in cases:
        sc = load_scenario(file)
        rms = summarize_run(run_closed_loop(sc, PolicyController.from_file(SHIPPED, sc)), sc).rms_post_deg
        assert rms == float(row["fleet_td3hd"]) and rms < float(row["pd"]), file
