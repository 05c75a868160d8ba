"""The shipped policies, `attitude-rl paper` and `attitude-rl evaluate` end to end."""

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import ROOT
from typer.testing import CliRunner

from attitude_rl.cli import app
from attitude_rl.config import load_scenario
from attitude_rl.config.train import load_train_config
from attitude_rl.experiments.evaluate import FLIGHT, LEARNED, SHIPPED, evaluate, policy_file, summarize_run
from attitude_rl.experiments.paper import available_controllers
from attitude_rl.experiments.ship import SELECTIONS
from attitude_rl.policy.compiled import file_sha256

PAPER = ROOT / "scenarios" / "paper.yaml"
SIM_COLUMNS = (["t_s", "sigma_BR_1", "sigma_BR_2", "sigma_BR_3", "omega_BR_1", "omega_BR_2", "omega_BR_3", "err_deg"]
               + [f"{p}_{i}" for p in ("u_cmd", "u_app", "Omega") for i in range(4)])


def _resolved_env(cfg: dict, scenario: Path) -> dict:
    from attitude_rl.config.train import TrainConfig
    from attitude_rl.experiments.task_check import train_config_scenario

    c = TrainConfig.model_validate({**cfg, "scenario": str(ROOT / "scenarios" / Path(*scenario.parts[-2:]))
                                    if scenario.parent.name == "mtb" else str(ROOT / "scenarios" / scenario.name)})
    return {k: v for k, v in train_config_scenario(c).env.model_dump().items() if k != "in_reference_units"}


def _duration(scenario: Path) -> float:
    sub = Path(*scenario.parts[-2:]) if scenario.parent.name == "mtb" else Path(scenario.name)
    return load_scenario(ROOT / "scenarios" / sub).simulation.duration_s


@pytest.mark.parametrize("name", [n for n in SHIPPED if policy_file(n).exists() or n in (*LEARNED, *FLIGHT)])
def test_shipped_policy_and_manifest(name):
    path = policy_file(name)
    assert path.exists() and path.suffix == ".npz", f"{path} is not shipped"
    assert path.stat().st_size < 5_000_000
    man = json.loads(path.with_suffix(".json").read_text())
    algo = man["algo"]
    assert man["policy_file"]["sha256"] == file_sha256(path)
    # its config and scenario by content and by a name relative to the package
    import hashlib

    from attitude_rl.policy.manifest import config_sha256
    from attitude_rl.resources import SCENARIO_DIR, locate

    assert man["config_sha256"] == config_sha256(man["config"])
    assert not Path(man["config"]["scenario"]).is_absolute() and man["config"]["scenario"].startswith("scenarios/")
    scenario_file = locate(man["config"]["scenario"], SCENARIO_DIR)
    assert man["scenario_sha256"] == hashlib.sha256(scenario_file.read_bytes()).hexdigest()
    assert man["command"].startswith(f"attitude-rl train --algo {algo} --seed {man['seed']}")
    # the listed command used the committed config, unchanged since (the scenario path was resolved on the
    # training machine)
    from attitude_rl.config.train import TrainConfig

    cfg = TrainConfig.model_validate(man["config"]).model_dump()  # keys added since take their defaults
    config_file = man.get("config_file") or ""  # the config it was trained from, relative to configs/ where shipped
    rel = config_file[config_file.rindex("configs/"):] if "configs/" in config_file else None
    committed = load_train_config(ROOT / (rel or f"configs/{FLIGHT.get(name, name)}.yaml")).model_dump()
    trained_on, committed_on = Path(cfg.pop("scenario")), Path(committed.pop("scenario"))
    assert trained_on.parts[-2:] == committed_on.parts[-2:] and trained_on.name.startswith("paper")
    # the same task on the paper vehicle, bit for bit: the env as the task resolves it (a committed config may say
    # its numbers are paper-vehicle units, which on the paper vehicle are the numbers), the evaluation's horizon
    # (None: the scenario's own)
    for c in (cfg, committed):
        c["env"] = _resolved_env(c, committed_on)
        c["training"]["eval_duration_s"] = c["training"]["eval_duration_s"] or _duration(committed_on)
    assert cfg == committed
    # a batched run (n_envs episodes per step) stops at the last whole batched step within its step count
    steps, n_envs = man["config"]["training"]["steps"], man["config"].get("n_envs", 1)
    assert man["steps"] == steps and man["num_timesteps"] == steps - steps % n_envs
    assert man["wall_time_s"] > 0 and {"torch", "stable_baselines3", "numpy", "python"} <= set(man["versions"])
    seeds = man["seeds"]
    assert len({s["seed"] for s in seeds}) >= 3  # three seeds each
    assert man["seed"] in {s["seed"] for s in seeds}
    shipped = next(s for s in seeds if s["seed"] == man["seed"])
    if man["selection"].startswith("highest success rate"):  # the validation rule (its wording names the cases)
        # ship chose the seed with the highest success on the tuning cases, ties by the RMS over the common ones
        score = [(-s["validation"]["success_rate"], s["validation"]["rms_post_mean_deg_solved_by_every_seed"])
                 for s in seeds]
        assert (-shipped["validation"]["success_rate"],
                shipped["validation"]["rms_post_mean_deg_solved_by_every_seed"]) == min(score)
    else:
        # ship chose the seed with the lowest post-fault RMS (as measured then); its entry now holds the metrics of
        # the exported file, flown by the deterministic path
        assert man["selection"].startswith("lowest rms_post_deg")  # the paper rule
        at_selection = [s.get("metrics_at_selection", s["metrics"])["rms_post_deg"] for s in seeds]
        assert shipped.get("metrics_at_selection", shipped["metrics"])["rms_post_deg"] == min(at_selection)
    assert shipped["metrics"] == man["paper_metrics"]


