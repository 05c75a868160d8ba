"""Scenario validation: every kind of bad file gets a message naming the file and the key; CLI exits 2."""

import copy
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import PAPER, ROOT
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
    "too-many-wheels": (lambda d: d["wheels"].update(spin_axes=[[float(i % 3 == k) for k in range(3)]
                                                                for i in range(9)],
                                                     initial_speed_rpm=[0] * 9), "wheels.spin_axes", "at most 6"),
    "same-time-retargets": (lambda d: d.update(target={"sigma_RN": [0, 0, 0], "schedule": [
        {"t_s": 100, "sigma_RN": [0.1, 0, 0]}, {"t_s": 100, "sigma_RN": [0, 0.1, 0]}]}), "target", "t_s = 100"),
    "too-many-retargets": (lambda d: d.update(target={"sigma_RN": [0, 0, 0], "schedule": [
        {"t_s": t, "sigma_RN": [0.1, 0, 0]} for t in range(2000)]}), "target.schedule", "at most 1000"),
    "unknown-controller": (lambda d: d["controller"].update(kind="lqr"), "controller.kind", "'pd-fdir'"),
    "degraded-without-factor": (lambda d: d.update(faults=[{"wheel": 0, "kind": "degraded", "start_s": 1}]),
                                "faults.0", "factor"),
    "nan-value": (lambda d: d["initial"].update(omega_BN_B_rads=[float("nan"), 0, 0]), "initial.omega_BN_B_rads",
                  "finite"),
    # a value of another kind, which pydantic would convert without a word (wheel true -> 1, '3000' -> 3000.0)
    "boolean-wheel": (lambda d: d.update(faults=[{"wheel": True, "kind": "unresponsive", "start_s": 1}]),
                      "faults.0.wheel", "a number expected, got a boolean (true)"),
    "quoted-number": (lambda d: d.update(faults=[{"wheel": 0, "kind": "unresponsive", "start_s": "3000"}]),
                      "faults.0.start_s", "without quotes"),
    "boolean-in-vector": (lambda d: d["initial"].update(sigma_BN=[0.1, False, 0.0]), "initial.sigma_BN",
                          "got a boolean (false)"),
    "number-for-switch": (lambda d: d["disturbances"].update(gravity_gradient=1), "disturbances.gravity_gradient",
                          "a boolean expected, got a number"),
    "boolean-fault-kind": (lambda d: d.update(faults=[{"wheel": 0, "kind": True, "start_s": 1}]), "faults.0.kind",
                           "allowed values: 'unresponsive'"),
    "text-for-switch": (lambda d: d["disturbances"].update(gravity_gradient="yes please"),
                        "disturbances.gravity_gradient", "a boolean expected, got text"),
    "wheel-starts-over-its-limit": (lambda d: d["wheels"].update(initial_speed_rpm=[9000, 0, 0, 0]), "wheels",
                                    "beyond max_speed_rpm"),
    "negative-seed": (lambda d: d.update(sensors={"star_tracker_noise_arcsec": 10.0, "seed": -5}), "sensors.seed",
                      "greater than or equal to 0"),
    # runs that cannot finish or fit in memory: refused before anything runs
    "shorter-than-a-control-step": (lambda d: d["simulation"].update(duration_s=0.5), "simulation",
                                    "at least control_period_s"),
    "absurd-dt": (lambda d: d["simulation"].update(dt_s=1e-12), "simulation", "dt_s"),
    "absurd-duration": (lambda d: d["simulation"].update(duration_s=1e12), "simulation", "duration_s"),
    "absurd-log-rows": (lambda d: d["simulation"].update(duration_s=1e7, dt_s=1.0, log_period_s=1.0),
                        "simulation", "log_period_s"),
    # two faults on one wheel at once would act in list order: refused (consecutive ones are fine)
    "overlapping-faults": (lambda d: d.update(faults=[{"wheel": 0, "kind": "unresponsive", "start_s": 100},
                                                      {"wheel": 0, "kind": "degraded", "factor": 0.5,
                                                       "start_s": 200}]), "faults.1", "overlaps faults.0"),
    "overlapping-faults-with-end": (lambda d: d.update(faults=[
        {"wheel": 2, "kind": "stuck_torque", "torque_nm": 1e-4, "start_s": 300, "end_s": 500},
        {"wheel": 2, "kind": "unresponsive", "start_s": 400}]), "faults.1", "wheel 2"),
}

