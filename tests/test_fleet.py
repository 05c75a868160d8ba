"""The fleet: vehicle-derived defaults, every command on every fleet vehicle, ``tune``, wheel sets that lose an axis."""

import json

import numpy as np
import pytest
import yaml
from conftest import PAPER, ROOT
from typer.testing import CliRunner

from attitude_rl.cli import app
from attitude_rl.config import load_scenario, scenario_from_dict
from attitude_rl.config.vehicle import REFERENCE, pid_defaults, torque_envelope
from attitude_rl.control.allocation import Allocator, span_deficit
from attitude_rl.experiments.evaluate import make_any_controller, summarize_run
from attitude_rl.experiments.paper import paper_scenario
from attitude_rl.experiments.simulate import run_closed_loop_batch

FLEET = sorted((ROOT / "scenarios" / "fleet").glob("*.yaml"))
# in CI: the two extremes (three wheels and no spare; 750 kg with HR16 wheels near their limit); the rest marked slow
CI_FLEET = ("cubesat-1u-three-wheels", "hr16-750kg-near-limit")
FLEET_CI = [f if f.stem in CI_FLEET else pytest.param(f, marks=pytest.mark.slow) for f in FLEET]
runner = CliRunner()


def test_fleet_spans_the_classes():
    """At least six vehicles: 3, 4, 5 and 6 wheels, a backup, products of inertia, torque bars, 2 mN m to 0.2 N m
    wheels, wheels started near their limit."""
    scs = [load_scenario(f) for f in FLEET]
    assert len(scs) >= 6
    assert {sc.wheels.n_wheels for sc in scs} >= {3, 4, 5, 6}
    assert any(sc.wheels.backup for sc in scs)
    assert any(sc.magnetorquers is not None for sc in scs)
    assert any(np.any(np.asarray(sc.spacecraft.inertia_kgm2) - np.diag(np.diag(sc.spacecraft.inertia_kgm2)))
               for sc in scs)
    torques = [float(sc.wheels.per_wheel("max_torque_nm").max()) for sc in scs]
    assert min(torques) <= 0.002 and max(torques) >= 0.2
    assert any(sc.wheels.initial_speed_rpm is not None and np.max(np.abs(sc.wheels.initial_speed_rpm)
                                                                  / sc.wheels.per_wheel("max_speed_rpm")) >= 0.7
               for sc in scs)
    for f in FLEET:  # derived, not given: the files carry no gains
        assert "pid" not in (yaml.safe_load(f.read_text()).get("controller") or {})


def test_derived_defaults_are_the_reference_numbers_on_the_paper_vehicle(paper):
    """Bit for bit: the scenarios that rely on the defaults fly what they flew before the rule."""
    pid, c = paper.controller.pid, paper.controller
    assert (pid.K_nm, pid.P_nms, pid.Ki, pid.integral_limit) == (0.08, 0.2, 0.1, 0.01)
    assert (pid.bias_time_s, pid.estimation_window_s, pid.persistence_s, pid.null_space_gain_nms) == (
        10.0, 20.0, 2.0, 1e-5)
    assert (c.fdir.threshold_nm, c.fdir.persistence_s, c.momentum_management.gain_per_s) == (2e-7, 5.0, 1e-2)
    assert REFERENCE.torque_envelope_nm == torque_envelope(paper.spacecraft.inertia_kgm2, paper.wheels.gs_B,
                                                           paper.wheels.per_wheel("max_torque_nm"), [])


def test_rule_scales_with_the_vehicle(paper):
    """Doubling the inertia at the same wheels and period: the torque bound holds K, P grows as sqrt(I); a given
    key wins over the rule; the dump leaves derived keys out so another vehicle derives its own."""
    inertia = (2 * np.asarray(paper.spacecraft.inertia_kgm2)).tolist()
    big = {**paper.model_dump(), "spacecraft": {"inertia_kgm2": inertia}}
    sc = scenario_from_dict(big)
    assert sc.controller.pid.K_nm == pytest.approx(0.08)
    assert sc.controller.pid.P_nms == pytest.approx(0.2 * np.sqrt(2.0))
    given = scenario_from_dict({**big, "controller": {"pid": {"K_nm": 0.05}}})
    assert given.controller.pid.K_nm == 0.05
    assert "controller.pid.K_nm" not in given.derived_keys and "controller.pid.P_nms" in given.derived_keys
    # the rate-loop bound: P T / I_min stays 1.11 when the torque envelope is large
    v = sc.vehicle
    d = pid_defaults(v.__class__(**{**v.__dict__, "torque_envelope_nm": 1e3}))
    assert d["P_nms"] * 1.0 / v.inertia_min_kgm2 == pytest.approx(0.2 / 0.18)


