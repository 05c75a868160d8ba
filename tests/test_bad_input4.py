"""Bad input, round 4: diverging plants in every command, spacecraft lighter than their wheels, wheel sets that lose
an axis, results computed from other inputs, outputs equal to inputs, unbounded config reads, the same file twice,
false alarms, partial preset overrides."""

import csv
import json
import shutil
import time

import pytest
import yaml
from conftest import PAPER, ROOT
from typer.testing import CliRunner

from attitude_rl.cli import app
from attitude_rl.config import load_scenario

runner = CliRunner()


def _run(args):
    return runner.invoke(app, [str(a) for a in args])


def _scenario(tmp_path, name="s", **update) -> str:
    d = yaml.safe_load(PAPER.read_text())
    d["simulation"] = {**d["simulation"], "duration_s": 400}
    d["faults"] = [{"wheel": 0, "kind": "unresponsive", "start_s": 200}]
    for k, v in update.items():
        d[k] = {**d[k], **v} if isinstance(d.get(k), dict) and isinstance(v, dict) else v
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(d))
    return str(path)


def _config(tmp_path, scenario, name="c", **env) -> str:
    raw = yaml.safe_load((ROOT / "configs/direct/td3.yaml").read_text())
    raw["scenario"] = scenario
    raw["env"].update(env)
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(raw))
    return str(path)


def _clean(res, code=2):
    assert res.exit_code == code, res.output
    if code != 0:  # a refusal is a message; a run's output may hold Ray's own log lines
        assert "Traceback" not in res.output


def test_a_diverging_plant_is_a_clear_error_in_check_task_train_and_evaluate(tmp_path):
    """HR16 wheels on the paper's 0.3 kg m^2 spacecraft: the truth model diverges in the first second."""
    sc = _scenario(tmp_path, wheels={"preset": "honeywell-hr16-50", "js_kgm2": None, "max_speed_rpm": None,
                                     "max_torque_nm": None, "min_torque_nm": None, "friction": None})
    raw = yaml.safe_load(open(sc))
    for k in ("js_kgm2", "max_speed_rpm", "max_torque_nm", "min_torque_nm", "friction"):
        raw["wheels"].pop(k)
    open(sc, "w").write(yaml.safe_dump(raw))
    for args in (["check-task", "--config", sc, "--episodes", "2"],
                 ["train", "--algo", "td3", "--config", _config(tmp_path, sc), "--steps", "64", "--out",
                  tmp_path / "run"]):
        res = _run(args)
        _clean(res)
        assert "diverged" in res.output and "t = " in res.output
    res = _run(["evaluate", "-c", "pid-fdir", "-s", sc])  # its closed loop may hold together: then it reports
    assert res.exit_code in (0, 2) and "Traceback" not in res.output


def test_a_spacecraft_lighter_than_its_wheels_is_refused_at_load(tmp_path):
    for update in ({"wheels": {"js_kgm2": 0.2}}, {"spacecraft": {"inertia_kgm2": [[1e-6, 0, 0], [0, 1e-6, 0],
                                                                                  [0, 0, 1e-6]]}}):
        res = _run(["evaluate", "-c", "pd", "-s", _scenario(tmp_path, **update)])
        _clean(res)
        assert "spacecraft.inertia_kgm2" in res.output and "wheels.js_kgm2" in res.output