# files that are not what they claim, byte for byte: (content, words the message must contain)
PAPER_TEXT = PAPER.read_text()
BAD_FILES = {
    "binary": (bytes(range(256)) * 4, "not a text file"),
    "latin1": ("name: caf\xe9\n".encode("latin-1"), "invalid UTF-8"),
    "duplicate-key": (PAPER_TEXT.replace("faults: [{wheel: 0,", "faults: [{wheel: 0, wheel: 3,").encode(),
                      "key 'wheel' is given twice"),
    "duplicate-section": (PAPER_TEXT.encode() + b"\nsimulation: {duration_s: 10}\n", "key 'simulation' is given twice"),
    "alias-bomb": (b"a: &a [x, x, x, x, x, x, x, x, x]\nb: &b [*a, *a, *a, *a, *a, *a, *a, *a, *a]\n"
                   b"c: &c [*b, *b, *b, *b, *b, *b, *b, *b, *b]\nname: [*c, *c, *c, *c, *c, *c, *c, *c, *c]\n",
                   "aliases"),
    "huge": (b"# " + b"x" * 2_000_000 + b"\n", "bytes"),
    "top-level-list": (b"- 1\n- 2\n", "mapping"),
    "empty": (b"", "mapping"),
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
    assert len(msg) < 1000  # the offending input is quoted, not echoed whole


@pytest.mark.parametrize("name", list(BAD_FILES))
def test_bad_file_message(tmp_path, name):
    content, words = BAD_FILES[name]
    path = tmp_path / f"{name}.yaml"
    path.write_bytes(content)
    with pytest.raises(ScenarioError) as exc:
        load_scenario(path)
    assert str(path) in str(exc.value) and words in str(exc.value)


def test_consecutive_faults_on_a_wheel_are_allowed(tmp_path):
    data = copy.deepcopy(BASE)
    data["faults"] = [{"wheel": 0, "kind": "stuck_torque", "torque_nm": 1e-4, "start_s": 100, "end_s": 200},
                      {"wheel": 0, "kind": "unresponsive", "start_s": 200}, {"wheel": 1, "kind": "unresponsive",
                                                                              "start_s": 150}]
    path = tmp_path / "ok.yaml"
    path.write_text(yaml.safe_dump(data))
    assert len(load_scenario(path).faults) == 3


def _cli(args, timeout=60):
    return subprocess.run([sys.executable, "-m", "attitude_rl.cli", *args], capture_output=True, text=True,
                          timeout=timeout, env={**__import__("os").environ, "COLUMNS": "40"})


def test_cli_refuses_every_class_of_bad_file_fast(tmp_path):
    """exit 2, the file and the key named, no traceback, within seconds (no run starts)."""
    import time

    cases = {}
    for name in ("binary", "duplicate-key", "alias-bomb"):
        cases[name] = (BAD_FILES[name][0], BAD_FILES[name][1])
    for name in ("absurd-dt", "absurd-duration", "overlapping-faults"):
        data = copy.deepcopy(BASE)
        BAD[name][0](data)
        cases[name] = (yaml.safe_dump(data).encode(), BAD[name][1])
    for name, (content, words) in cases.items():
        path = tmp_path / f"{name}.yaml"
        path.write_bytes(content)
        t0 = time.perf_counter()
        proc = _cli(["simulate", str(path)])
        assert time.perf_counter() - t0 < 30, name
        out = proc.stderr + proc.stdout
        assert proc.returncode == 2, (name, out)
        assert "Traceback" not in out and str(path) in out and words in out, (name, out)


def test_cli_refuses_bad_policy_files(tmp_path):
    """A manifest that is not a JSON object, one without a config, a zip that is not an SB3 model (exported or
    trusted), a policy file that is not one: exit 2 with the file named, no traceback."""
    import json
    import zipfile

    from attitude_rl.experiments.evaluate import policy_file

    good_npz = policy_file("td3")
    good_man = json.loads(good_npz.with_suffix(".json").read_text())
    cases = []
    for name, manifest in (("list", b"[1, 2]"), ("no-config", json.dumps({"algo": "td3"}).encode()),
                           ("bad-config", json.dumps({**good_man, "config": {"algo": "td3", "policy": 3}}).encode()),
                           ("binary", bytes(range(256)))):
        p = tmp_path / f"man-{name}.npz"
        p.write_bytes(good_npz.read_bytes())
        p.with_suffix(".json").write_bytes(manifest)
        cases.append((["evaluate", "-c", str(p), "-s", str(PAPER)], p.with_suffix(".json")))
    z = tmp_path / "notsb3.zip"
    with zipfile.ZipFile(z, "w") as fh:
        fh.writestr("hello.txt", "not a model")
    z.with_suffix(".json").write_text(json.dumps(good_man))
    cases.append((["export", str(z)], z))
    cases.append((["evaluate", "-c", str(z), "-s", str(PAPER), "--trust-policy-file"], z))
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"\x00" * 100)
    junk.with_suffix(".json").write_text(json.dumps(good_man))
    cases.append((["evaluate", "-c", str(junk), "-s", str(PAPER)], junk))
    for args, named in cases:
        proc = _cli(args)
        out = proc.stderr + proc.stdout
        assert proc.returncode == 2, (args, out)
        assert "Traceback" not in out and str(named) in out, (args, out)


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


