"""The package's data files (scenarios, training configs, shipped policies), found through
:mod:`importlib.resources`: they travel with the installed package, so nothing depends on the source tree or
the working directory. In a checkout, ``scenarios/``, ``configs/`` and ``policies/`` at the top are links to
``src/attitude_rl/data/``."""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

DATA_DIR = Path(str(files("attitude_rl") / "data"))
SCENARIO_DIR = DATA_DIR / "scenarios"
CONFIG_DIR = DATA_DIR / "configs"
POLICY_DIR = DATA_DIR / "policies"
PAPER_SCENARIO = SCENARIO_DIR / "paper.yaml"
# a source checkout (src/attitude_rl/data beside pyproject.toml, an editable install too), not an installed copy in
# site-packages, whose shipped policies `ship` must not overwrite by default
IN_CHECKOUT = DATA_DIR.parents[1].name == "src" and (DATA_DIR.parents[2] / "pyproject.toml").is_file()


def locate(path: str | Path, folder: Path) -> Path:
    """``path`` if it exists; else the package's file of the same name in ``folder`` (``scenarios/paper.yaml``
    written in a config, or an absolute path of the machine that trained a policy, still finds the shipped
    scenario); else ``path`` unchanged (the caller reports it missing)."""
    p = Path(path)
    if p.exists():
        return p
    if not p.is_absolute() and len(p.parts) > 1 and p.parts[0] == folder.name:  # "scenarios/fleet/x.yaml"
        inside = folder.joinpath(*p.parts[1:])
        if inside.exists():
            return inside
    shipped = folder / p.name
    return shipped if shipped.exists() else p
