"""``attitude-rl sweep``: trainings as Ray tasks, one core each, resumable, then ``ship``."""

from __future__ import annotations

from pathlib import Path

import typer
from rich.table import Table

from attitude_rl.cli.common import (
    CHECKPOINT_HELP,
    SELECT_HELP,
    CheckpointRule,
    Selection,
    _fail,
    _fmt,
    _interrupted_code,
    _names,
    _say,
    _scenario_option,
    _seeds,
    _task_checks_or_fail,
    _writable,
    app,
    console,
    err_console,
)
from attitude_rl.config import ScenarioError
from attitude_rl.config.train import ALGOS, MAX_STEPS


@app.command()
def sweep(
    algos: list[str] = typer.Option(["td3hd", "td3"], "--algos", help="algorithms (comma-separated or repeated)"),
    seeds: list[str] = typer.Option(["0", "1", "2"], "--seeds", help="training seeds (comma-separated or repeated)"),
    steps: int | None = typer.Option(None, "--steps", min=1, max=MAX_STEPS,
                                     help="env steps per run (default: the config's)"),
    config: Path | None = typer.Option(None, "--config",
                                       help="training config file (a sweep of one algorithm) or a folder of ALGO.yaml "
                                            "files"),
    out: Path = typer.Option(Path("runs"), "--out", help="folder of the runs (OUT/ALGO-sSEED)"),
    address: str | None = typer.Option(None, "--address", help="Ray cluster address (default: local Ray)"),
    policies: Path | None = typer.Option(None, "--policies", help="ship into this folder (default: OUT/policies)"),
    ship_runs: bool = typer.Option(True, "--ship/--no-ship", help="ship each algorithm's best seed at the end"),
    select: Selection = typer.Option(Selection.paper, "--select", help=SELECT_HELP),
    checkpoint: CheckpointRule = typer.Option(CheckpointRule.final, "--checkpoint", help=CHECKPOINT_HELP),
    scenario: Path | None = typer.Option(None, "--scenario", help="train every run for this scenario instead of the "
                                                                  "configs' (the configs otherwise as they are)"),
) -> None:
    """Train algorithms x seeds as Ray tasks (one core each), resumable: a rerun skips finished runs and resumes
    unfinished ones from their checkpoints; then ship each algorithm's best seed."""
    from rich.live import Live

    from attitude_rl.experiments.checkpoints import RunLock, RunLocked
    from attitude_rl.experiments.sweep import plan, run_sweep, ship_all
    from attitude_rl.experiments.workers import RayUnavailable

    names = _names(algos, "--algos")
    for a in names:
        if a not in ALGOS:
            _fail(f"--algos: unknown algorithm {a!r}; allowed: {', '.join(ALGOS)}")
    _writable(out, "--out", folder=True)
    _writable(policies, "--policies", folder=True)
    seed_list = _seeds(seeds)
    try:
        runs = plan(names, seed_list, out, steps, config, _scenario_option(scenario))
    except ValueError as exc:
        _fail(f"--config: {exc}")
    except ScenarioError as exc:
        _fail(str(exc))
    _task_checks_or_fail(runs)

    def table(progress) -> Table:
        t = Table(title=f"sweep: {len(runs)} runs into {out}")
        for col in ("run", "state", "steps", "env-steps/s", "eval RMS post (deg)"):
            t.add_column(col, justify="right")
        for r, p in zip(runs, progress, strict=True):
            t.add_row(r.name, p["state"], f"{p['steps']:,}/{p['total']:,}", _fmt(p.get("env_steps_per_s")),
                      _fmt(p.get("eval_rms_post_fault_deg")))
        return t

    with Live(console=err_console, auto_refresh=False) as live:
        try:
            with RunLock(out, "a sweep"):  # (each run's folder is locked by its training task too)
                final = run_sweep(runs, address, on_progress=lambda rs, pr: live.update(table(pr), refresh=True))
        except (RayUnavailable, RunLocked) as exc:
            _fail(str(exc))
        except KeyboardInterrupt:
            _say("interrupted", "yellow", f"checkpoints are in {out}/*/checkpoints; rerun the same command to resume")
            raise typer.Exit(code=_interrupted_code()) from None
    console.print(table(final))
    if ship_runs:
        for algo, man in ship_all(runs, policies or out / "policies", selection=select.value,
                                  checkpoint=checkpoint.value).items():
            console.print(f"{algo}: shipped seed {man['seed']} -> {(policies or out / 'policies') / (algo + '.npz')}")
