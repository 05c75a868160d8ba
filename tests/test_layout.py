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


def test_tracked_text_describes_the_software_as_it_is():
    """No ``session N`` / ``issue N`` outside CHANGELOG.md and no absolute path of a build machine in a tracked text
    file (scripts/check_text.py, also run by ``make lint``)."""
    root = PKG.parents[1]
    out = subprocess.run([sys.executable, str(root / "scripts" / "check_text.py"), str(root)], capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stdout[-4000:]


def test_the_text_check_finds_what_it_is_for(tmp_path):
    (tmp_path / "a.md").write_text("Measured in sess" + "ion 12.\n")
    (tmp_path / "b.json").write_text('{"out": "/home/someone/runs/x"}\n')
    (tmp_path / "CHANGELOG.md").write_text("- iss" + "ue 3: done\n")
    (tmp_path / "c.md").write_text("out/paper and runs/td3hd-s0 are relative\n")
    root = PKG.parents[1]
    out = subprocess.run([sys.executable, str(root / "scripts" / "check_text.py"), str(tmp_path)],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 1
    assert "a.md:1" in out.stdout and "b.json:1" in out.stdout
    assert "CHANGELOG.md:" not in out.stdout and "c.md:" not in out.stdout
