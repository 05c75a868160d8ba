"""``attitude-rl ship``: the best seed of training runs, exported, with every seed's record."""

from __future__ import annotations

from pathlib import Path

import typer

from attitude_rl.cli.common import (
    CHECKPOINT_HELP,
    SELECT_HELP,
    Algo,
    CheckpointRule,
    Selection,
    _distinct,
    _fail,
    _fmt,
    _writable,
    app,
    console,
)


@app.command()
def ship(
    algo: Algo = typer.Option(..., "--algo", help="algorithm of the runs"),
    runs: list[Path] = typer.Argument(..., help="training run folders (one per seed)"),
    policies: Path | None = typer.Option(None, "--policies",
                                         help="destination (default, in a source checkout only: its policies/)"),
    select: Selection = typer.Option(Selection.paper, "--select", help=SELECT_HELP),
    checkpoint: CheckpointRule = typer.Option(CheckpointRule.final, "--checkpoint", help=CHECKPOINT_HELP),
    with_seeds: bool = typer.Option(False, "--with-seeds",
                                    help="also every seed's policy as POLICIES/seeds/ALGO-sSEED.npz + .json"),
) -> None:
    """Evaluate each seed's run on the scenario it trained for; ship the best as policies/ALGO.npz + ALGO.json."""
    from attitude_rl.dynamics.plant import SimulationDiverged
    from attitude_rl.experiments.evaluate import POLICY_DIR
    from attitude_rl.experiments.ship import ship as ship_runs
    from attitude_rl.policy.manifest import PolicyError
    from attitude_rl.resources import IN_CHECKOUT

    if policies is None and not IN_CHECKOUT:
        _fail(f"--policies: give the destination folder; the default is the installed package's own {POLICY_DIR}, "
              "whose shipped policies `evaluate` and `paper` fly (ship into it from a source checkout)")
    _writable(policies or POLICY_DIR, "--policies", folder=True)
    dest = Path(policies or POLICY_DIR)
    inputs = {f"{r}/{name}": Path(r) / name for r in runs for name in ("policy.npz", "model.zip", "policy.json",
                                                                        "manifest.json")}
    outputs = {f"--policies {dest}/{algo.value}{ext}": dest / f"{algo.value}{ext}" for ext in (".npz", ".zip", ".json")}
    _distinct(inputs, outputs)  # shipping a run onto its own files would replace what it reads
    try:
        man = ship_runs(algo.value, runs, None, policies or POLICY_DIR, select.value, with_seeds=with_seeds,
                        checkpoint=checkpoint.value)
    except (PolicyError, ValueError, FileNotFoundError, SimulationDiverged) as exc:
        _fail(str(exc))
    for e in man["seeds"]:
        v = e.get("validation")
        console.print(f"seed {e['seed']}: RMS post {_fmt(e['metrics']['rms_post_deg'])} deg, "
                      f"RMS pre {_fmt(e['metrics']['rms_pre_deg'])} deg"
                      + (f"; tuning cases: success {v['success_rate']:.3f}, RMS post over the "
                         f"{v['cases_solved_by_every_seed']} solved by every seed "
                         f"{_fmt(v['rms_post_mean_deg_solved_by_every_seed'])} deg" if v else "")
                      + (f"; checkpoint at {c['steps']:,} steps (validation mean "
                         f"{_fmt(c['validation_rms_post_mean_deg'])} deg)" if (c := e.get("checkpoint")) else "")
                      + f" ({e['run']})")
    console.print(f"shipped seed {man['seed']} -> {(policies or POLICY_DIR) / (algo.value + '.npz')}")
