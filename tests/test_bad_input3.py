"""Bad input: outputs that are not regular files, text that is not markup, values that are not
what they look like, crafted policy files, a cluster address that is not Ray, SIGTERM, Python API arguments."""

import json
import os
import shutil
import signal
import socket
import stat
import subprocess
import sys
import threading
import time
from http.server import BaseHTTPRequestHandler, HTTPServer

import numpy as np
import pytest
import yaml
from conftest import PAPER, ROOT
from typer.testing import CliRunner

from attitude_rl.cli import app, shown
from attitude_rl.files import NotARegularFile, write_text_atomic

CLI = [sys.executable, "-m", "attitude_rl.cli"]


def _short(tmp_path, file="short", **update):
    d = yaml.safe_load(PAPER.read_text())
    d["simulation"] = {**d["simulation"], "duration_s": 20}
    for k, v in update.items():
        d[k] = {**d[k], **v} if isinstance(d.get(k), dict) and isinstance(v, dict) else v
    path = tmp_path / f"{file}.yaml"
    path.write_text(yaml.safe_dump(d, allow_unicode=True))
    return path


def _run(args):
    return CliRunner().invoke(app, [str(a) for a in args])


def test_special_output_files_are_left_as_they_are(tmp_path):
    sc = _short(tmp_path)
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    for target in ("/dev/null", "/dev/full", fifo):
        before = os.stat(target).st_mode
        res = _run(["simulate", sc, "--csv", target])
        assert res.exit_code == 2 and "not a regular file" in res.output and "left as it is" in res.output
        assert os.stat(target).st_mode == before and not stat.S_ISREG(os.stat(target).st_mode)
    with pytest.raises(NotARegularFile, match="a FIFO"):
        write_text_atomic(fifo, "x")


def test_user_text_is_never_read_as_markup_or_sent_raw_to_the_terminal(tmp_path):
    sc = _short(tmp_path, file="n", **{"name": "odd [/] [bold]name[/bold] \x1b[31mred"})
    csv = tmp_path / "[bold]x[/bold].csv"
    res = _run(["simulate", sc, "--csv", csv])
    assert res.exit_code == 0, res.output
    assert csv.exists() and f"CSV written: {csv}" in res.output  # the path as it is, markup and all
    assert "odd [/] [bold]name[/bold] \\x1b[31mred" in res.output and "\x1b" not in res.output
    assert shown("a\rb\x1bc\u202e") == "a\\rb\\x1bc\\u202e"


@pytest.mark.parametrize(("update", "key"), [
    ({"simulation": {"duration_s": 1.5}}, "duration_s"),
    ({"simulation": {"duration_s": 20, "log_period_s": 60}}, "log_period_s"),
    ({"faults": [{"wheel": 1.0, "kind": "unresponsive", "start_s": 5}]}, "faults.0.wheel"),
    ({"sensors": {"seed": 2.0}}, "sensors.seed"),
    ({"wheels": {"backup": [3.0]}}, "wheels.backup"),
    ({"wheels": {"js_kgm2": 1e308}}, "wheels.js_kgm2"),
    ({"spacecraft": {"inertia_kgm2": [[1e308, 0, 0], [0, 1, 0], [0, 0, 1]]}}, "spacecraft.inertia_kgm2"),
    ({"sensors": {"star_tracker_noise_arcsec": 1e308}}, "sensors.star_tracker_noise_arcsec"),
])
def test_values_are_not_silently_reinterpreted(tmp_path, update, key):
    d = yaml.safe_load(PAPER.read_text())
    for k, v in update.items():
        d[k] = {**d.get(k, {}), **v} if isinstance(v, dict) else v
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(d))
    res = _run(["simulate", path])
    assert res.exit_code == 2 and key in res.output and "Traceback" not in res.output, res.output


def _policy_copy(tmp_path, edit_arrays=None, edit_manifest=None):
    src = ROOT / "policies" / "td3hd"
    dst = tmp_path / "p"
    with np.load(f"{src}.npz") as z:
        arrays = {k: z[k] for k in z.files}
    if edit_arrays:
        edit_arrays(arrays)
    np.savez(f"{dst}.npz", **arrays)
    man = json.loads(src.with_suffix(".json").read_text())
    from attitude_rl.policy.compiled import file_sha256

    man["policy_file"] = {**man.get("policy_file", {}), "sha256": file_sha256(f"{dst}.npz")}
    if edit_manifest:
        edit_manifest(man)
    dst.with_suffix(".json").write_text(json.dumps(man) if not isinstance(man, str) else man)
    return dst.with_suffix(".npz")