# training configs that ask for what cannot be built or would be silently overridden: (yaml, words in the message)
BAD_TRAIN_CONFIGS = {
    "huge-n-envs": ("algo: td3hd\nn_envs: 100000000\n", "n_envs"),
    "huge-layer": ("algo: td3hd\npolicy: {actor: [100000000]}\n", "policy.actor.0"),
    "too-many-layers": ("algo: ppo\npolicy: {net_arch: [8, 8, 8, 8, 8, 8, 8, 8, 8]}\n", "policy.net_arch"),
    "huge-batch": ("algo: td3\nhyperparameters: {batch_size: 100000000}\n", "hyperparameters.batch_size"),
    "fractional-batch": ("algo: td3\nhyperparameters: {batch_size: 1.5}\n", "hyperparameters.batch_size"),
    "text-learning-rate": ("algo: td3hd\nhyperparameters: {learning_rate: abc}\n", "hyperparameters.learning_rate"),
    "gamma-above-one": ("algo: td3hd\nhyperparameters: {gamma: 7}\n", "hyperparameters.gamma"),
    "nan-tau": ("algo: td3hd\nhyperparameters: {tau: .nan}\n", "hyperparameters.tau"),
    "zero-gradient-steps": ("algo: td3hd\nhyperparameters: {gradient_steps: 0}\n", "hyperparameters.gradient_steps"),
    "overridden-kwargs": ("algo: td3hd\nhyperparameters: {replay_buffer_kwargs: {n_sampled_goal: 8}}\n",
                          "her section"),
    "huge-steps": ("algo: td3hd\ntraining: {steps: 100000000000000}\n", "training.steps"),
    "boolean-steps": ("algo: td3hd\ntraining: {steps: true}\n", "training.steps"),
    "boolean-her": ("algo: td3hd\nher: {enabled: 1}\n", "her.enabled"),
}


