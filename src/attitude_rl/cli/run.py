"""``attitude-rl simulate`` and ``attitude-rl evaluate``: one controller on one scenario, its summary, telemetry and
figure."""

from __future__ import annotations

from pathlib import Path

import typer
from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

from attitude_rl.cli.common import (
    ControllerKind,
    _bold_column,
    _distinct,
    _fail,
    _figure_format,
    _load,
    _say,
    _scenario_path,
    _writable,
    app,
    console,
    err_console,
    summary_table,
)


@app.command()
def simulate(
    scenario: Path = typer.Argument(..., help="scenario YAML file"),
    controller: ControllerKind | None = typer.Option(None, "--controller", "-c",
                                                     help="override the scenario's controller.kind"),
    csv: Path | None = typer.Option(None, "--csv", help="write the telemetry CSV here"),
    plot: Path | None = typer.Option(None, "--plot",
                                      help="write a figure here (PNG; the suffix picks another: .svg, .pdf, ...)"),
) -> None:
    """Run SCENARIO in closed loop with a classical controller; print the pointing summary."""
    sc = _load(scenario)
    _run_and_report(sc, controller.value if controller is not None else sc.controller.kind, csv, plot,
                    inputs={"the scenario": _scenario_path(scenario)})


def axes_lost_to_faults(sc) -> str | None:
    """A sentence when the scenario's faults that take a wheel's torque (unresponsive, stuck) leave the wheels in use
    (backups switched in) unable to torque three axes: the controllers fly what those wheels can, and say so."""
    import numpy as np

    from attitude_rl.control.allocation import span_deficit
    from attitude_rl.control.classical import active_wheels

    failed = np.zeros(sc.wheels.n_wheels, bool)
    for f in sorted(sc.faults, key=lambda f: f.start_s):
        if f.kind in ("unresponsive", "stuck_torque") and f.end_s is None:
            failed[f.wheel] = True
            deficit = span_deficit(sc.wheels.gs_B, active_wheels(failed, list(sc.wheels.backup)))
            if deficit is not None:
                return (f"{sc.name}: from t = {f.start_s:g} s (faults.{sc.faults.index(f)}, wheel {f.wheel}) {deficit}:"
                        " the controllers fly the torque those wheels can give (least squares), the other axis drifts")
    return None


def _run_and_report(sc, kind: str, csv: Path | None, plot: Path | None, trust_zip: bool = False,
                    inputs: dict | None = None) -> None:
    from attitude_rl.dynamics.plant import SimulationDiverged
    from attitude_rl.experiments.evaluate import run_evaluation
    from attitude_rl.policy.manifest import PolicyError

    _distinct(inputs or {}, {"--csv": csv, "--plot": plot})
    _writable(csv, "--csv")
    _writable(plot, "--plot")
    _figure_format(plot, "--plot")

    duration = sc.simulation.duration_s
    with Progress(_bold_column("{task.description}"), BarColumn(), TextColumn("t = {task.completed:.0f} s"),
                  TimeRemainingColumn(), console=err_console, transient=True) as bar:
        task = bar.add_task(f"{sc.name} / {kind}", total=duration)
        try:
            ev = run_evaluation(kind, sc, progress=lambda t: bar.update(task, completed=t), trust_zip=trust_zip)
        except (PolicyError, SimulationDiverged, ValueError) as exc:
            _fail(str(exc))
    s, traj = ev.summary, ev.trajectory
    console.print(summary_table([s], title=f"{sc.name}: {ev.controller}, {duration:g} s"))
    if (lost := axes_lost_to_faults(sc)) is not None:
        _say("note", "yellow", lost)
    for e in traj.events:
        backup = f", backup RW{e['backup']} activated" if e["backup"] is not None else ""
        who = "oracle (told the truth)" if kind.endswith("-oracle") else "FDIR"
        console.print(f"{who}: RW{e['wheel']} declared failed at t = {e['t_s']:.1f} s{backup}")
    if s.false_alarms:
        console.print(f"false alarm: {s.false_alarms} declaration{'s' if s.false_alarms > 1 else ''} before the fault"
                      f"{'' if s.fault_time_s is None else f' at t = {s.fault_time_s:g} s'}, the first at t = "
                      f"{s.first_false_alarm_s:.1f} s")
    if s.detection_delay_s is not None:
        console.print(f"detection delay: {s.detection_delay_s:.1f} s after the fault at t = {s.fault_time_s:g} s")
    if csv is not None:
        console.print(f"CSV written: {traj.to_csv(csv)}")
    if plot is not None:
        traj.plot(plot)
        console.print(f"figure written: {plot}")


@app.command()
def evaluate(
    controller: str = typer.Option(..., "--controller", "-c",
                                   help="pd, pd-fdir, pd-oracle, pid-fdir, pid-oracle, a shipped policy (ppo, a2c, "
                                        "td3, td3hd) or a policy file NAME.npz (with NAME.json) or a training run "
                                        "folder"),
    scenario: Path = typer.Option(..., "--scenario", "-s", help="scenario YAML file"),
    csv: Path | None = typer.Option(None, "--csv", help="write the telemetry CSV here"),
    plot: Path | None = typer.Option(None, "--plot",
                                      help="write a figure here (PNG; the suffix picks another: .svg, .pdf, ...)"),
    trust_policy_file: bool = typer.Option(False, "--trust-policy-file",
                                           help="fly an SB3 NAME.zip as it is: SB3's loader unpickles it, which "
                                                "can run code from the file (prefer `attitude-rl export`)"),
) -> None:
    """Run one controller, classical or learned, on SCENARIO; same summary and CSV columns as simulate."""
    sc = _load(scenario)
    inputs = {"the scenario": _scenario_path(scenario)}
    if Path(controller).suffix in (".npz", ".json", ".zip"):
        inputs["--controller"] = Path(controller)
    _run_and_report(sc, controller, csv, plot, trust_zip=trust_policy_file, inputs=inputs)
