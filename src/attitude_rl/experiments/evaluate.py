"""One controller, classical or learned, on one scenario: ``attitude-rl evaluate`` and the runs of ``paper`` and
``campaign``. A controller is named by a classical kind (``pd``, ``pd-fdir``, ``pd-oracle``), by a shipped
policy (``ppo``, ``a2c``, ``td3``, ``td3hd``: the package's ``policies/NAME.npz``) or by a policy file path
(``NAME.npz`` with ``NAME.json``, a training run folder, or a trusted SB3 ``NAME.zip``)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from attitude_rl.config.scenario import Scenario
from attitude_rl.config.train import ALGOS
from attitude_rl.control.controllers import CONTROLLER_MODES, make_controller
from attitude_rl.experiments.simulate import run_closed_loop
from attitude_rl.resources import POLICY_DIR
from attitude_rl.units import RPM

LEARNED = ALGOS  # a shipped policy per algorithm (residual over the fault-unaware PD)
FLIGHT = {"td3hd-flight": "flight/td3hd"}  # flight mode: residual over pid-fdir (configs/flight/)
SHIPPED = (*LEARNED, *FLIGHT)


def controller_names() -> list[str]:
    return [*CONTROLLER_MODES, *SHIPPED]


def policy_file(name: str) -> Path:
    """The package's policy file of shipped controller ``name``."""
    return POLICY_DIR / f"{FLIGHT.get(name, name)}.npz"


def make_any_controller(name: str | Path, sc, trust_zip: bool = False):
    """The controller called ``name`` for scenario ``sc`` or a batch of them (raises ``ValueError`` naming the
    allowed ones): the one controller factory of the closed loop, the CLI, paper and campaign. ``trust_zip``: an
    SB3 ``.zip`` may be loaded with SB3's unpickling loader (else it is refused)."""
    from attitude_rl.agents.controller import PolicyController

    key = str(name)
    if key in CONTROLLER_MODES:
        return make_controller(sc, key)
    if key in SHIPPED:
        return PolicyController.from_file(policy_file(key), sc, name=key)
    p = Path(key)
    if p.suffix in (".zip", ".npz") or p.is_dir():
        return PolicyController.from_file(p, sc, trust_zip=trust_zip)
    raise ValueError(f"unknown controller {key!r}; allowed: {', '.join(controller_names())} or a policy file "
                     "NAME.npz (with its NAME.json manifest)")


def summarize_run(traj, sc: Scenario):
    """:func:`~attitude_rl.analysis.metrics.summarize` with the scenario's wheel limits (saturated fraction)."""
    from attitude_rl.analysis.metrics import summarize

    w = sc.wheels
    return summarize(traj, w.per_wheel("max_torque_nm"), w.per_wheel("max_speed_rpm") * RPM)


def evaluate(name: str | Path, sc: Scenario, progress=None, trust_zip: bool = False):
    """Closed-loop run of controller ``name`` on ``sc``: a :class:`~attitude_rl.experiments.trajectory.Trajectory`."""
    return run_closed_loop(sc, make_any_controller(name, sc, trust_zip=trust_zip), progress=progress)


@dataclass
class Evaluation:
    """One controller on one scenario: the trajectory, its summary and who flew it."""

    controller: str
    kind: str
    trajectory: object
    summary: object


def run_evaluation(name: str | Path, sc: Scenario, progress=None, trust_zip: bool = False) -> Evaluation:
    """What ``attitude-rl simulate`` / ``evaluate`` print: build the controller, fly, summarise."""
    ctrl = make_any_controller(name, sc, trust_zip=trust_zip)
    traj = run_closed_loop(sc, ctrl, progress=progress)
    return Evaluation(controller=str(getattr(ctrl, "name", name)), kind=str(name), trajectory=traj,
                      summary=summarize_run(traj, sc))
