"""``attitude-rl paper``: the paper's comparison (section 6) in one command, in numbers.

Runs the paper scenario (8000 s, RW0 unresponsive at 3000 s) for ``pd``, ``pd-fdir``, ``pid-fdir`` and the
shipped PPO, A2C, TD3, TD3-HD and flight-mode TD3-HD policies in closed loop (the same loop, sensors and metrics
for all), each controller flying the paper case and an ensemble of its seeded variations
(:mod:`attitude_rl.experiments.ensemble`) as one batch, the controllers in parallel processes. It writes per
controller the paper's "error metrics" and "torque history" figures (the paper case), one comparison figure,
``metrics.csv`` / ``metrics.json`` (the paper case), ``ensemble.csv`` (mean and 95 % interval of each metric over
the ensemble), ``ensemble_paired.csv`` (each controller against ``pid-fdir`` member by member: the mean difference
and its interval, members lower and higher) and a self-contained ``report.html``. The spread over training seeds
comes from each policy's manifest (``attitude-rl ship``).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from attitude_rl.analysis.metrics import PointingSummary, json_safe
from attitude_rl.config import load_scenario
from attitude_rl.config.scenario import Scenario
from attitude_rl.experiments.ensemble import (
    EnsembleSpec,
    MetricStats,
    PairedStats,
    ensemble_scenarios,
    ensemble_stats,
    ensemble_values,
    paired_stats,
)
from attitude_rl.experiments.evaluate import (
    DIRECT,
    DIRECT_GUIDED,
    FLIGHT,
    LEARNED,
    SHIPPED,
    make_any_controller,
    policy_file,
    summarize_run,
)
from attitude_rl.experiments.simulate import run_closed_loop_batch
from attitude_rl.experiments.trajectory import Trajectory
from attitude_rl.experiments.workers import process_pool
from attitude_rl.files import write_csv_atomic, write_text_atomic
from attitude_rl.resources import PAPER_SCENARIO

# the paper's own comparison first (its PD and the four direct learners), then the project's extensions
PAPER_CONTROLLERS = ("pd", *DIRECT, *DIRECT_GUIDED, "pd-fdir", "pid-fdir", *LEARNED, *FLIGHT)
PAIRED_REFERENCE = "pid-fdir"  # ensemble_paired.csv: every controller against the strongest classical one
QUICK_DURATION_S = 3600.0  # --quick: the faults (3000 +- 300 s in the ensemble) and 300 s after the last


@dataclass
class ControllerResult:
    name: str
    summary: PointingSummary
    trajectory: Trajectory
    manifest: dict | None = None  # learned controllers: the shipped policy's manifest
    figures: dict[str, Path] = field(default_factory=dict)
    ensemble: dict[str, MetricStats] = field(default_factory=dict)  # metric -> stats over the ensemble
    members: dict[str, np.ndarray] = field(default_factory=dict)  # metric -> value on each ensemble member
    paired: dict[str, PairedStats] = field(default_factory=dict)  # metric -> against PAIRED_REFERENCE

    def seed_stats(self, key: str = "rms_post_deg") -> tuple[float, float, int] | None:
        """Mean and sample standard deviation of ``key`` over the training seeds (from the manifest)."""
        seeds = (self.manifest or {}).get("seeds") or []
        vals = [s["metrics"][key] for s in seeds if key in s.get("metrics", {})]
        if not vals:
            return None
        v = np.asarray(vals, float)
        return float(np.mean(v)), float(np.std(v, ddof=1)) if len(v) > 1 else 0.0, len(v)


def paper_scenario(quick: bool = False, file: Path | None = None) -> Scenario:
    """The paper scenario (or the scenario ``file``: the same comparison for another vehicle); ``quick``: cut to
    the last fault and 600 s after it (3600 s for the paper's)."""
    sc = load_scenario(PAPER_SCENARIO if file is None else file)
    if quick:
        last = max((f.start_s for f in sc.faults), default=0.0)
        T = sc.simulation.control_period_s
        short = QUICK_DURATION_S if file is None else math.ceil((last + 600.0) / T) * T
        sc = sc.model_copy(update={"simulation": sc.simulation.with_duration(min(short, sc.simulation.duration_s))})
    return sc


# the controllers compared on another vehicle: the shipped policies were trained on the paper's (name them with
# --controllers to fly them anyway, where their observation and action fit)
VEHICLE_CONTROLLERS = ("pd", "pd-fdir", "pid-fdir", "pid-oracle")


# Spacecraft flown at once by one worker: the paper case and up to 63 members share one batch (the default ensemble
# of 32 is one batch); a larger ensemble is flown batch after batch, each reduced to its metrics, so memory stays
# that of one batch (its telemetry is ~2 MB per member over 8000 s) whatever --ensemble is. A member's trajectory does
# not depend on the batch it is in (tests/test_batch.py).
MEMBERS_PER_BATCH = 64


def _run_one(args) -> tuple[str, Trajectory, PointingSummary, dict[str, np.ndarray], dict[str, Path]]:
    """The paper case and its ensemble for one controller, one batch; only the paper case's trajectory is
    returned (the ensemble's are reduced to their metrics here); with ``figures_dir``, its two figures are drawn
    here too (in the worker process, beside the other controllers')."""
    name, scs, figures_dir = args
    from attitude_rl.experiments.workers import use_one_core

    use_one_core()
    paper_tr, summaries = None, []
    for i in range(0, len(scs), MEMBERS_PER_BATCH):  # each batch reduced to its metrics before the next is flown
        part = scs[i:i + MEMBERS_PER_BATCH]
        trs = run_closed_loop_batch(part, make_any_controller(name, part))
        paper_tr = trs[0] if paper_tr is None else paper_tr
        summaries += [summarize_run(tr, s) for tr, s in zip(trs, part, strict=True)]
        del trs
    members = ensemble_values(summaries[1:]) if len(scs) > 1 else {}
    figures = _controller_figures(name, paper_tr, figures_dir) if figures_dir is not None else {}
    return name, paper_tr, summaries[0], members, figures


def _controller_figures(name: str, tr: Trajectory, out: Path) -> dict[str, Path]:
    from attitude_rl.analysis.plots import plot_error_metrics, plot_torque_history

    out.mkdir(parents=True, exist_ok=True)
    figs = {"error metrics": out / f"{name}_error_metrics.png", "torque history": out / f"{name}_torque_history.png"}
    plot_error_metrics(tr, figs["error metrics"])
    plot_torque_history(tr, figs["torque history"])
    return figs


def available_controllers(names=PAPER_CONTROLLERS) -> tuple[list[str], list[str]]:
    """``(available, missing)``: learned controllers whose policy file is not shipped are missing."""
    ok, missing = [], []
    for n in names:
        (missing if n in SHIPPED and not policy_file(n).exists() else ok).append(n)
    return ok, missing


def _relative_cost(name: str) -> int:
    """A rank of how long one controller's batch takes to fly (measured: a flight policy ~2x a residual one,
    ~4x a classical controller), for the order the workers take them in."""
    return 3 if name in FLIGHT else 2 if name in LEARNED else 1 if name in SHIPPED or name.startswith("pid") else 0


def run_paper(quick: bool = False, controllers=PAPER_CONTROLLERS, workers: int = 2,
              ensemble: EnsembleSpec = EnsembleSpec(), figures_dir: Path | None = None,
              scenario_file: Path | None = None) -> list[ControllerResult]:
    sc = paper_scenario(quick, scenario_file)
    names, _ = available_controllers(controllers)
    scs = [sc, *ensemble_scenarios(sc, ensemble)] if ensemble.size > 0 else [sc]
    jobs = [(n, scs, figures_dir) for n in names]
    if workers > 1 and len(jobs) > 1:
        # longest first (a flight policy flies pid-fdir and a network; a residual policy the PD and a network),
        # so that no long job starts last while the other workers idle; the results keep the table's order
        order = sorted(range(len(jobs)), key=lambda i: -_relative_cost(names[i]))
        with process_pool(workers) as pool:
            futures = {i: pool.submit(_run_one, jobs[i]) for i in order}
            done = [futures[i].result() for i in range(len(jobs))]
    else:
        done = [_run_one(j) for j in jobs]
    out = []
    for name, tr, s, members, figs in done:
        man = None
        if name in SHIPPED:
            man = json.loads(policy_file(name).with_suffix(".json").read_text())
        out.append(ControllerResult(name, s, tr, man, figures=figs, ensemble=ensemble_stats(members) if members
                                    else {}, members=members))
    ref = next((r for r in out if r.name == PAIRED_REFERENCE and r.members), None)
    for r in out:
        if ref is not None and r is not ref and r.members:
            r.paired = paired_stats(r.members, ref.members)
    return out


@dataclass
class PaperRun:
    """What ``attitude-rl paper`` made: the scenario, each controller's result, the shipped policies that were
    missing (skipped), the ensemble size, the files written and the wall time."""

    scenario: Scenario
    results: list[ControllerResult]
    missing: list[str]
    ensemble_size: int
    files: dict[str, Path] = field(default_factory=dict)
    wall_s: float = 0.0


def paper(out: Path, quick: bool = False, ensemble: EnsembleSpec = EnsembleSpec(), progress=None,
          scenario_file: Path | None = None, controllers: tuple[str, ...] | None = None) -> PaperRun:
    """The whole comparison: fly (:func:`run_paper`), then write figures, tables and the report into ``out``.
    ``progress(stage)`` is told ``"simulations"`` and ``"outputs"`` as each starts. ``scenario_file``: another
    vehicle's scenario instead of the paper's (default controllers :data:`VEHICLE_CONTROLLERS`)."""
    import time

    t0 = time.perf_counter()
    if controllers is None:
        controllers = PAPER_CONTROLLERS if scenario_file is None else VEHICLE_CONTROLLERS
    _, missing = available_controllers(controllers)
    sc = paper_scenario(quick, scenario_file)
    if progress is not None:
        progress("simulations")
    results = run_paper(quick, controllers, ensemble=ensemble, figures_dir=Path(out), scenario_file=scenario_file)
    if progress is not None:
        progress("outputs")
    files = write_outputs(results, out, sc, quick)
    return PaperRun(sc, results, missing, ensemble.size, files, time.perf_counter() - t0)


def ensemble_rows(results: list[ControllerResult]) -> list[dict]:
    """``ensemble.csv``: per controller and metric, the mean, the 95 % interval and the members counted."""
    rows = []
    for r in results:
        for key, st in r.ensemble.items():
            rows.append({"controller": r.name, "metric": key, "mean": st.mean, "ci_low": st.low, "ci_high": st.high,
                         "n_finite": st.n_finite, "n": st.n})
    return rows


def paired_rows(results: list[ControllerResult]) -> list[dict]:
    """``ensemble_paired.csv``: per controller and metric, the per-member difference to ``PAIRED_REFERENCE`` on the
    same ensemble members (mean, 95 % interval, mean relative difference, members lower / higher)."""
    rows = []
    for r in results:
        for key, st in r.paired.items():
            rows.append({"controller": r.name, "reference": PAIRED_REFERENCE, "metric": key, "mean_diff": st.mean_diff,
                         "ci_low": st.low, "ci_high": st.high, "mean_rel_diff": st.mean_rel,
                         "rel_ci_low": st.rel_low, "rel_ci_high": st.rel_high, "n_lower": st.n_lower,
                         "n_higher": st.n_higher, "n_paired": st.n_paired})
    return rows


METRIC_COLUMNS = ("rms_pre_deg", "max_pre_deg", "rms_post_deg", "max_post_deg", "t_acquire_s", "settle_post_s",
                  "steady_state_deg", "rate_rms_deg_s", "effort_nms", "torque_tv_nm_per_s",
                  "peak_wheel_speed_rpm", "saturated_fraction",
                  "detection_delay_s")


def metrics_rows(results: list[ControllerResult]) -> list[dict]:
    rows = []
    for r in results:
        row = {"controller": r.name, **{k: getattr(r.summary, k) for k in METRIC_COLUMNS}}
        st = r.seed_stats()
        row["seeds_rms_post_mean_deg"], row["seeds_rms_post_std_deg"], row["n_seeds"] = st if st else (
            None, None, None)
        rows.append(row)
    return rows


def write_outputs(results: list[ControllerResult], out: Path, sc: Scenario, quick: bool = False) -> dict:
    """Figures, metrics.csv, metrics.json and report.html into ``out``; returns the paths."""

    from attitude_rl.analysis.plots import plot_comparison
    from attitude_rl.analysis.report import write_report

    out.mkdir(parents=True, exist_ok=True)
    for r in results:  # drawn by the worker when run_paper was given the folder
        if not r.figures or any(p.parent != out or not p.exists() for p in r.figures.values()):
            r.figures = _controller_figures(r.name, r.trajectory, out)
    comparison = out / "comparison_error_angle.png"
    plot_comparison([r.trajectory for r in results], comparison,
                    title=f"{sc.name}: error angle of all controllers ({sc.simulation.duration_s:g} s)")
    rows = metrics_rows(results)
    write_csv_atomic(out / "metrics.csv", rows)  # atomic: a kill mid-write leaves no half table to be read
    ens, pairs = ensemble_rows(results), paired_rows(results)
    for name, table in (("ensemble.csv", ens), ("ensemble_paired.csv", pairs)):
        if table:
            write_csv_atomic(out / name, table)
    doc = {"scenario": sc.name, "duration_s": sc.simulation.duration_s, "quick": quick,
           "controllers": [{k: json_safe(v) for k, v in row.items()} for row in rows],
           "ensemble": [{k: json_safe(v) for k, v in row.items()} for row in ens],
           "ensemble_paired": [{k: json_safe(v) for k, v in row.items()} for row in pairs]}
    write_text_atomic(out / "metrics.json", json.dumps(doc, indent=2))
    report = write_report(out / "report.html", results, comparison, sc, rows, quick, PAIRED_REFERENCE)
    files = {"comparison": comparison, "metrics_csv": out / "metrics.csv", "metrics_json": out / "metrics.json",
             "report": report}
    if ens:
        files["ensemble_csv"] = out / "ensemble.csv"
    if pairs:
        files["ensemble_paired_csv"] = out / "ensemble_paired.csv"
    return files
