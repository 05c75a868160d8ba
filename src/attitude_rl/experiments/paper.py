"""``attitude-rl paper``: the paper's comparison (section 6) in one command, in numbers.

Runs the paper scenario (8000 s, RW0 unresponsive at 3000 s) for ``pd``, ``pd-fdir`` and the shipped PPO, A2C,
TD3 and TD3-HD policies in closed loop (the same loop, sensors and metrics for all), in parallel processes, then
writes per controller the paper's "error metrics" and "torque history" figures, one comparison figure,
``metrics.csv`` / ``metrics.json`` and a self-contained ``report.html``. The spread over training seeds comes
from each policy's manifest (every seed evaluated on the full paper scenario by ``scripts/select_policies.py``).
"""

from __future__ import annotations

import json
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from attitude_rl.analysis.metrics import PointingSummary, json_safe
from attitude_rl.config import load_scenario
from attitude_rl.config.scenario import Scenario
from attitude_rl.experiments.evaluate import LEARNED, evaluate, policy_file, summarize_run
from attitude_rl.experiments.trajectory import Trajectory
from attitude_rl.resources import PAPER_SCENARIO

PAPER_CONTROLLERS = ("pd", "pd-fdir", *LEARNED)
QUICK_DURATION_S = 3300.0  # --quick: the fault at 3000 s and 300 s after it


@dataclass
class ControllerResult:
    name: str
    summary: PointingSummary
    trajectory: Trajectory
    manifest: dict | None = None  # learned controllers: the shipped policy's manifest
    figures: dict[str, Path] = field(default_factory=dict)

    def seed_stats(self, key: str = "rms_post_deg") -> tuple[float, float, int] | None:
        """Mean and sample standard deviation of ``key`` over the training seeds (from the manifest)."""
        seeds = (self.manifest or {}).get("seeds") or []
        vals = [s["metrics"][key] for s in seeds if key in s.get("metrics", {})]
        if not vals:
            return None
        v = np.asarray(vals, float)
        return float(np.mean(v)), float(np.std(v, ddof=1)) if len(v) > 1 else 0.0, len(v)


def paper_scenario(quick: bool = False) -> Scenario:
    sc = load_scenario(PAPER_SCENARIO)
    if quick:
        sc = sc.model_copy(update={"simulation": sc.simulation.model_copy(update={"duration_s": QUICK_DURATION_S})})
    return sc


def _run_one(args) -> tuple[str, Trajectory, PointingSummary]:
    name, sc = args
    import torch

    torch.set_num_threads(1)
    tr = evaluate(name, sc)
    return name, tr, summarize_run(tr, sc)


def available_controllers(names=PAPER_CONTROLLERS) -> tuple[list[str], list[str]]:
    """``(available, missing)``: learned controllers whose policy file is not shipped are missing."""
    ok, missing = [], []
    for n in names:
        (missing if n in LEARNED and not policy_file(n).exists() else ok).append(n)
    return ok, missing


def run_paper(quick: bool = False, controllers=PAPER_CONTROLLERS, workers: int = 2) -> list[ControllerResult]:
    sc = paper_scenario(quick)
    names, _ = available_controllers(controllers)
    jobs = [(n, sc) for n in names]
    if workers > 1 and len(jobs) > 1:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            done = list(pool.map(_run_one, jobs))
    else:
        done = [_run_one(j) for j in jobs]
    out = []
    for name, tr, s in done:
        man = None
        if name in LEARNED:
            man = json.loads(policy_file(name).with_suffix(".json").read_text())
        out.append(ControllerResult(name, s, tr, man))
    return out


METRIC_COLUMNS = ("rms_pre_deg", "max_pre_deg", "rms_post_deg", "max_post_deg", "t_acquire_s", "settle_post_s",
                  "steady_state_deg", "rate_rms_deg_s", "effort_nms", "peak_wheel_speed_rpm", "saturated_fraction",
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
    import csv

    from attitude_rl.analysis.plots import plot_comparison, plot_error_metrics, plot_torque_history
    from attitude_rl.analysis.report import write_report

    out.mkdir(parents=True, exist_ok=True)
    for r in results:
        r.figures["error metrics"] = out / f"{r.name}_error_metrics.png"
        r.figures["torque history"] = out / f"{r.name}_torque_history.png"
        plot_error_metrics(r.trajectory, r.figures["error metrics"])
        plot_torque_history(r.trajectory, r.figures["torque history"])
    comparison = out / "comparison_error_angle.png"
    plot_comparison([r.trajectory for r in results], comparison,
                    title=f"{sc.name}: error angle of all controllers ({sc.simulation.duration_s:g} s)")
    rows = metrics_rows(results)
    with (out / "metrics.csv").open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    doc = {"scenario": sc.name, "duration_s": sc.simulation.duration_s, "quick": quick,
           "controllers": [{k: json_safe(v) for k, v in row.items()} for row in rows]}
    (out / "metrics.json").write_text(json.dumps(doc, indent=2))
    report = write_report(out / "report.html", results, comparison, sc, rows, quick)
    return {"comparison": comparison, "metrics_csv": out / "metrics.csv", "metrics_json": out / "metrics.json",
            "report": report}
