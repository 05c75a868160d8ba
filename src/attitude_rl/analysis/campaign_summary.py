"""Statistics and figure of a Monte Carlo fault campaign (``attitude-rl campaign``'s rows)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from attitude_rl.analysis.metrics import SETTLE_THRESHOLD_DEG
from attitude_rl.analysis.statistics import bootstrap_mean_ci, mcnemar_exact_p, wilson_interval
from attitude_rl.files import savefig_atomic, write_csv_atomic


def _f(r, k):
    v = r.get(k, "")
    try:
        return float(v)
    except (TypeError, ValueError):
        return float("nan")


REFERENCE = "pid-oracle"  # the cases it fails are reported apart as infeasible
PAIRED_REFERENCE = "pid-fdir"  # every controller's successes are also compared with it case by case


def paired_success(rows: list[dict], controller: str, reference: str = PAIRED_REFERENCE) -> tuple[int, int, float]:
    """Case by case against ``reference`` (the same cases flown by both): cases ``controller`` succeeds in and
    ``reference`` fails (wins), the reverse (losses), and the exact McNemar p-value of that split; NaN p (and
    zero counts) when either was not flown."""
    ok = {c: {str(r["case"]): str(r["success"]) == "True" for r in rows if r["controller"] == c}
          for c in (controller, reference)}
    common = ok[controller].keys() & ok[reference].keys()
    if not common or controller == reference:
        return 0, 0, float("nan")
    wins = sum(ok[controller][k] and not ok[reference][k] for k in common)
    losses = sum(ok[reference][k] and not ok[controller][k] for k in common)
    return wins, losses, mcnemar_exact_p(wins, losses)


def feasible_cases(rows: list[dict], reference: str = REFERENCE) -> set[str] | None:
    """Cases (``case`` values) that ``reference`` solves; None when the campaign did not fly it."""
    ref = [r for r in rows if r["controller"] == reference]
    if not ref:
        return None
    return {str(r["case"]) for r in ref if str(r["success"]) == "True"}


def summarize_campaign(rows: list[dict], controllers, reference: str = REFERENCE,
                       paired_reference: str = PAIRED_REFERENCE) -> list[dict]:
    """Per controller: runs, success rate with its Wilson 95 % interval, mean RMS / max post-fault error,
    effort and torque total variation with bootstrap 95 % intervals, median settle time of the successful runs;
    when ``reference`` (``pid-oracle``) was flown, the success rate over the cases it solves (``feasible``) and
    the number of cases it fails (``infeasible``: reported apart); against ``paired_reference`` (``pid-fdir``),
    the cases only this controller solves, only the reference solves, and the McNemar p of that split
    (:func:`paired_success`)."""
    feasible = feasible_cases(rows, reference)
    table = []
    for ctrl in controllers:
        # in case order: the means and the bootstrap resamples do not depend on the order the runs finished in
        rs = sorted((r for r in rows if r["controller"] == ctrl), key=lambda r: int(r["case"]))
        n = len(rs)
        k = sum(str(r["success"]) == "True" for r in rs)
        lo, hi = wilson_interval(k, n)
        fs = [r for r in rs if feasible is not None and str(r["case"]) in feasible]
        kf = sum(str(r["success"]) == "True" for r in fs)
        flo, fhi = wilson_interval(kf, len(fs)) if fs else (float("nan"), float("nan"))
        rms = bootstrap_mean_ci([_f(r, "rms_post_deg") for r in rs])
        mx = bootstrap_mean_ci([_f(r, "max_post_deg") for r in rs])
        eff = bootstrap_mean_ci([_f(r, "effort_nms") for r in rs])
        tv = bootstrap_mean_ci([_f(r, "torque_tv_nm_per_s") for r in rs])
        settle = [_f(r, "settle_post_s") for r in rs if str(r["success"]) == "True"]
        table.append({"controller": ctrl, "runs": n, "success_rate": k / n if n else float("nan"),
                      "success_ci_low": lo, "success_ci_high": hi,
                      "feasible_runs": len(fs), "success_rate_feasible": kf / len(fs) if fs else float("nan"),
                      "feasible_ci_low": flo, "feasible_ci_high": fhi,
                      "infeasible": n - len(fs) if feasible is not None else float("nan"),
                      "rms_post_mean_deg": rms[0], "rms_post_ci_low": rms[1], "rms_post_ci_high": rms[2],
                      "max_post_mean_deg": mx[0], "max_post_ci_low": mx[1], "max_post_ci_high": mx[2],
                      "effort_mean_nms": eff[0], "effort_ci_low": eff[1], "effort_ci_high": eff[2],
                      "torque_tv_mean_nm_per_s": tv[0], "torque_tv_ci_low": tv[1], "torque_tv_ci_high": tv[2],
                      "settle_post_median_s": float(np.median(settle)) if settle else float("nan"),
                      "diverged": sum(bool(r.get("error")) for r in rs),
                      **dict(zip(("paired_wins", "paired_losses", "paired_mcnemar_p"),
                                 paired_success(rows, ctrl, paired_reference), strict=True))})
    return table


def write_summary(summary: list[dict], path: Path) -> Path:
    return write_csv_atomic(path, summary)


def plot_campaign(rows: list[dict], controllers, path: Path, success_window_s: float):
    from attitude_rl.analysis.plots import plt

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 4.5))
    data = [[max(_f(r, "rms_post_deg"), 1e-5) for r in rows if r["controller"] == c
             and math.isfinite(_f(r, "rms_post_deg"))] for c in controllers]
    a1.boxplot(data, showfliers=True)
    a1.set_xticks(range(1, len(controllers) + 1), controllers)
    for i, d in enumerate(data, start=1):
        a1.scatter(np.full(len(d), i) + np.random.default_rng(i).uniform(-0.15, 0.15, len(d)), d, s=6, alpha=0.5)
    a1.set_yscale("log")
    a1.axhline(SETTLE_THRESHOLD_DEG, color="gray", ls=":")
    a1.set_ylabel("RMS pointing error after the fault [deg]")
    summ = summarize_campaign(rows, controllers)
    rate = [s["success_rate"] for s in summ]
    err = np.array([[s["success_rate"] - s["success_ci_low"] for s in summ],
                    [s["success_ci_high"] - s["success_rate"] for s in summ]])
    a2.bar(controllers, rate, yerr=err, capsize=4, color="tab:green")
    a2.set_ylim(0, 1.05)
    a2.set_ylabel(f"success rate (< {SETTLE_THRESHOLD_DEG} deg within {success_window_s:g} s, held)")
    fig.suptitle(f"fault campaign: {len(rows)} runs (95 % intervals)")
    fig.tight_layout()
    savefig_atomic(fig, path, dpi=100)
    plt.close(fig)
    return path