def test_evaluation_horizon_shorter_than_a_control_step_is_refused(tmp_path):
    path = tmp_path / "short-eval.yaml"
    path.write_text("algo: td3\ntraining: {eval_duration_s: 0.01}\n")
    res = CliRunner().invoke(app, ["train", "--algo", "td3", "--config", str(path), "--steps", "10", "--out",
                                   str(tmp_path / "run")])
    assert res.exit_code == 2 and "training.eval_duration_s" in res.output and "control_period_s" in res.output
    assert not (tmp_path / "run" / "manifest.json").exists()


def test_yaml_floats_without_a_dot_are_numbers(tmp_path):
    """``3e-4`` is text to PyYAML (YAML 1.1 wants a dot), a number to any reader and to YAML 1.2: read it as one,
    in training configs and scenarios alike; a whole float is accepted where an integer is expected."""
    from attitude_rl.config.train import load_train_config

    path = tmp_path / "t.yaml"
    path.write_text("algo: td3hd\nhyperparameters: {learning_rate: 3e-4, buffer_size: 1e5, tau: 5E-3}\n"
                    "training: {steps: 2e4}\n")
    cfg = load_train_config(path)
    assert cfg.hyperparameters == {"learning_rate": 3e-4, "buffer_size": 100_000, "tau": 5e-3}
    assert type(cfg.hyperparameters["buffer_size"]) is int and cfg.training.steps == 20_000
    scen = tmp_path / "s.yaml"
    scen.write_text(PAPER_TEXT.replace("max_torque_nm: 0.005", "max_torque_nm: 5e-3"))
    assert load_scenario(scen).wheels.max_torque_nm == 0.005
    assert yaml.safe_load("a: 3e-4") == {"a": "3e-4"}  # PyYAML's own loaders are left as they are


@pytest.mark.parametrize("name", list(BAD_TRAIN_CONFIGS))
def test_bad_training_config_message(tmp_path, name):
    from attitude_rl.config.train import load_train_config

    text, words = BAD_TRAIN_CONFIGS[name]
    path = tmp_path / f"{name}.yaml"
    path.write_text(text)
    with pytest.raises(ScenarioError) as exc:
        load_train_config(path)
    msg = str(exc.value)
    assert f"invalid training config {path}" in msg and words in msg, msg


def test_replay_buffer_that_cannot_fit_is_refused_before_allocation(tmp_path):
    """A buffer over half the machine's memory: refused with the key and the largest that fits, exit 2, no
    traceback, in seconds (SB3 would die with a MemoryError, or the kernel would kill the process)."""
    import time

    from attitude_rl.agents.factory import physical_memory_bytes

    big = physical_memory_bytes() // 100  # transitions: twice the memory at 200 bytes each
    path = tmp_path / "bigbuf.yaml"
    path.write_text(f"algo: td3hd\nhyperparameters: {{buffer_size: {big}}}\n")
    t0 = time.perf_counter()
    proc = _cli(["train", "--algo", "td3hd", "--config", str(path), "--steps", str(big), "--out",
                 str(tmp_path / "run")])
    out = proc.stderr + proc.stdout
    assert proc.returncode == 2 and "Traceback" not in out, out
    assert "hyperparameters.buffer_size" in " ".join(out.split()) and "at most" in out, out
    assert time.perf_counter() - t0 < 60


def test_outputs_that_cannot_be_written_are_refused_before_the_run(tmp_path):
    """An output path under a regular file, or a folder given for a file: exit 2 naming the option, no
    traceback, before anything runs."""
    blocker = tmp_path / "a-file"
    blocker.write_text("x")
    short = tmp_path / "short.yaml"
    short.write_text(PAPER_TEXT.replace("duration_s: 8000", "duration_s: 20"))
    cases = [(["evaluate", "-c", "pd", "-s", str(short), "--plot", str(blocker / "x.png")], "--plot"),
             (["simulate", str(short), "--csv", str(tmp_path)], "--csv"),
             (["paper", "--quick", "--out", str(blocker / "paper")], "--out"),
             (["train", "--algo", "td3", "--steps", "10", "--out", str(blocker / "run")], "--out")]
    for args, option in cases:
        proc = _cli(args)
        out = proc.stderr + proc.stdout
        assert proc.returncode == 2 and "Traceback" not in out and f"{option} " in out, (args, out)
        assert "cannot write there" in " ".join(out.split()), out
    # a figure format matplotlib does not write: refused before the run (it raised ValueError after it)
    proc = _cli(["simulate", str(short), "-c", "pd", "--plot", str(tmp_path / "figure.xyz")])
    out = proc.stderr + proc.stdout
    assert proc.returncode == 2 and "Traceback" not in out and "--plot" in out and ".svg" in out, out
    assert not (tmp_path / "figure.xyz").exists()