@pytest.mark.parametrize("name", ["td3hd", "td3hd-flight"])
def test_shipped_td3hd_reproduces_its_manifest_metrics(name):
    """Flying the shipped file on the paper scenario gives exactly the metrics its manifest lists."""
    man = json.loads(policy_file(name).with_suffix(".json").read_text())
    sc = load_scenario(PAPER)
    got = summarize_run(evaluate(name, sc), sc).as_dict()
    for k in ("rms_pre_deg", "rms_post_deg", "max_post_deg", "effort_nms"):
        assert got[k] == man["paper_metrics"][k], k  # exactly: the deterministic path, on any x86-64 CPU


def test_every_flight_seed_points_no_worse_than_pid_fdir_after_the_paper_fault():
    """Each flight-mode seed's paper-case post-fault RMS (its manifest entry, flown by the deterministic
    path when shipped) is at or below ``pid-fdir``'s, flown now; and its effort is within 2x and its torque total
    variation within 2.5x ``pid-fdir``'s (the seeds: 1.19-1.28x and 1.72-2.44x, docs/policies.md)."""
    man = json.loads(policy_file("td3hd-flight").with_suffix(".json").read_text())
    sc = load_scenario(PAPER)
    pid = summarize_run(evaluate("pid-fdir", sc), sc)
    assert len(man["seeds"]) >= 3
    for s in man["seeds"]:
        m = s["metrics"]
        assert m["rms_post_deg"] <= pid.rms_post_deg, s["seed"]
        assert m["effort_nms"] <= 2 * pid.effort_nms and m["torque_tv_nm_per_s"] <= 2.5 * pid.torque_tv_nm_per_s