def test_wheel_sets_that_lose_an_axis_run_or_say_which_wheels(tmp_path):
    """Three orthogonal wheels (a fault leaves a plane), a nearly planar set, HR16 with three wheels: check-task runs
    (no bare linear-algebra error); evaluate flies pid-fdir with two of four wheels failed and says so."""
    ortho = _scenario(tmp_path, "ortho", wheels={"spin_axes": [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
                                                  "initial_speed_rpm": [0, 0, 0]})
    res = _run(["check-task", "--config", _config(tmp_path, ortho), "--episodes", "4"])
    assert res.exit_code in (0, 2) and "singular" not in res.output and "Traceback" not in res.output, res.output
    two = _scenario(tmp_path, "two", faults=[{"wheel": 0, "kind": "unresponsive", "start_s": 100},
                                            {"wheel": 2, "kind": "unresponsive", "start_s": 200}])
    for kind in ("pid-fdir", "pd-fdir", "pid-oracle"):
        res = _run(["evaluate", "-c", kind, "-s", two])
        _clean(res, 0)
        assert "[1, 3]" in res.output and "not three" in res.output


def test_a_campaign_computed_from_other_scenario_contents_is_refused(tmp_path):
    sc = _scenario(tmp_path)
    out = tmp_path / "camp"
    args = ["campaign", "--controllers", "pd", "--runs", "2", "--scenarios", sc, "--out", out, "--duration-s", "300"]
    _clean(_run(args), 0)
    first = (out / "campaign.csv").read_bytes()
    rows = list(csv.DictReader((out / "campaign.csv").open()))  # the rows carry the FDIR's false alarms
    assert all(r["false_alarms"] == "0" for r in rows) and json.loads((out / "campaign.json").read_text())["inputs"]
    raw = yaml.safe_load(open(sc))
    raw["disturbances"]["constant_torque_nm"] = [2e-5, 0, 0]
    open(sc, "w").write(yaml.safe_dump(raw))
    res = _run(args)
    _clean(res)
    assert "other file contents" in res.output and sc in res.output
    assert (out / "campaign.csv").read_bytes() == first


@pytest.mark.slow
def test_train_resume_with_an_edited_config_is_refused(tmp_path):
    sc = _scenario(tmp_path)
    cfg = _config(tmp_path, sc)
    raw = yaml.safe_load(open(cfg))
    raw["training"].update(checkpoint_every=32, eval_every=100000, eval_duration_s=300)
    raw["hyperparameters"].update(learning_starts=32, buffer_size=1000)
    raw["n_envs"] = 2
    raw["policy"] = {"actor": [8], "critic": [8, 8]}
    open(cfg, "w").write(yaml.safe_dump(raw))
    out = tmp_path / "run"
    _clean(_run(["train", "--algo", "td3", "--config", cfg, "--steps", "64", "--out", out]), 0)
    raw["hyperparameters"]["learning_rate"] = 1e-2
    open(cfg, "w").write(yaml.safe_dump(raw))
    res = _run(["train", "--algo", "td3", "--config", cfg, "--steps", "128", "--out", out, "--resume"])
    _clean(res)
    assert "config.hyperparameters" in res.output and "other inputs" in res.output


def test_export_refuses_outputs_equal_to_its_inputs_or_each_other(tmp_path):
    src = tmp_path / "td3.zip"
    shutil.copy(ROOT / "policies" / "td3.zip", src)
    shutil.copy(ROOT / "policies" / "td3.json", tmp_path / "td3.json")
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    for extra in (["--out", tmp_path / "p.npz", "--onnx", tmp_path / "p.npz"], ["--onnx", tmp_path / "td3.json"],
                  ["--onnx", src], ["--out", src], ["--out", tmp_path / "td3.json"]):
        res = _run(["export", src, *extra])
        _clean(res)
        assert "same file" in res.output or "NAME.npz" in res.output, res.output
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before


def test_check_task_reads_configs_through_the_bounded_loader(tmp_path):
    big = tmp_path / "big.yaml"
    big.write_text("algo: td3\n" + "# padding\n" * 6_000_000)
    t0 = time.perf_counter()
    res = _run(["check-task", "--config", big])
    _clean(res)
    assert time.perf_counter() - t0 < 10 and "bytes" in res.output


def test_the_same_file_twice_and_seeds_never_flown_are_refused(tmp_path):
    sc = _scenario(tmp_path)
    link = tmp_path / "link.yaml"
    link.symlink_to(sc)
    res = _run(["campaign", "--controllers", "pd", "--runs", "4", "--scenarios", f"{sc},{link}", "--out",
                tmp_path / "c"])
    _clean(res)
    assert "same file" in res.output
    res = _run(["campaign", "--controllers", "pd", "--runs", "1", "--seeds", "0,1,2", "--scenarios", sc, "--out",
                tmp_path / "d"])
    _clean(res)
    assert "--runs 1" in res.output and "never be flown" in res.output
    pol = ROOT / "policies" / "direct" / "td3hd.npz"
    res = _run(["check-task", "--config", ROOT / "configs/direct/td3hd.yaml", "--episodes", "1", "--policy", pol,
                "--policy", f"{pol.parent}/./{pol.name}"])
    _clean(res)
    assert "same file" in res.output


def test_a_declaration_before_the_fault_is_a_false_alarm(tmp_path):
    from attitude_rl.analysis.metrics import summarize
    from attitude_rl.experiments.simulate import run_closed_loop

    sc = load_scenario(_scenario(tmp_path))
    tr = run_closed_loop(sc, "pd-fdir")
    tr.events = [{"wheel": 1, "t_s": 94.0, "backup": None}, *tr.events]
    s = summarize(tr)
    assert s.false_alarms == 1 and s.first_false_alarm_s == 94.0
    assert s.detection_delay_s is None or s.detection_delay_s >= 0


def test_a_partial_friction_override_keeps_the_presets_other_term(tmp_path):
    sc = load_scenario(_scenario(tmp_path, wheels={"preset": "honeywell-hr16-50", "friction": {"viscous_nms": 1e-6}},
                                 spacecraft={"inertia_kgm2": [[900, 0, 0], [0, 800, 0], [0, 0, 600]]}))
    assert sc.wheels.friction.coulomb_nm == 5e-4 and sc.wheels.friction.viscous_nms == 1e-6