def test_ship_refuses_folders_that_are_not_finished_runs(tmp_path):
    """`ship` given a folder without a run's manifest, or with one that is not a JSON object / lacks its keys:
    exit 2 naming the folder or file (a `{}` manifest ended with KeyError, `[1]` with TypeError)."""
    run = tmp_path / "run"
    run.mkdir()
    cases = [(None, "not a finished training run"), ("{}", "key 'algo'"), ("[1]", "JSON object"),
             ('{"algo": "td3"}', "key 'config'"), ("\ufffe{", "not a JSON manifest")]
    for text, words in cases:
        if text is not None:
            (run / "manifest.json").write_text(text)
        res = CliRunner().invoke(app, ["ship", "--algo", "td3", str(run), "--policies", str(tmp_path / "p")])
        assert res.exit_code == 2 and words in res.output and str(run) in res.output, (text, res.output)
        assert res.exception is None or isinstance(res.exception, SystemExit), (text, res.exception)
    good = json.loads((ROOT / "policies" / "td3.json").read_text())  # a shipped manifest has the run's keys
    del good["seed"]
    (run / "manifest.json").write_text(json.dumps(good))
    res = CliRunner().invoke(app, ["ship", "--algo", "td3", str(run), "--policies", str(tmp_path / "p")])
    assert res.exit_code == 2 and "key 'seed'" in res.output, res.output
    assert not any((tmp_path / "p").iterdir())  # nothing shipped


def test_deeply_nested_policy_manifest_is_refused(tmp_path):
    """A manifest of nested arrays deep enough to exhaust the JSON parser's recursion: exit 2, no traceback."""
    for suffix in (".npz", ".json"):
        (tmp_path / f"deep{suffix}").write_bytes((ROOT / "policies" / f"td3hd{suffix}").read_bytes())
    (tmp_path / "deep.json").write_text('{"config": ' + "[" * 100_000 + "]" * 100_000 + "}")
    proc = _cli(["evaluate", "-c", str(tmp_path / "deep.npz"), "-s", str(PAPER)])
    out = proc.stderr + proc.stdout
    assert proc.returncode == 2 and "Traceback" not in out and "nested too deeply" in out, out


