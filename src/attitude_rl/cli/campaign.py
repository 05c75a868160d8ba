"""``attitude-rl campaign``: Monte Carlo fault campaigns on Ray; the summary tables printed from what
:func:`attitude_rl.experiments.campaign.run_campaign` wrote."""

from __future__ import annotations

import math
from pathlib import Path

import typer
from rich.table import Table

from attitude_rl.cli.common import (
    MAX_CAMPAIGN_RUNS,
    _fail,
    _fmt,
    _load,
    _names,
    _resumable,
    _same_file_twice,
    _scenario_path,
    _seeds,
    _writable,
    app,
    console,
)


def _campaign_names(controllers: list[str], scenarios: list[Path], success_window_s: float):
    """The campaign's controllers and scenario paths (as its cases read them), or exit 2."""
    from attitude_rl.experiments.evaluate import SHIPPED, controller_names, policy_file

    ctrls = _names(controllers, "--controllers")
    files = [str(_scenario_path(p)) for p in _names([str(s) for s in scenarios], "--scenarios")]
    _same_file_twice(files, "--scenarios", "its cases would count twice")
    if not (math.isfinite(success_window_s) and success_window_s > 0):
        _fail(f"--success-window-s: a positive number of seconds expected, got {success_window_s:g}")
    for c in ctrls:
        if c not in controller_names() and not c.endswith(".npz"):
            _fail(f"--controllers: unknown controller {c!r}; allowed: {', '.join(controller_names())} or NAME.npz")
        if (c in SHIPPED and not policy_file(c).exists()) or (c.endswith(".npz") and not Path(c).exists()):
            _fail(f"--controllers: no policy file for {c!r}")
    return ctrls, files


@app.command()
def campaign(
    controllers: list[str] = typer.Option(["pd", "pd-fdir", "pid-fdir", "pid-oracle", "td3hd"], "--controllers",
                                          help="controllers (comma-separated or repeated)"),
    scenarios: list[Path] = typer.Option(..., "--scenarios", help="scenario files (comma-separated or repeated)"),
    seeds: list[str] = typer.Option(["0"], "--seeds", help="Monte Carlo seeds (comma-separated or repeated)"),
    runs: int = typer.Option(100, "--runs", min=1, max=MAX_CAMPAIGN_RUNS,
                             help="Monte Carlo cases; every controller flies each"),
    address: str | None = typer.Option(None, "--address", help="Ray cluster address (default: local Ray)"),
    out: Path = typer.Option(Path("out/campaign"), "--out", help="output folder (campaign.csv, figure)"),
    duration_s: float | None = typer.Option(None, "--duration-s", help="horizon of each run (default: the "
                                                                        "scenario's)"),
    success_window_s: float = typer.Option(300.0, "--success-window-s",
                                           help="success: inside the requirement within this time after the fault, "
                                                "held"),
    requirement_deg: float = typer.Option(0.25, "--requirement-deg",
                                          help="pointing requirement of success (deg; the paper's 0.25); the summary "
                                               "also reports 0.25 and 0.01"),
) -> None:
    """Monte Carlo over random fault wheel, kind, time and initial attitude, as Ray tasks; resumable."""
    from attitude_rl.experiments.campaign import CampaignSpec, run_campaign_with_report

    ctrls, files = _campaign_names(controllers, scenarios, success_window_s)
    if not (math.isfinite(requirement_deg) and 0 < requirement_deg < 180):
        _fail(f"--requirement-deg: a pointing requirement above 0 and below 180 deg expected, got {requirement_deg:g}")
    scs = [_load(f) for f in files]
    if duration_s is not None:
        for f, sc in zip(files, scs, strict=True):
            try:
                sc.simulation.with_duration(duration_s)
            except ValueError as exc:
                _fail(f"--duration-s {duration_s:g} with {f}: {exc}")
    seed_list = tuple(_seeds(seeds))
    for option, given in (("--seeds", seed_list), ("--scenarios", files)):
        if runs < len(given):  # case k takes seeds[k % n] and scenarios[k % m]: the rest would never be flown
            _fail(f"--runs {runs}: fewer cases than the {len(given)} {option} given (case k takes entry k modulo "
                  f"{len(given)}): {', '.join(map(str, given[runs:]))} would never be flown; raise --runs to at "
                  f"least {len(given)} or give fewer")
    spec = CampaignSpec(tuple(ctrls), tuple(files), seed_list, runs, duration_s, success_window_s=success_window_s,
                        requirement_deg=requirement_deg)
    _writable(out, "--out", folder=True)
    _, report, written = _resumable("campaign", "runs",
                                    lambda progress: run_campaign_with_report(spec, out, address,
                                                                              progress=progress),
                                    f"finished runs are in {out / 'campaign.csv'}")
    _campaign_report(report, spec, files, written)


