"""The source tree's layering: config -> dynamics -> control -> policy -> analysis -> envs -> agents -> experiments
-> cli (docs/layout.md). No module imports, at its top or inside a function, from a layer above its own, so there
is no circle; and flying a data-only policy file loads neither torch nor Stable-Baselines3."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "src" / "attitude_rl"
# lowest first; a module may import its own layer and the ones before it
LAYERS = [
    {"units", "files", "resources", "machine"},
    {"config"},
    {"dynamics"},
    {"backends", "control"},
    {"policy"},
    {"analysis"},
    {"envs"},
    {"agents"},
    {"experiments"},
    {"cli", "__init__", "__main__"},
]


def layer_of(name: str) -> int:
    for i, names in enumerate(LAYERS):
        if name in names:
            return i
    raise AssertionError(f"attitude_rl.{name} has no layer in LAYERS (tests/test_layout.py)")


def imports(path: Path):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("attitude_rl."):
            yield node.lineno, node.module.split(".")[1]
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name.startswith("attitude_rl."):
                    yield node.lineno, a.name.split(".")[1]


def test_no_import_runs_up_a_layer():
    wrong = []
    for path in sorted(PKG.rglob("*.py")):
        rel = path.relative_to(PKG)
        own = layer_of(rel.parts[0].removesuffix(".py"))
        for line, target in imports(path):
            if layer_of(target) > own:
                wrong.append(f"{rel}:{line} imports attitude_rl.{target}")
    assert not wrong, "imports that run up a layer:\n" + "\n".join(wrong)


FLY = """
import sys
from attitude_rl.config import load_scenario
from attitude_rl.resources import PAPER_SCENARIO
from attitude_rl.experiments.registry import make_any_controller
from attitude_rl.experiments.simulate import run_closed_loop_batch
sc = load_scenario(PAPER_SCENARIO)
sc = sc.model_copy(update={"simulation": sc.simulation.with_duration(20.0)})
run_closed_loop_batch([sc], make_any_controller("td3hd-direct", [sc]))
print(sorted(m for m in ("torch", "stable_baselines3") if m in sys.modules))
"""

EVALUATE = """
import sys
from pathlib import Path
import yaml
from attitude_rl.resources import PAPER_SCENARIO
data = yaml.safe_load(PAPER_SCENARIO.read_text())
data["simulation"]["duration_s"] = 20.0
Path("short.yaml").write_text(yaml.safe_dump(data))
from attitude_rl.cli import app
try:
    app(["evaluate", "--controller", "td3hd-flight", "--scenario", "short.yaml"])
except SystemExit as exc:
    assert exc.code in (0, None), exc.code
print(sorted(m for m in ("torch", "stable_baselines3") if m in sys.modules))
"""


@pytest.mark.parametrize("script", [FLY, EVALUATE], ids=["python-api", "attitude-rl-evaluate"])
def test_flying_a_shipped_policy_loads_no_torch(script, tmp_path):
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.strip().splitlines()[-1] == "[]", out.stdout
