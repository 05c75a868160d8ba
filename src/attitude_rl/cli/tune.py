"""``attitude-rl tune``: ``pid-fdir``'s gains for a vehicle, checked on cases it was not tuned on."""

from __future__ import annotations

from pathlib import Path

import typer
from rich.table import Table

from attitude_rl.cli.common import (
    MAX_CAMPAIGN_RUNS,
    _distinct,
    _fail,
    _load,
    _resumable,
    _scenario_path,
    _seeds,
    _writable,
    app,
    console,
)


@app.command()
def tune(
    scenario: Path = typer.Option(..., "--scenario", "-s", help="scenario YAML file of the vehicle"),
    out: Path = typer.Option(..., "--out", help="the scenario written with the tuned controller.pid block"),
    controller: str = typer.Option("pid-fdir", "--controller", help="controller to tune: pid-fdir or pid-oracle"),
    seeds: list[str] = typer.Option(["100,101,102"], "--seeds", help="tuning seeds (never used for reporting)"),
    cases: int = typer.Option(24, "--cases", min=1, max=MAX_CAMPAIGN_RUNS, help="tuning cases"),
    check_seeds: list[str] = typer.Option(["200,201"], "--check-seeds",
                                          help="seeds of the check cases (derived vs tuned, not tuned on)"),
    check_cases: int = typer.Option(16, "--check-cases", min=1, max=MAX_CAMPAIGN_RUNS, help="check cases"),
    duration_s: float | None = typer.Option(None, "--duration-s", help="horizon of each case (default: the "
                                                                        "scenario's)"),
    address: str | None = typer.Option(None, "--address", help="Ray cluster address (default: this process)"),
) -> None:
    """Tune CONTROLLER's gains for the vehicle of SCENARIO on fault cases drawn around it, starting from the
    vehicle-derived defaults; write the scenario with the tuned block; print derived vs tuned on check cases.
    Resumable: the work is kept in OUT.tune/."""
    from attitude_rl.experiments.tune import TUNABLE, TuneSpec, run_tune, tuned_yaml

    if controller not in TUNABLE:
        _fail(f"--controller {controller!r}: tune tunes {', '.join(TUNABLE)}")
    path = _scenario_path(scenario)
    sc = _load(path)
    if duration_s is not None:
        try:
            sc.simulation.with_duration(duration_s)
        except ValueError as exc:
            _fail(f"--duration-s {duration_s:g} with {path}: {exc}")
    seed_list, check_list = tuple(_seeds(seeds)), tuple(_seeds(check_seeds, "--check-seeds"))
    if both := sorted(set(seed_list) & set(check_list)):
        _fail(f"--check-seeds {both} are also tuning seeds: the check must fly cases it did not tune on")
    work = out.with_name(out.name + ".tune")
    _distinct({"--scenario": path}, {"--out": out})
    _writable(out, "--out")
    import hashlib

    spec = TuneSpec(scenario=str(path), scenario_sha256=hashlib.sha256(path.read_bytes()).hexdigest(),
                    controller=controller, seeds=seed_list, cases=cases,
                    check_seeds=check_list, check_cases=check_cases, duration_s=duration_s)
    result = _resumable("tune", "candidates", lambda progress: run_tune(spec, work, sc, address, progress=progress),
                        f"finished candidates are in {work / 'tuning.csv'}")
    from attitude_rl.files import write_atomic

    command = (f"attitude-rl tune --scenario {scenario} --controller {controller} --seeds "
               f"{','.join(map(str, seed_list))} --cases {cases}")
    write_atomic(out, tuned_yaml(path.read_text(), result.written, command).encode())
    table = Table(title=f"{controller} on {sc.name}: {check_cases} check cases (seeds "
                        f"{','.join(map(str, check_list))}), not tuned on")
    for col in ("gains", "K_nm", "P_nms", "Ki", "integral_limit", "success 0.25 deg", "success 0.01 deg",
                "mean RMS post (deg)"):
        table.add_column(col, justify="right")
    for name, cand in (("derived", result.derived), ("tuned", result.tuned)):
        c = result.check[name]
        table.add_row(name, *(f"{cand[k]:.4g}" for k in ("K_nm", "P_nms", "Ki", "integral_limit")),
                      f"{c['success']:.3f}", f"{c['success_0p01']:.3f}", f"{c['rms_post_deg']:.4g}")
    console.print(table)
    kept = " (the tuned gains did worse on the check cases: the derived ones written)" if result.kept_derived else ""
    console.print(f"written: {out}{kept}")