def test_paper_quick_writes_table_figures_metrics_and_report(tmp_path):
    out = tmp_path / "paper"
    res = CliRunner().invoke(app, ["paper", "--quick", "--ensemble", "3", "--out", str(out)], env={"COLUMNS": "40"})
    assert res.exit_code == 0, res.output
    assert "ensemble of 3 variations" in res.output
    names, _ = available_controllers()  # the paper's order: pd and the direct learners first
    assert {"pd", "pd-fdir", "pid-fdir", *LEARNED, *FLIGHT} <= set(names)
    for n in names:
        assert n in res.output
        for fig in ("error_metrics", "torque_history"):
            assert (out / f"{n}_{fig}.png").stat().st_size > 10_000
    assert (out / "comparison_error_angle.png").stat().st_size > 10_000
    with (out / "metrics.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert [r["controller"] for r in rows] == names
    assert {"rms_pre_deg", "rms_post_deg", "settle_post_s", "steady_state_deg", "effort_nms",
            "peak_wheel_speed_rpm", "saturated_fraction", "seeds_rms_post_mean_deg", "n_seeds"} <= set(rows[0])
    for r in rows:
        assert math.isfinite(float(r["rms_post_deg"]))
        assert (r["n_seeds"] == "") == (r["controller"] in ("pd", "pd-fdir", "pid-fdir"))
    doc = json.loads((out / "metrics.json").read_text())
    assert doc["quick"] is True and len(doc["controllers"]) == len(names)
    html = (out / "report.html").read_text()
    assert html.count("data:image/png;base64,") == 2 * len(names) + 1
    assert "Ensemble: 3 variations of the paper case" in html
    with (out / "ensemble.csv").open() as fh:
        ens = list(csv.DictReader(fh))
    assert {r["controller"] for r in ens} == set(names) and all(r["n"] == "3" for r in ens)
    rms = {r["controller"]: r for r in ens if r["metric"] == "rms_post_deg"}
    for r in rms.values():
        assert float(r["ci_low"]) <= float(r["mean"]) <= float(r["ci_high"])
    assert len(doc["ensemble"]) == len(ens)
    with (out / "ensemble_paired.csv").open() as fh:
        pairs = list(csv.DictReader(fh))
    assert {r["controller"] for r in pairs} == set(names) - {"pid-fdir"}
    assert all(r["reference"] == "pid-fdir" and int(r["n_lower"]) + int(r["n_higher"]) <= int(r["n_paired"]) <= 3
               for r in pairs)
    for r in pairs:  # the paired difference is the difference of the two ensembles' members, so of their means
        a, b = (next(e for e in ens if e["controller"] == c and e["metric"] == r["metric"])
                for c in (r["controller"], "pid-fdir"))
        if r["n_paired"] == a["n_finite"] == b["n_finite"] == "3":
            assert float(r["mean_diff"]) == pytest.approx(float(a["mean"]) - float(b["mean"]), rel=1e-9, abs=1e-15)
    assert "member by member against pid-fdir" in html and "member by member against" in res.output
    assert len(doc["ensemble_paired"]) == len(pairs)
    assert "paper-rw0-fault" in html and "&quot;seeds&quot;" in html and "src=\"http" not in html


def _other_plant(tmp_path):
    """Other inertia (with products), gains and fault than the training scenario."""
    data = yaml.safe_load(PAPER.read_text())
    data["spacecraft"]["inertia_kgm2"] = [[0.40, 0.01, 0.0], [0.01, 0.33, 0.0], [0.0, 0.0, 0.22]]
    data["controller"].update(K_nm=0.015, P_nms=0.06)
    data["faults"] = [{"wheel": 2, "kind": "degraded", "factor": 0.3, "start_s": 150.0}]
    data["simulation"]["duration_s"] = 400.0
    path = tmp_path / "other.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.mark.parametrize("controller", [*LEARNED, "pd-fdir"])
def test_evaluate_any_controller_on_another_plant(tmp_path, controller):
    out_csv = tmp_path / "run.csv"
    res = CliRunner().invoke(app, ["evaluate", "--controller", controller, "--scenario", str(_other_plant(tmp_path)),
                                   "--csv", str(out_csv), "--plot", str(tmp_path / "run.png")],
                             env={"COLUMNS": "200"})
    assert res.exit_code == 0, res.output
    assert "RMS post" in res.output and controller in res.output
    with out_csv.open() as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == SIM_COLUMNS and len(rows) == 402
    err = np.array([float(r[7]) for r in rows[1:]])
    assert np.all(np.isfinite(err))


@pytest.mark.parametrize("columns", ["40", "300"])
def test_evaluate_policy_file_path_and_bad_names(tmp_path, columns):
    env = {"COLUMNS": columns}
    res = CliRunner().invoke(app, ["evaluate", "-c", str(policy_file("td3")), "-s", str(_other_plant(tmp_path))],
                             env=env)
    assert res.exit_code == 0, res.output
    assert "effort (N m s)" in res.output  # the same columns as paper
    res = CliRunner().invoke(app, ["evaluate", "-c", "lqr", "-s", str(PAPER)], env=env)
    assert res.exit_code == 2 and "allowed" in res.output
    res = CliRunner().invoke(app, ["evaluate", "-c", str(tmp_path / "none.npz"), "-s", str(PAPER)], env=env)
    assert res.exit_code == 2 and f"{tmp_path / 'none.npz'}: no such policy file" in res.output


def test_ship_picks_the_best_seed_and_records_every_seed(tmp_path):
    from attitude_rl.config.train import TrainConfig
    from attitude_rl.experiments.ship import ship
    from attitude_rl.experiments.train import run_training

    cfg = TrainConfig(algo="td3", scenario=str(PAPER), env={"action_mode": "residual"},
                      hyperparameters={"learning_starts": 100, "buffer_size": 1000, "batch_size": 32},
                      policy={"actor": [16], "critic": [16, 16]},
                      training={"steps": 200, "checkpoint_every": 100, "eval_every": 1000, "eval_duration_s": 20})
    runs = []
    for seed in (0, 1):
        run_training(cfg, tmp_path / f"s{seed}", seed=seed, progress=False)
        runs.append(tmp_path / f"s{seed}")
    sc = load_scenario(PAPER)
    sc = sc.model_copy(update={"faults": [sc.faults[0].model_copy(update={"start_s": 50.0})],
                               "simulation": sc.simulation.model_copy(update={"duration_s": 150.0})})
    run_man = json.loads((runs[0] / "manifest.json").read_text())  # where it was trained (torch is not portable)
    assert run_man["machine"]["cpu"] and run_man["machine"]["logical_cpus"] >= 1
    man = ship("td3", runs, sc, policies=tmp_path / "policies")
    rms = [s["metrics"]["rms_post_deg"] for s in man["seeds"]]
    assert [s["seed"] for s in man["seeds"]] == [0, 1] and man["seed"] == int(np.argmin(rms))
    assert man["paper_metrics"]["rms_post_deg"] == min(rms)
    assert (tmp_path / "policies" / "td3.zip").read_bytes() == (runs[man["seed"]] / "model.zip").read_bytes()
    assert (tmp_path / "policies" / "td3.npz").read_bytes() == (runs[man["seed"]] / "policy.npz").read_bytes()
    assert man["policy_file"]["sha256"] == file_sha256(tmp_path / "policies" / "td3.npz")
    with pytest.raises(ValueError, match="not td3hd"):
        ship("td3hd", runs, sc, policies=tmp_path / "policies")
    # on the tuning cases instead (4 of them here): every seed's summary recorded, the rule's pick shipped
    man = ship("td3", runs, sc, policies=tmp_path / "validation", selection="validation", validation_runs=4)
    assert man["selection"] == SELECTIONS["validation"]
    v = [s["validation"] for s in man["seeds"]]
    assert all(x["cases"] == 4 for x in v)
    assert man["seed"] == min((0, 1), key=lambda i: (-v[i]["success_rate"],
                                                     v[i]["rms_post_mean_deg_solved_by_every_seed"] or 0.0))
    with pytest.raises(ValueError, match="allowed: paper, validation"):
        ship("td3", runs, sc, policies=tmp_path / "validation", selection="best")


def test_validation_selection_ranks_success_first_then_the_rms_of_the_common_cases():
    from attitude_rl.experiments.ship import select_on_validation

    def rows(success, rms):
        return [{"case": k, "success": ok, "rms_post_deg": r, "effort_nms": 0.1, "torque_tv_nm_per_s": 1e-5}
                for k, (ok, r) in enumerate(zip(success, rms, strict=True))]

    a = rows([True, True, False], [0.1, 0.1, 9.0])  # solves 2 of 3, best RMS
    b = rows([True, True, True], [0.3, 0.3, 0.3])  # solves all: wins on success
    c = rows([True, True, True], [0.2, 0.2, 5.0])  # as b, lower RMS on the cases every seed solves: wins the tie
    assert select_on_validation([a, b])[0] == 1
    best, summary = select_on_validation([a, b, c])
    assert best == 2 and summary[2]["cases_solved_by_every_seed"] == 2
    assert summary[2]["rms_post_mean_deg_solved_by_every_seed"] == pytest.approx(0.2)
    assert summary[0]["success_rate"] == pytest.approx(2 / 3)
    diverged = [*b[:2], {"case": 2, "success": False, "error": "simulation diverged at t = 3.0 s"}]  # no metrics
    best, summary = select_on_validation([diverged, c])
    assert best == 1 and summary[0]["diverged"] == 1 and summary[0]["effort_mean_nms"] == pytest.approx(0.1)


@pytest.mark.parametrize("controller", ["pid-fdir", "td3hd"])
def test_ensemble_flown_in_batches_gives_the_same_metrics(monkeypatch, controller):
    """A large ensemble is flown batch after batch (memory of one batch, whatever --ensemble is): the paper case's
    metrics and every member's are those of one batch of all, bit for bit."""
    import attitude_rl.experiments.paper as paper_mod
    from attitude_rl.experiments.ensemble import EnsembleSpec, ensemble_scenarios

    sc = paper_mod.paper_scenario(quick=True)
    scs = [sc, *ensemble_scenarios(sc, EnsembleSpec(size=4))]
    _, tr_all, s_all, m_all, _ = paper_mod._run_one((controller, scs, None))
    monkeypatch.setattr(paper_mod, "MEMBERS_PER_BATCH", 2)
    _, tr_parts, s_parts, m_parts, _ = paper_mod._run_one((controller, scs, None))
    assert s_parts == s_all and np.array_equal(tr_parts.err_deg, tr_all.err_deg)
    assert m_parts.keys() == m_all.keys() and all(np.array_equal(m_parts[k], m_all[k], equal_nan=True)
                                                   for k in m_all)