def _campaign_report(report, spec, files: list[str], written: list[Path]) -> None:
    """The campaign's tables (per requirement; paired against pid-fdir), as run_campaign wrote them beside its
    rows."""
    from attitude_rl.analysis.campaign_summary import PAIRED_REFERENCE

    ctrls, runs = spec.controllers, spec.runs
    table = Table(title=f"campaign: {runs} cases x {len(ctrls)} controllers over {len(files)} scenario files")
    for col in ("requirement (deg)", "controller", "runs", "success rate [95% CI]", "success on feasible [95% CI]",
                "time inside, mean", "recovery median (s)", "RMS post mean [95% CI] (deg)",
                "max post mean [95% CI] (deg)", "effort mean (N m s)", "torque TV mean (N m/s)", "diverged",
                f"vs {PAIRED_REFERENCE}: only it / only {PAIRED_REFERENCE} solves (McNemar p)",
                "momentum budget = oracle"):
        table.add_column(col, justify="right")
    for s in report.summary:
        table.add_row(f"{s['requirement_deg']:g}", s["controller"], str(s["runs"]),
                      f"{s['success_rate']:.2f} [{s['success_ci_low']:.2f}, {s['success_ci_high']:.2f}]",
                      (f"{s['success_rate_feasible']:.2f} [{s['feasible_ci_low']:.2f}, {s['feasible_ci_high']:.2f}] "
                       f"({s['feasible_runs']} cases)" if s["feasible_runs"] else "- (no pid-oracle)"),
                      _fmt(s["inside_mean"]), _fmt(s["settle_post_median_s"]),
                      f"{_fmt(s['rms_post_mean_deg'])} [{_fmt(s['rms_post_ci_low'])}, {_fmt(s['rms_post_ci_high'])}]",
                      f"{_fmt(s['max_post_mean_deg'])} [{_fmt(s['max_post_ci_low'])}, {_fmt(s['max_post_ci_high'])}]",
                      _fmt(s["effort_mean_nms"]), _fmt(s["torque_tv_mean_nm_per_s"]), str(s["diverged"]),
                      "-" if math.isnan(s["paired_mcnemar_p"]) else
                      f"{s['paired_wins']} / {s['paired_losses']} (p = {s['paired_mcnemar_p']:.2g})",
                      "-" if math.isnan(s["budget_agrees_oracle"]) else f"{s['budget_agrees_oracle']:.2f}")
    console.print(table)
    if report.paired:
        pt = Table(title=f"paired with {PAIRED_REFERENCE} over the cases both solve: controller - {PAIRED_REFERENCE}")
        for col in ("controller", "fault kind", "metric", "cases", "mean difference [95% CI]", "lower / higher"):
            pt.add_column(col, justify="right")
        for p in report.paired:
            if p["fault_kind"] == "all":
                pt.add_row(p["controller"], p["fault_kind"], p["metric"], str(p["cases"]),
                           f"{_fmt(p['mean_diff'])} [{_fmt(p['ci_low'])}, {_fmt(p['ci_high'])}]",
                           f"{p['wins']} / {p['losses']}")
        console.print(pt)
    console.print("written: " + ", ".join(map(str, written)))