@pytest.mark.parametrize("file", [f if f.stem in (*CI_FLEET, "cubesat-6u-pyramid30") else
                                  pytest.param(f, marks=pytest.mark.slow) for f in FLEET], ids=lambda f: f.stem)
def test_pid_fdir_beats_pd_fdir_after_the_fault(file):
    """With no controller.pid block, derived gains only: pid-fdir below pd-fdir on the vehicle's own case (cut to
    600 s after the fault)."""
    sc = paper_scenario(True, file)
    rms = {}
    for kind in ("pd-fdir", "pid-fdir"):
        tr = run_closed_loop_batch([sc], make_any_controller(kind, [sc]))[0]
        rms[kind] = summarize_run(tr, sc).rms_post_deg
    assert np.isfinite(rms["pid-fdir"]) and rms["pid-fdir"] < rms["pd-fdir"], rms


def _config(tmp_path, file, **training) -> str:
    raw = yaml.safe_load((ROOT / "configs" / "direct" / "td3hd.yaml").read_text())
    raw["scenario"] = str(file)
    raw["n_envs"] = 4
    raw["hyperparameters"].update(learning_starts=800, buffer_size=10000, gradient_steps=1, batch_size=64)
    raw["policy"] = {"actor": [32], "critic": [32, 32]}  # small networks: the test is about the vehicle, not learning
    raw["training"].update(steps=2000, checkpoint_every=1000, eval_every=100000, **training)
    path = tmp_path / f"config-{file.stem}.yaml"
    path.write_text(yaml.safe_dump(raw))
    return str(path)


@pytest.mark.parametrize("file", FLEET_CI, ids=lambda f: f.stem)
def test_check_task_runs_on_every_fleet_vehicle(tmp_path, file):
    res = runner.invoke(app, ["check-task", "--config", _config(tmp_path, file), "--episodes", "4"])
    assert res.exit_code in (0, 2), res.output
    assert "Traceback" not in res.output and "singular" not in res.output
    assert ("task check passes" in res.output) or ("degenerate" in res.output), res.output


@pytest.mark.parametrize("file", FLEET_CI, ids=lambda f: f.stem)
def test_train_2000_steps_on_every_fleet_vehicle(tmp_path, file):
    """A 2,000-step direct TD3-HD run on the vehicle (its task check is the test above; the command runs both in
    test_ship_judges_the_runs_own_vehicle), evaluated at the end on that vehicle; without
    ``training.eval_duration_s`` the evaluation env flies the scenario at its own horizon."""
    from attitude_rl.agents.factory import make_env
    from attitude_rl.config.train import load_train_config
    from attitude_rl.experiments.train import run_training

    cfg = load_train_config(_config(tmp_path, file))
    sc = load_scenario(file)
    assert cfg.training.eval_duration_s is None
    flown = make_env(cfg, evaluation=True, eval_duration_s=cfg.training.eval_duration_s).envs[0].scenario
    assert flown.simulation.duration_s == sc.simulation.duration_s and flown.spacecraft == sc.spacecraft
    short = cfg.model_copy(update={"training": cfg.training.model_copy(update={"eval_duration_s": 300.0})})
    man = run_training(short, tmp_path / "run", seed=0)
    assert man["num_timesteps"] == 2000 and np.isfinite(man["eval"]["final_err_deg"])