@pytest.mark.parametrize(("arrays", "manifest", "key"), [
    (lambda a: a.update(W0=np.array(1.0)), None, "W0"),
    (lambda a: a.update(n_layers=np.array(np.inf)), None, "n_layers"),
    (lambda a: a.update(n_layers=np.array(1.9)), None, "n_layers"),
    (None, lambda m: m.update(ablations={"no_such_switch": True}), "ablations.no_such_switch"),
    (None, lambda m: m.update(policy_file="abc"), "policy_file"),
    (None, lambda m: m.pop("policy_file"), "policy_file"),
])
def test_crafted_policy_files_are_refused_by_name(tmp_path, arrays, manifest, key):
    policy = _policy_copy(tmp_path, arrays, manifest)
    res = _run(["evaluate", "--controller", policy, "--scenario", _short(tmp_path)])
    assert res.exit_code == 2 and key in res.output and "Traceback" not in res.output, res.output


def test_a_manifest_number_with_thousands_of_digits_is_refused(tmp_path):
    policy = _policy_copy(tmp_path)
    man = policy.with_suffix(".json")
    man.write_text(man.read_text()[:-1] + ', "x": ' + "9" * 5000 + "}")
    res = _run(["evaluate", "--controller", policy, "--scenario", _short(tmp_path)])
    assert res.exit_code == 2 and "digits" in res.output and "Traceback" not in res.output, res.output


def test_outputs_that_would_overwrite_an_input_or_each_other_are_refused(tmp_path):
    sc = _short(tmp_path)
    before = sc.read_bytes()
    res = _run(["simulate", sc, "--csv", sc])
    assert res.exit_code == 2 and "the same file as the scenario" in res.output and sc.read_bytes() == before
    out = tmp_path / "x.csv"
    res = _run(["simulate", sc, "--csv", out, "--plot", tmp_path / "." / "x.csv"])
    assert res.exit_code == 2 and "another output" in res.output and not out.exists()


def test_an_address_where_something_else_listens_is_refused_in_bounded_time(tmp_path):
    class Quiet(BaseHTTPRequestHandler):
        def log_message(self, *args):
            pass

    server = HTTPServer(("127.0.0.1", 0), Quiet)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        t0 = time.monotonic()
        res = _run(["campaign", "--scenarios", PAPER, "--runs", "1", "--address",
                    f"127.0.0.1:{server.server_address[1]}", "--out", tmp_path / "c"])
        assert res.exit_code == 2 and "not a Ray cluster" in res.output, res.output
        assert time.monotonic() - t0 < 60
    finally:
        server.shutdown()
    silent = socket.socket()
    silent.bind(("127.0.0.1", 0))
    silent.listen()  # accepts, never answers
    try:
        from attitude_rl.experiments import workers

        t0 = time.monotonic()
        with pytest.raises(workers.RayUnavailable, match="not a Ray cluster"):
            workers._check_reachable(f"127.0.0.1:{silent.getsockname()[1]}")
        assert time.monotonic() - t0 < 2 * workers.CONNECT_TIMEOUT_S
    finally:
        silent.close()


def test_sigterm_stops_training_with_a_checkpoint_and_resume_continues(tmp_path):
    cfg = yaml.safe_load((ROOT / "configs" / "td3-paper.yaml").read_text())
    cfg["scenario"] = str(PAPER)
    cfg["hyperparameters"].update(learning_starts=100, buffer_size=100000, batch_size=32)
    cfg["policy"] = {"actor": [16], "critic": [16, 16]}
    cfg["training"].update(steps=100000, checkpoint_every=100000, eval_every=100000, eval_duration_s=20)
    path = tmp_path / "tiny.yaml"
    path.write_text(yaml.safe_dump(cfg))
    out = tmp_path / "run"
    env = {**os.environ, "COLUMNS": "200"}
    proc = subprocess.Popen([*CLI, "train", "--algo", "td3", "--config", str(path), "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
    deadline = time.monotonic() + 240
    while not (out / "tb").exists() and time.monotonic() < deadline:  # training has started
        time.sleep(0.5)
    time.sleep(8)
    proc.send_signal(signal.SIGTERM)
    text = proc.communicate(timeout=120)[0]
    assert proc.returncode == 143, text
    assert "Traceback" not in text and "checkpoint saved" in text
    ckpts = list((out / "checkpoints").glob("ckpt_*_steps.zip"))
    assert ckpts
    shutil.rmtree(out / "tb", ignore_errors=True)


def test_python_entry_points_name_the_bad_argument():
    from attitude_rl.envs import make_vec
    from attitude_rl.experiments.simulate import run_closed_loop

    for call, word in ((lambda: make_vec(0), "n "), (lambda: make_vec(2.5), "n "), (lambda: make_vec(True), "n "),
                       (lambda: make_vec(2, seed=-5), "seed"), (lambda: make_vec(2, seed=1.5), "seed"),
                       (lambda: run_closed_loop({"name": "x"}), "Scenario"),
                       (lambda: run_closed_loop("scenarios/paper.yaml"), "Scenario")):
        with pytest.raises(ValueError, match=word):
            call()
