"""``attitude-rl paper``: the paper's comparison (or a vehicle's), its tables printed from what
:func:`attitude_rl.experiments.paper.paper` wrote."""

from __future__ import annotations

from pathlib import Path

import typer
from rich.progress import BarColumn, Progress, TextColumn
from rich.table import Table

from attitude_rl.cli.common import (
    SUMMARY_COLUMNS,
    _bold_column,
    _fail,
    _fmt,
    _interrupted_code,
    _load,
    _names,
    _say,
    _scenario_path,
    _writable,
    app,
    console,
    err_console,
    summary_table,
)


def paper_table(results, title: str) -> Table:
    seeds = []
    for r in results:
        st = r.seed_stats()
        seeds.append("-" if st is None else f"{st[0]:.3g} +- {st[1]:.2g} (n={st[2]})")
    return summary_table([r.summary for r in results], title, extra={"RMS post over seeds (deg)": seeds})


def ensemble_table(results, title: str) -> Table:
    """Mean [95 % interval] of each metric over the ensemble, per controller."""
    from attitude_rl.experiments.ensemble import ENSEMBLE_METRICS

    heads = dict((k, c) for c, k in SUMMARY_COLUMNS)
    table = Table(title=title)
    table.add_column("controller", justify="right")
    keys = [k for k in ENSEMBLE_METRICS if k in heads]
    for k in keys:
        table.add_column(heads[k], justify="right")
    for r in results:
        cells = []
        for k in keys:
            st = r.ensemble[k]
            count = "" if st.n_finite == st.n else f" ({st.n_finite}/{st.n})"
            cells.append("never" if st.n_finite == 0 else f"{_fmt(st.mean, digits=3)} [{_fmt(st.low, digits=3)}, "
                                                       f"{_fmt(st.high, digits=3)}]{count}")
        table.add_row(r.name, *cells)
    return table


def paired_table(results, title: str) -> Table:
    """Each controller against the reference on the same ensemble members: mean relative difference [95 %
    interval] and the members where it is lower."""
    from attitude_rl.analysis.report import PAIRED_METRICS, paired_cell

    heads = dict((k, c) for c, k in SUMMARY_COLUMNS)
    table = Table(title=title)
    table.add_column("controller", justify="right")
    for k in PAIRED_METRICS:
        table.add_column(heads.get(k, k), justify="right")
    for r in results:
        if not r.paired:
            continue
        cells = [paired_cell(r.paired.get(k)) for k in PAIRED_METRICS]
        table.add_row(r.name, *cells)
    return table


@app.command()
def paper(
    out: Path = typer.Option(Path("out/paper"), "--out", help="output folder"),
    quick: bool = typer.Option(False, "--quick", help="shortened horizon for tests (the faults and 300 s after)"),
    ensemble: int = typer.Option(32, "--ensemble", min=0, max=4096,
                                 help="variations of the paper case flown beside it (0: the paper case only)"),
    scenario: Path | None = typer.Option(None, "--scenario", "-s",
                                         help="the same comparison for this vehicle's scenario (default: the paper's)"),
    controllers: list[str] = typer.Option([], "--controllers",
                                          help="controllers (comma-separated or repeated; default: all for the paper "
                                               "scenario, pd, pd-fdir, pid-fdir, pid-oracle for another)"),
) -> None:
    """The paper's comparison: pd, pd-fdir, pid-fdir and the shipped PPO, A2C, TD3, TD3-HD and flight-mode TD3-HD
    policies on the paper scenario and an ensemble of its variations; tables, the paper's figures per controller,
    a comparison figure, metrics.csv/json, ensemble.csv, ensemble_paired.csv (each controller against pid-fdir,
    member by member) and report.html."""
    from attitude_rl.dynamics.plant import SimulationDiverged
    from attitude_rl.experiments.ensemble import EnsembleSpec
    from attitude_rl.experiments.evaluate import make_any_controller
    from attitude_rl.experiments.paper import PAIRED_REFERENCE, available_controllers, paper_scenario
    from attitude_rl.experiments.paper import paper as run_and_write

    file = None if scenario is None else _scenario_path(scenario)
    names = tuple(_names(controllers, "--controllers")) if controllers else None
    if file is not None or names:
        sc = _load(file) if file is not None else paper_scenario()
        if quick:
            try:
                sc = paper_scenario(True, file)
            except ValueError as exc:
                _fail(f"--quick with {file}: {exc}")
        for name in names or ():
            try:  # a policy that cannot fly this vehicle (another wheel count, observation) is refused here
                make_any_controller(name, [sc])
            except (ValueError, FileNotFoundError) as exc:
                _fail(f"--controllers {name}: {exc}")
    _writable(out, "--out", folder=True)
    with Progress(_bold_column("{task.description}"), BarColumn(), TextColumn("{task.completed}/{task.total}"),
                  console=err_console, transient=True) as bar:
        n_ctrl = len(available_controllers(names)[0]) if names else len(available_controllers()[0])
        task = bar.add_task(f"paper: {n_ctrl} controllers x {1 + ensemble} runs", total=2)
        stages = {"simulations": 0, "outputs": 1}
        try:
            run = run_and_write(out, quick, EnsembleSpec(size=ensemble),
                                progress=lambda stage: bar.update(task, completed=stages[stage], description=stage),
                                scenario_file=file, controllers=names)
        except SimulationDiverged as exc:
            _fail(f"the simulation diverged: {exc}")
        except KeyboardInterrupt:  # every output is written whole or not at all (files.write_atomic)
            _say("interrupted", "yellow", f"nothing half-written in {out}; rerun the same command")
            raise typer.Exit(code=_interrupted_code()) from None
    for m in run.missing:
        _say("warning", "yellow", f"no shipped policy for {m} (policies/{m}.npz); skipped")
    sc = run.scenario
    console.print(paper_table(run.results, title=f"{sc.name}, {sc.simulation.duration_s:g} s: the paper case"))
    if ensemble:
        console.print(ensemble_table(run.results, title=f"{sc.name}: ensemble of {ensemble} variations, mean "
                                                        "[95 % interval]"))
        if any(r.paired for r in run.results):
            console.print(paired_table(run.results, title=f"{sc.name}: ensemble, member by member against "
                                                          f"{PAIRED_REFERENCE}: mean relative difference [95 % "
                                                          "interval], members lower"))
    console.print(f"written to {out}: report.html, metrics.csv, metrics.json, "
                  + ("ensemble.csv, ensemble_paired.csv, " if ensemble else "")
                  + f"comparison_error_angle.png and {2 * len(run.results)} per-controller figures "
                  f"({run.wall_s:.1f} s)")
