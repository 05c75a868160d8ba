"""``attitude-rl``: the one entry point. Bad input exits with code 2 and a message, never a traceback."""

from __future__ import annotations

import math
from enum import Enum
from pathlib import Path

import typer
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn
from rich.table import Table

from attitude_rl.config import ScenarioError, load_scenario

app = typer.Typer(add_completion=False, no_args_is_help=True,
                  help="Fault-tolerant spacecraft attitude control: truth model, classical and RL controllers.")
console = Console()
err_console = Console(stderr=True)


class ControllerKind(str, Enum):
    pd = "pd"
    pd_fdir = "pd-fdir"
    pd_oracle = "pd-oracle"


@app.callback()
def _main() -> None:
    """Fault-tolerant spacecraft attitude control with deep reinforcement learning."""


def _fmt(x, unit: str = "", digits: int = 4) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    if isinstance(x, float) and math.isinf(x):
        return "not settled"
    return f"{x:.{digits}g}{unit}"


def summary_table(summaries, title: str) -> Table:
    table = Table(title=title)
    for col in ("controller", "RMS pre (deg)", "max pre (deg)", "RMS post (deg)", "max post (deg)",
                "settle post (s)", "peak |Omega| (rpm)", "detection delay (s)"):
        table.add_column(col, justify="right")
    for s in summaries:
        table.add_row(s.controller, _fmt(s.rms_pre_deg), _fmt(s.max_pre_deg), _fmt(s.rms_post_deg),
                      _fmt(s.max_post_deg), _fmt(s.settle_post_s), _fmt(s.peak_wheel_speed_rpm),
                      _fmt(s.detection_delay_s))
    return table


def _fail(message: str) -> None:
    err_console.print(f"[bold red]error:[/] {message}", highlight=False)
    raise typer.Exit(code=2)


@app.command()
def simulate(
    scenario: Path = typer.Argument(..., help="scenario YAML file"),
    controller: ControllerKind | None = typer.Option(None, "--controller", "-c",
                                                     help="override the scenario's controller.kind"),
    csv: Path | None = typer.Option(None, "--csv", help="write the telemetry CSV here"),
    plot: Path | None = typer.Option(None, "--plot", help="write a PNG figure here"),
) -> None:
    """Run SCENARIO in closed loop with a classical controller; print the pointing summary."""
    from attitude_rl.analysis.metrics import summarize
    from attitude_rl.dynamics.plant import SimulationDiverged
    from attitude_rl.experiments.simulate import run_closed_loop

    try:
        sc = load_scenario(scenario)
    except ScenarioError as exc:
        _fail(str(exc))
    kind = controller.value if controller is not None else sc.controller.kind
    duration = sc.simulation.duration_s
    with Progress(TextColumn("[bold]{task.description}"), BarColumn(), TextColumn("t = {task.completed:.0f} s"),
                  TimeRemainingColumn(), console=err_console, transient=True) as bar:
        task = bar.add_task(f"{sc.name} / {kind}", total=duration)
        try:
            traj = run_closed_loop(sc, kind, progress=lambda t: bar.update(task, completed=t))
        except SimulationDiverged as exc:
            _fail(str(exc))
    s = summarize(traj)
    console.print(summary_table([s], title=f"{sc.name}: {kind}, {duration:g} s"))
    for ev in traj.events:
        backup = f", backup RW{ev['backup']} activated" if ev["backup"] is not None else ""
        who = "oracle (told the truth)" if kind == "pd-oracle" else "FDIR"
        console.print(f"{who}: RW{ev['wheel']} declared failed at t = {ev['t_s']:.1f} s{backup}")
    if s.detection_delay_s is not None:
        console.print(f"detection delay: {s.detection_delay_s:.1f} s after the fault at t = {s.fault_time_s:g} s")
    if csv is not None:
        console.print(f"CSV written: {traj.to_csv(csv)}")
    if plot is not None:
        traj.plot(plot)
        console.print(f"figure written: {plot}")


class Algo(str, Enum):
    ppo = "ppo"
    a2c = "a2c"
    td3 = "td3"
    td3hd = "td3hd"


CONFIG_DIR = Path(__file__).resolve().parents[2] / "configs"


@app.command()
def train(
    algo: Algo = typer.Option(..., "--algo", help="algorithm"),
    config: Path | None = typer.Option(None, "--config", help="training config YAML (default configs/ALGO.yaml)"),
    seed: int = typer.Option(0, "--seed"),
    steps: int | None = typer.Option(None, "--steps", help="total env steps (default: the config's)"),
    out: Path | None = typer.Option(None, "--out", help="output folder (default runs/ALGO-sSEED)"),
    resume: bool = typer.Option(False, "--resume", help="continue from the latest checkpoint in OUT"),
    no_her: bool = typer.Option(False, "--no-her", help="TD3-HD ablation: no HER (plain env)"),
    no_dwc: bool = typer.Option(False, "--no-dwc", help="TD3-HD ablation: TD3's actor loss"),
    shared_actor: bool = typer.Option(False, "--shared-actor", help="TD3-HD ablation: one actor network"),
    no_redistribution: bool = typer.Option(False, "--no-redistribution", help="TD3-HD ablation: no eq. 7 layer"),
) -> None:
    """Train ALGO with TensorBoard logs, periodic evaluation on the paper's fault case and checkpoints."""
    from attitude_rl.agents.factory import Ablations
    from attitude_rl.config.train import load_train_config
    from attitude_rl.experiments.train import TrainingInterrupted, run_training

    config = config or CONFIG_DIR / f"{algo.value}.yaml"
    try:
        cfg = load_train_config(config)
    except ScenarioError as exc:
        _fail(str(exc))
    if cfg.algo != algo.value:
        _fail(f"{config}: algo is {cfg.algo!r} but --algo {algo.value} was given")
    out = out or Path("runs") / f"{algo.value}-s{seed}"
    ablations = Ablations(no_her=no_her, no_dwc=no_dwc, shared_actor=shared_actor,
                          no_redistribution=no_redistribution)
    if algo.value != "td3hd" and any(ablations.__dict__.values()):
        _fail("--no-her, --no-dwc, --shared-actor and --no-redistribution apply to --algo td3hd only")
    try:
        manifest = run_training(cfg, out, seed=seed, steps=steps, resume=resume, ablations=ablations,
                                config_file=str(config))
    except TrainingInterrupted as exc:
        err_console.print(f"[yellow]{exc}[/]; continue with --resume", highlight=False)
        raise typer.Exit(code=130) from None
    except (FileNotFoundError, ScenarioError, TypeError, ValueError) as exc:
        _fail(str(exc))
    ev = manifest["eval"]
    console.print(f"{algo.value}: {manifest['num_timesteps']} steps in {manifest['wall_time_s']:.1f} s -> {out}")
    console.print("evaluation on the fault case: " + ", ".join(f"{k} = {v:.4g}" for k, v in ev.items()))


def main() -> None:  # pragma: no cover
    app()


if __name__ == "__main__":  # pragma: no cover
    main()
