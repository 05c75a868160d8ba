"""One controller, classical or learned, on one scenario: ``attitude-rl evaluate`` and the runs of ``paper`` and
``campaign``. A controller is named by a classical kind (``pd``, ``pd-fdir``, ``pd-oracle``), by a shipped
policy (``ppo``, ``a2c``, ``td3``, ``td3hd``: the package's ``policies/NAME.npz``) or by a policy file path
(``NAME.npz`` with ``NAME.json``, a training run folder, or a trusted SB3 ``NAME.zip``); the names are resolved by
the one factory, :mod:`attitude_rl.experiments.registry`."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from attitude_rl.config.scenario import Scenario
from attitude_rl.experiments.registry import (  # noqa: F401  (re-exported: the registry's names)
    DIRECT,
    DIRECT_GUIDED,
    FLIGHT,
    LEARNED,
    POLICY_DIR,
    SHIPPED,
    controller_names,
    make_any_controller,
    policy_file,
)
from attitude_rl.experiments.simulate import run_closed_loop
from attitude_rl.units import RPM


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
