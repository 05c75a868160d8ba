"""Scenario validation: every kind of bad file gets a message naming the file and the key; CLI exits 2."""

import copy
import subprocess
import sys

import numpy as np
import pytest
import yaml
from conftest import PAPER
from typer.testing import CliRunner

from attitude_rl.cli import app
from attitude_rl.config import ScenarioError, load_scenario

BASE = yaml.safe_load(PAPER.read_text())

BAD = {
    # name: (mutation, key the message must name, words it must contain)
    "unknown-key": (lambda d: d["wheels"].update(jss_kgm2=1.0), "wheels.jss_kgm2", "allowed keys here"),
    "unknown-top-key": (lambda d: d.update(foo=1), "foo", "spacecraft"),
    "inertia-not-symmetric": (lambda d: d["spacecraft"].update(inertia_kgm2=[[0.3, 0.1, 0], [0, 0.28, 0],
                                                                             [0, 0, 0.18]]),
                              "spacecraft.inertia_kgm2", "symmetric"),
    "inertia-not-pd": (lambda d: d["spacecraft"].update(inertia_kgm2=[[0.3, 0, 0], [0, -0.28, 0], [0, 0, 0.18]]),
                       "spacecraft.inertia_kgm2", "positive definite"),
    "zero-axis": (lambda d: d["wheels"].update(spin_axes=[[1, 0, 0], [0, 1, 0], [0, 0, 0]]), "wheels.spin_axes",
                  "unit vector"),
    "non-unit-axis": (lambda d: d["wheels"].update(spin_axes=[[1, 0, 0], [0, 1, 0], [0, 0.6, 0.6]]),
                      "wheels.spin_axes", "unit vector"),
    "js-not-positive": (lambda d: d["wheels"].update(js_kgm2=0.0), "wheels.js_kgm2", "greater than 0"),
    "dt-above-control-period": (lambda d: d["simulation"].update(dt_s=2.0), "simulation", "control_period_s"),
    "fault-on-missing-wheel": (lambda d: d.update(faults=[{"wheel": 4, "kind": "unresponsive", "start_s": 1}]),
                               "faults.0.wheel", "does not exist"),
    "unknown-fault-kind": (lambda d: d.update(faults=[{"wheel": 0, "kind": "exploded", "start_s": 1}]),
                           "faults.0.kind", "'unresponsive'"),
    "wheels-do-not-span": (lambda d: d["wheels"].update(backup=[0, 1]), "wheels", "span 3 axes"),
    "coplanar-wheels": (lambda d: d["wheels"].update(spin_axes=[[1, 0, 0], [0, 1, 0], [0.6, 0.8, 0]],
                                                     initial_speed_rpm=[0, 0, 0]), "wheels", "span 3 axes"),
    "unknown-controller": (lambda d: d["controller"].update(kind="lqr"), "controller.kind", "'pd-fdir'"),
    "degraded-without-factor": (lambda d: d.update(faults=[{"wheel": 0, "kind": "degraded", "start_s": 1}]),
                                "faults.0", "factor"),
    "nan-value": (lambda d: d["initial"].update(omega_BN_B_rads=[float("nan"), 0, 0]), "initial.omega_BN_B_rads",
                  "finite"),
}


@pytest.mark.parametrize("name", list(BAD))
def test_bad_scenario_message(tmp_path, name):
    mutate, key, words = BAD[name]
    data = copy.deepcopy(BASE)
    mutate(data)
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ScenarioError) as exc:
        load_scenario(path)
    msg = str(exc.value)
    assert str(path) in msg
    assert f"{key}:" in msg or f"{key}." in msg
    assert words in msg


def test_paper_scenario_is_valid():
    sc = load_scenario(PAPER)
    assert sc.wheels.n_wheels == 4 and sc.faults[0].kind == "unresponsive"


def test_hr16_preset_fills_wheel_keys(tmp_path):
    data = copy.deepcopy(BASE)
    data["wheels"] = {"preset": "honeywell-hr16-50", "max_torque_nm": 0.1}
    path = tmp_path / "hr16.yaml"
    path.write_text(yaml.safe_dump(data))
    w = load_scenario(path).wheels
    assert w.max_speed_rpm == 6000 and w.max_torque_nm == 0.1 and w.min_torque_nm == 1e-5
    assert w.js_kgm2 == pytest.approx(50.0 / (6000 * 2 * 3.141592653589793 / 60))


def test_missing_file_and_bad_yaml(tmp_path):
    with pytest.raises(ScenarioError, match="cannot read"):
        load_scenario(tmp_path / "nope.yaml")
    p = tmp_path / "broken.yaml"
    p.write_text("name: [unclosed\n")
    with pytest.raises(ScenarioError, match="not valid YAML"):
        load_scenario(p)


def test_cli_exit_code_2_without_traceback(tmp_path):
    data = copy.deepcopy(BASE)
    data["wheels"]["js_kgm2"] = -1.0
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    proc = subprocess.run([sys.executable, "-m", "attitude_rl.cli", "simulate", str(path)], capture_output=True,
                          text=True)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr + proc.stdout
    assert "wheels.js_kgm2" in proc.stderr and str(path) in proc.stderr.replace("\n", "")


def test_cli_unknown_controller_option_exits_2(paper):
    res = CliRunner().invoke(app, ["simulate", str(PAPER), "--controller", "lqr"])
    assert res.exit_code == 2


SCENARIOS = sorted((PAPER.parent).glob("*.yaml"))


@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_every_shipped_scenario_validates_and_runs(path):
    from conftest import with_updates

    from attitude_rl.experiments.simulate import run_closed_loop

    sc = load_scenario(path)
    short = with_updates(sc, simulation={"duration_s": 60})
    traj = run_closed_loop(short, "pd-fdir")
    assert traj.t_s[-1] == 60 and np.all(np.isfinite(traj.err_deg))


def test_harder_scenarios_exist():
    names = {p.stem for p in SCENARIOS}
    assert {"fault-mid-slew-30", "fault-mid-slew-90", "rw1-fault", "rw2-fault", "rw3-fault", "rw0-degraded-50",
            "rw0-stuck-torque", "disturbances-x3"} <= names