def test_ship_judges_the_runs_own_vehicle(tmp_path):
    """``ship --select paper`` flies the scenario the run trained for, not the paper's."""
    from attitude_rl.experiments.ship import runs_scenario, validation_spec

    data = yaml.safe_load(next(f for f in FLEET if "6u" in f.stem).read_text())
    data["simulation"]["duration_s"], data["faults"][0]["start_s"] = 600, 300  # short: a test
    file = tmp_path / "six-u-short.yaml"
    file.write_text(yaml.safe_dump(data))
    out = tmp_path / "run"
    res = runner.invoke(app, ["train", "--algo", "td3hd", "--config", _config(tmp_path, file), "--seed", "0",
                              "--out", str(out)])
    assert res.exit_code == 0, res.output
    sc, found = runs_scenario([out])
    assert found.resolve() == file.resolve() and sc.name == load_scenario(file).name
    assert validation_spec(found).scenarios == (str(found),)
    res = runner.invoke(app, ["ship", "--algo", "td3hd", str(out), "--policies", str(tmp_path / "pol")])
    assert res.exit_code == 0, res.output
    man = json.loads((tmp_path / "pol" / "td3hd.json").read_text())
    flown = run_closed_loop_batch([sc], make_any_controller(str(tmp_path / "pol" / "td3hd.npz"), [sc]))[0]
    assert man["paper_metrics"]["rms_post_deg"] == pytest.approx(summarize_run(flown, sc).rms_post_deg, rel=1e-12)
    assert "final" in man["checkpoint_rule"] and "checkpoint" not in man["seeds"][0]
    # --checkpoint validation: the run's checkpoint with the lowest validation mean, the run folder untouched
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file() and "tb" not in p.parts}
    res = runner.invoke(app, ["ship", "--algo", "td3hd", str(out), "--policies", str(tmp_path / "best"),
                              "--checkpoint", "validation", "--with-seeds"])
    assert res.exit_code == 0, res.output
    assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file() and "tb" not in p.parts} == before
    best = json.loads((tmp_path / "best" / "td3hd.json").read_text())
    rec = best["checkpoint"]
    assert [s["steps"] for s in rec["scores"]] == [500, 1000, 1500, 2000]  # every checkpoint of the run, scored
    assert rec["validation_rms_post_mean_deg"] == min(s["validation_rms_post_mean_deg"] for s in rec["scores"])
    assert f"checkpoint at {rec['steps']:,} steps" in res.output
    assert best["seeds"][0]["checkpoint"]["steps"] == rec["steps"]
    assert best["command"] == man["command"]  # the same training reproduces it
    pol = tmp_path / "best" / "td3hd.npz"
    assert (tmp_path / "best" / "seeds" / "td3hd-s0.npz").read_bytes() == pol.read_bytes()
    flown = run_closed_loop_batch([sc], make_any_controller(str(pol), [sc]))[0]
    assert best["paper_metrics"]["rms_post_deg"] == pytest.approx(summarize_run(flown, sc).rms_post_deg, rel=1e-12)
    if rec["steps"] != 2000:  # another policy than the final one
        assert pol.read_bytes() != (tmp_path / "pol" / "td3hd.npz").read_bytes()


def test_best_checkpoint_rule():
    """The lowest validation mean; a diverged checkpoint (None) only when every one diverged; ties to the later."""
    from attitude_rl.experiments.best_checkpoint import best_of

    score = lambda steps, v: {"steps": steps, "validation_rms_post_mean_deg": v}  # noqa: E731
    assert best_of([score(1, 0.5), score(2, 0.2), score(3, 0.3)])["steps"] == 2
    assert best_of([score(1, None), score(2, 9.0)])["steps"] == 2
    assert best_of([score(1, 0.2), score(2, 0.2)])["steps"] == 2
    assert best_of([score(1, None), score(2, None)])["steps"] == 2


def test_tune_writes_a_scenario_and_resumes(tmp_path):
    file = next(f for f in FLEET if "6u" in f.stem)
    out = tmp_path / "tuned.yaml"
    args = ["tune", "--scenario", str(file), "--out", str(out), "--cases", "2", "--check-cases", "2",
            "--duration-s", "700"]
    res = runner.invoke(app, args)
    assert res.exit_code == 0, res.output
    tuned = load_scenario(out)
    block = yaml.safe_load(out.read_text())["controller"]["pid"]
    assert set(block) == {"K_nm", "P_nms", "Ki", "integral_limit"}
    assert tuned.controller.pid.K_nm == block["K_nm"] and tuned.spacecraft == load_scenario(file).spacecraft
    assert "derived" in res.output and "tuned" in res.output
    rows = (tmp_path / "tuned.yaml.tune" / "tuning.csv").read_text()
    assert len(rows.splitlines()) == 1 + 15 * 2  # 15 candidates x 2 cases
    again = runner.invoke(app, args)  # resumed: nothing to fly again but the check
    assert again.exit_code == 0 and (tmp_path / "tuned.yaml.tune" / "tuning.csv").read_text() == rows
    other = runner.invoke(app, [*args[:-1], "800"])
    assert other.exit_code == 2 and "other settings" in other.output
    same = runner.invoke(app, ["tune", "--scenario", str(file), "--out", str(file)])
    assert same.exit_code == 2 and "same file" in same.output