@pytest.mark.parametrize("args,words", [
    (["sweep", "--algos", "td3", "--seeds=-1", "--steps", "10"], "--seeds"),
    (["sweep", "--algos", "td3", "--seeds", "zero", "--steps", "10"], "--seeds"),
    (["campaign", "--controllers", "pd", "--scenarios", "paper.yaml", "--seeds=-1", "--runs", "1"], "--seeds"),
    (["train", "--algo", "td3", "--steps=-5"], "--steps"),  # was: 0 steps trained, and success printed
    (["sweep", "--algos", "td3", "--seeds", "0", "--steps", "99999999999999"], "--steps"),  # was: trained, forever
    (["train", "--algo", "td3", "--seed=-1", "--steps", "10"], "--seed"),
    # lists whose entries count (a repeated one would count its cases twice, or train one run folder twice)
    (["sweep", "--algos", "td3,td3", "--steps", "10"], "--algos: td3 given twice"),
    (["sweep", "--algos", "td3", "--seeds", "1,01", "--steps", "10"], "--seeds: seed 1 given twice"),
    (["sweep", "--algos", ",", "--steps", "10"], "--algos: at least one entry"),
    (["campaign", "--controllers", "pd,pd", "--scenarios", "paper.yaml", "--runs", "1"], "pd given twice"),
    (["campaign", "--controllers", "", "--scenarios", "paper.yaml", "--runs", "1"], "--controllers: at least one"),
    (["campaign", "--controllers", "pd", "--scenarios", "paper.yaml,paper.yaml", "--runs", "1"], "--scenarios"),
    (["campaign", "--controllers", "pd", "--scenarios", "paper.yaml", "--runs", "1000000000"], "--runs"),
    (["campaign", "--controllers", "pd", "--scenarios", "paper.yaml", "--runs", "1", "--success-window-s", "nan"],
     "--success-window-s"),
    (["campaign", "--controllers", "pd", "--scenarios", "paper.yaml", "--runs", "1", "--success-window-s", "-1"],
     "--success-window-s"),
])
def test_cli_numbers_out_of_range_are_refused(tmp_path, args, words):
    res = CliRunner().invoke(app, [*args, "--out", str(tmp_path / "out")])
    assert res.exit_code == 2 and words in res.output, res.output
    assert res.exception is None or isinstance(res.exception, SystemExit)  # no other exception escaped
    assert not (tmp_path / "out" / "manifest.json").exists()


@pytest.mark.skipif(not hasattr(__import__("os"), "mkfifo"), reason="needs FIFOs (POSIX)")
def test_files_that_never_end_or_block_are_refused(tmp_path):
    """A FIFO (reading blocks until a writer comes) and a device like /dev/zero (never ends): exit 2 within
    seconds, for scenarios and training configs."""
    import os

    fifo = tmp_path / "fifo.yaml"
    os.mkfifo(fifo)
    paths = [fifo] + ([Path("/dev/zero")] if Path("/dev/zero").exists() else [])
    for p in paths:
        train = ["train", "--algo", "td3", "--config", str(p), "--out", str(tmp_path / "r")]
        for args in (["simulate", str(p)], train):
            proc = _cli(args, timeout=30)
            out = proc.stderr + proc.stdout
            assert proc.returncode == 2 and "not a regular file" in out and "Traceback" not in out, (args, out)


def test_a_config_may_state_only_its_differences_from_a_base(tmp_path):
    """``base:`` resolves two levels deep (sections merged key by key, sub-sections replaced); a missing, circular or
    non-path base exits 2 naming ``base:`` (train, check-task), no traceback."""
    from typer.testing import CliRunner

    from attitude_rl.cli import app
    from attitude_rl.config.loading import ScenarioError
    from attitude_rl.config.train import load_train_config

    base = load_train_config(ROOT / "configs" / "direct" / "td3hd.yaml")
    derived = load_train_config(ROOT / "configs" / "direct-paper" / "td3hd.yaml")
    assert derived.env["reward"] == {"kind": "paper"}  # replaced whole: no rate_term left over from the base
    assert derived.hyperparameters == base.hyperparameters and derived.env["observation"] == base.env["observation"]
    (tmp_path / "a.yaml").write_text("base: b.yaml\nalgo: td3hd\n")
    (tmp_path / "b.yaml").write_text("base: a.yaml\n")
    (tmp_path / "c.yaml").write_text("base: nowhere.yaml\n")
    (tmp_path / "d.yaml").write_text("base: [1, 2]\n")
    for name, words in (("a.yaml", "circle"), ("c.yaml", "not found"), ("d.yaml", "base:")):
        with pytest.raises(ScenarioError, match=words):
            load_train_config(tmp_path / name)
        for args in (["train", "--algo", "td3hd", "--config", str(tmp_path / name), "--out", str(tmp_path / "r")],
                     ["check-task", "--config", str(tmp_path / name)]):
            r = CliRunner().invoke(app, args)
            assert r.exit_code == 2 and "base:" in r.output and "Traceback" not in r.output, r.output
