"""The package installs anywhere: its data files travel in the wheel, and the CLI works from any directory."""

import os
import subprocess
import sys
import zipfile
from pathlib import Path

from conftest import ROOT

from attitude_rl.experiments.evaluate import FLIGHT, LEARNED
from attitude_rl.resources import CONFIG_DIR, PAPER_SCENARIO, POLICY_DIR, SCENARIO_DIR

CLI = [str(Path(sys.executable).with_name("attitude-rl"))]


def test_wheel_holds_scenarios_configs_and_policies(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q",
                           "-w", str(tmp_path), str(ROOT)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    (wheel,) = tmp_path.glob("attitude_rl-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    want = {f"attitude_rl/data/scenarios/{p.relative_to(SCENARIO_DIR).as_posix()}"
            for p in SCENARIO_DIR.rglob("*.yaml")}
    configs = sorted(p.relative_to(CONFIG_DIR).as_posix() for p in CONFIG_DIR.rglob("*.yaml"))
    want |= {f"attitude_rl/data/configs/{c}" for c in configs}
    want |= {f"attitude_rl/data/policies/{a}.{ext}" for a in LEARNED for ext in ("npz", "json")}
    want |= {f"attitude_rl/data/configs/{f}.yaml" for f in FLIGHT.values()}
    want |= {f"attitude_rl/data/policies/{f}.{ext}" for f in FLIGHT.values() for ext in ("npz", "json")}
    assert len(want) > 20 and want <= names, sorted(want - names)
    assert not any(n.endswith(".zip") for n in names)  # the SB3 zips (pickles) stay in the repository
    # installed from the wheel (not the checkout) into another folder, the package finds its data and flies
    target, work = tmp_path / "site", tmp_path / "elsewhere"
    work.mkdir()
    proc = subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target", str(target),
                           str(wheel)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    env = {**os.environ, "PYTHONPATH": str(target), "COLUMNS": "40"}
    code = ("import attitude_rl, attitude_rl.resources as r; print(attitude_rl.__file__); print(r.PAPER_SCENARIO)")
    proc = subprocess.run([sys.executable, "-c", code], cwd=work, env=env, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert all(line.startswith(str(target)) for line in proc.stdout.split()), proc.stdout
    # every committed training config (bases included) loads from the installed package, validated
    code = ("import attitude_rl.resources as r; from attitude_rl.config.train import load_train_config as l; "
            "n = [l(p).algo for p in sorted(r.CONFIG_DIR.rglob('*.yaml'))]; print(len(n))")
    proc = subprocess.run([sys.executable, "-c", code], cwd=work, env=env, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert int(proc.stdout.split()[-1]) == len(configs) > 20, proc.stdout
    short = work / "short.yaml"
    short.write_text(PAPER_SCENARIO.read_text().replace("duration_s: 8000", "duration_s: 60"))
    proc = subprocess.run([sys.executable, "-m", "attitude_rl.cli", "evaluate", "-c", "td3hd", "-s", str(short)],
                          cwd=work, env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0 and "td3hd" in proc.stdout, proc.stderr
    # the installed package's shipped policies are not a default destination of `ship`
    proc = subprocess.run([sys.executable, "-m", "attitude_rl.cli", "ship", "--algo", "td3", str(work)],
                          cwd=work, env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2 and "--policies" in proc.stderr and "Traceback" not in proc.stderr, proc.stderr


def test_data_is_found_through_the_package_not_the_working_directory():
    for p in (PAPER_SCENARIO, CONFIG_DIR / "td3hd.yaml", POLICY_DIR / "td3hd.npz"):
        assert p.is_file() and "attitude_rl" in p.parts


def test_cli_from_another_directory(tmp_path):
    env = {**os.environ, "COLUMNS": "40"}
    proc = subprocess.run([*CLI, "evaluate", "-c", "td3hd", "-s", "paper.yaml", "--csv", "out.csv"],
                          cwd=tmp_path,
                          capture_output=True, text=True, timeout=300, env=env)
    assert proc.returncode == 0, proc.stderr
    assert "td3hd" in proc.stdout and (tmp_path / "out.csv").stat().st_size > 100_000
    proc = subprocess.run([*CLI, "paper", "--quick", "--ensemble", "2", "--out", "X"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=600, env=env)
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "X" / "metrics.csv").exists() and (tmp_path / "X" / "report.html").exists()


def test_import_registers_the_gym_ids_without_heavy_imports():
    code = ("import sys, attitude_rl, gymnasium as gym; "
            "assert 'attitude_rl.envs' not in sys.modules and 'torch' not in sys.modules; "
            "env = gym.make('attitude_rl/RWFault-v0'); obs, _ = env.reset(seed=0); "
            "assert obs.shape == (6,) and env.spec.max_episode_steps is None; "
            "gym.make('attitude_rl/RWFaultGoal-v0'); print('ok')")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0 and proc.stdout.strip() == "ok", proc.stderr