def test_paper_for_another_vehicle(tmp_path):
    file = next(f for f in FLEET if "1u" in f.stem)
    res = runner.invoke(app, ["paper", "--scenario", str(file), "--quick", "--ensemble", "0", "--out",
                              str(tmp_path / "p")])
    assert res.exit_code == 0, res.output
    rows = (tmp_path / "p" / "metrics.csv").read_text().splitlines()
    assert len(rows) == 1 + 4 and load_scenario(file).name in res.output
    bad = runner.invoke(app, ["paper", "--scenario", str(file), "--controllers", "td3hd", "--out",
                              str(tmp_path / "q")])
    assert bad.exit_code == 2 and "--controllers td3hd" in bad.output


def test_allocation_flies_what_a_planar_set_can():
    """Two of four pyramid wheels left: the least-squares torque in their plane, no singular-matrix error."""
    sc = load_scenario(PAPER)
    alloc = Allocator(sc.wheels.gs_B, np.full(4, 1.0))
    active = np.array([True, True, False, False])
    Lr = np.array([[1e-3, -2e-3, 5e-4]])
    u = alloc(Lr, active[None])[0]
    assert np.all(u[2:] == 0)
    G = sc.wheels.gs_B[:2].T
    best, *_ = np.linalg.lstsq(G, -Lr[0], rcond=None)
    np.testing.assert_allclose(u[:2], best, rtol=1e-9, atol=1e-15)
    assert "[0, 1]" in span_deficit(sc.wheels.gs_B, active) and span_deficit(sc.wheels.gs_B, np.ones(4, bool)) is None


def test_pid_fdir_with_two_pyramid_wheels_failed_flies(tmp_path):
    data = yaml.safe_load(PAPER.read_text())
    data["faults"] = [{"wheel": 0, "kind": "unresponsive", "start_s": 100}, {"wheel": 1, "kind": "unresponsive",
                                                                             "start_s": 200}]
    data["simulation"]["duration_s"] = 400
    f = tmp_path / "two.yaml"
    f.write_text(yaml.safe_dump(data))
    for kind in ("pid-fdir", "pd-fdir", "pid-oracle"):
        res = runner.invoke(app, ["evaluate", "-c", kind, "-s", str(f)])
        assert res.exit_code == 0, res.output


def test_spacecraft_lighter_than_its_wheels_is_refused(tmp_path):
    data = yaml.safe_load(PAPER.read_text())
    data["wheels"]["js_kgm2"] = 0.2
    f = tmp_path / "light.yaml"
    f.write_text(yaml.safe_dump(data))
    res = runner.invoke(app, ["evaluate", "-c", "pd", "-s", str(f)])
    assert res.exit_code == 2
    assert "spacecraft.inertia_kgm2" in res.output and "wheels.js_kgm2" in res.output and "Traceback" not in res.output


@pytest.mark.slow
def test_evaluate_and_campaign_run_on_every_fleet_vehicle(tmp_path):
    """The commands on the fleet: ``evaluate -c pid-fdir`` on each vehicle's own case (cut short) and one campaign
    over all of them (Ray), no errors in its rows."""
    for f in FLEET:
        data = yaml.safe_load(f.read_text())
        data["simulation"]["duration_s"] = 1800
        short = tmp_path / f.name
        short.write_text(yaml.safe_dump(data))
        res = runner.invoke(app, ["evaluate", "-c", "pid-fdir", "-s", str(short)])
        assert res.exit_code == 0 and data["name"] in res.output, res.output
    res = runner.invoke(app, ["campaign", "--controllers", "pd-fdir,pid-fdir", "--runs", str(len(FLEET)),
                              "--duration-s", "600", "--out", str(tmp_path / "c"),
                              "--scenarios", ",".join(str(f) for f in FLEET)])
    assert res.exit_code == 0, res.output
    import csv

    rows = list(csv.DictReader((tmp_path / "c" / "campaign.csv").open()))
    assert len(rows) == 2 * len(FLEET) and not any(r["error"] for r in rows)
    assert {r["scenario"] for r in rows} == {load_scenario(f).name for f in FLEET}


def test_a_fault_that_loses_an_axis_is_said(tmp_path):
    f = tmp_path / "two.yaml"
    data = yaml.safe_load(PAPER.read_text())
    data["faults"] = [{"wheel": 0, "kind": "unresponsive", "start_s": 100},
                      {"wheel": 1, "kind": "stuck_torque", "torque_nm": 1e-4, "start_s": 200}]
    data["simulation"]["duration_s"] = 300
    f.write_text(yaml.safe_dump(data))
    res = runner.invoke(app, ["evaluate", "-c", "pd-fdir", "-s", str(f)])
    assert res.exit_code == 0
    assert "faults.1, wheel 1" in res.output and "[2, 3]" in res.output and "plane" in res.output
