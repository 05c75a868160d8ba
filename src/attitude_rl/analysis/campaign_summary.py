"""Statistics and figure of a Monte Carlo fault campaign (``attitude-rl campaign``'s rows)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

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
LEVEL_COLUMNS = {0.25: "0p25", 0.01: "0p01"}  # requirements every campaign row is also judged at


def requirement_of(rows: list[dict]) -> float:
    """The campaign's own requirement (``requirement_deg`` of its rows; 0.25 for rows written before it existed)."""
    own = _f(rows[0], "requirement_deg") if rows else float("nan")
    return own if math.isfinite(own) else 0.25


def levels(rows: list[dict]) -> list[float]:
    """The requirements a campaign's rows can be summarised at, coarsest first: its own and 0.25 / 0.01 (rows
    written before those columns existed: their own only)."""
    extra = set(LEVEL_COLUMNS) if rows and "success_0p01" in rows[0] else set()
    return sorted({requirement_of(rows)} | extra, reverse=True)


def _col(rows: list[dict], name: str, level: float | None) -> str:
    """The column of ``name`` (``success``, ``settle``, ``inside``) at requirement ``level`` (None: the own)."""
    if level is None or level == requirement_of(rows):
        return {"success": "success", "settle": "settle_post_s", "inside": "inside_post_frac"}[name]
    if level not in LEVEL_COLUMNS:
        raise ValueError(f"a campaign at {requirement_of(rows):g} deg is judged at {', '.join(map(str, levels(rows)))} "
                         f"deg, not {level:g}")
    suffix = LEVEL_COLUMNS[level]
    return {"success": f"success_{suffix}", "settle": f"settle_{suffix}_s", "inside": f"inside_{suffix}_frac"}[name]


def paired_success(rows: list[dict], controller: str, reference: str = PAIRED_REFERENCE,
                   level: float | None = None) -> tuple[int, int, float]:
    """Case by case against ``reference`` (the same cases flown by both): cases ``controller`` succeeds in and
    ``reference`` fails (wins), the reverse (losses), and the exact McNemar p-value of that split; NaN p (and
    zero counts) when either was not flown. ``level``: the requirement (None: the campaign's own)."""
    col = _col(rows, "success", level)
    ok = {c: {str(r["case"]): str(r.get(col)) == "True" for r in rows if r["controller"] == c}
          for c in (controller, reference)}
    common = ok[controller].keys() & ok[reference].keys()
    if not common or controller == reference:
        return 0, 0, float("nan")
    wins = sum(ok[controller][k] and not ok[reference][k] for k in common)
    losses = sum(ok[reference][k] and not ok[controller][k] for k in common)
    return wins, losses, mcnemar_exact_p(wins, losses)


def feasible_cases(rows: list[dict], reference: str = REFERENCE, level: float | None = None) -> set[str] | None:
    """Cases (``case`` values) that ``reference`` solves (at requirement ``level``); None when the campaign did not
    fly it."""
    ref = [r for r in rows if r["controller"] == reference]
    if not ref:
        return None
    col = _col(rows, "success", level)
    return {str(r["case"]) for r in ref if str(r.get(col)) == "True"}


def budget_agreement(rows: list[dict], reference: str = REFERENCE, level: float | None = None) -> tuple[int, int]:
    """Cases where the momentum-budget check (feasible or not) agrees with ``reference``'s verdict at ``level``,
    and the cases both are known for."""
    col = _col(rows, "success", level)
    ref = [r for r in rows if r["controller"] == reference and str(r.get("momentum_feasible")) in ("True", "False")]
    agree = sum(str(r["momentum_feasible"]) == str(r.get(col)) for r in ref)
    return agree, len(ref)


def summarize_campaign(rows: list[dict], controllers, reference: str = REFERENCE,
                       paired_reference: str = PAIRED_REFERENCE, at: list[float] | None = None) -> list[dict]:
    """Per requirement (``at``, default :func:`levels`: the campaign's own, 0.25 and 0.01 deg) and controller:
    runs, success rate with its Wilson 95 % interval, the mean fraction of post-fault time inside the
    requirement, the median recovery time of the successful runs; mean RMS / max post-fault error, effort and
    torque total variation with bootstrap 95 % intervals; when ``reference`` (``pid-oracle``) was flown, the
    success rate over the cases it solves (``feasible``), the number it fails (``infeasible``: reported apart) and
    how often the momentum-budget check agrees with it; against ``paired_reference`` (``pid-fdir``), the cases only
    this controller solves, only the reference solves, and the McNemar p of that split (:func:`paired_success`)."""
    table = []
    for level in (levels(rows) if at is None else at):
        table += _summary_at(rows, controllers, reference, paired_reference, level)
    return table


def _summary_at(rows, controllers, reference, paired_reference, level) -> list[dict]:
    feasible = feasible_cases(rows, reference, level)
    col, settle_col, inside_col = (_col(rows, n, level) for n in ("success", "settle", "inside"))
    agree, known = budget_agreement(rows, reference, level)
    table = []
    for ctrl in controllers:
        # in case order: the means and the bootstrap resamples do not depend on the order the runs finished in
        rs = sorted((r for r in rows if r["controller"] == ctrl), key=lambda r: int(r["case"]))
        n = len(rs)
        k = sum(str(r.get(col)) == "True" for r in rs)
        lo, hi = wilson_interval(k, n)
        fs = [r for r in rs if feasible is not None and str(r["case"]) in feasible]
        kf = sum(str(r.get(col)) == "True" for r in fs)
        flo, fhi = wilson_interval(kf, len(fs)) if fs else (float("nan"), float("nan"))
        rms = bootstrap_mean_ci([_f(r, "rms_post_deg") for r in rs])
        mx = bootstrap_mean_ci([_f(r, "max_post_deg") for r in rs])
        eff = bootstrap_mean_ci([_f(r, "effort_nms") for r in rs])
        tv = bootstrap_mean_ci([_f(r, "torque_tv_nm_per_s") for r in rs])
        settle = [_f(r, settle_col) for r in rs if str(r.get(col)) == "True"]
        inside = bootstrap_mean_ci([_f(r, inside_col) for r in rs])
        table.append({"requirement_deg": level, "controller": ctrl, "runs": n,
                      "success_rate": k / n if n else float("nan"),
                      "success_ci_low": lo, "success_ci_high": hi,
                      "feasible_runs": len(fs), "success_rate_feasible": kf / len(fs) if fs else float("nan"),
                      "feasible_ci_low": flo, "feasible_ci_high": fhi,
                      "infeasible": n - len(fs) if feasible is not None else float("nan"),
                      "rms_post_mean_deg": rms[0], "rms_post_ci_low": rms[1], "rms_post_ci_high": rms[2],
                      "max_post_mean_deg": mx[0], "max_post_ci_low": mx[1], "max_post_ci_high": mx[2],
                      "effort_mean_nms": eff[0], "effort_ci_low": eff[1], "effort_ci_high": eff[2],
                      "torque_tv_mean_nm_per_s": tv[0], "torque_tv_ci_low": tv[1], "torque_tv_ci_high": tv[2],
                      "settle_post_median_s": float(np.median(settle)) if settle else float("nan"),
                      "inside_mean": inside[0], "inside_ci_low": inside[1], "inside_ci_high": inside[2],
                      "diverged": sum(bool(r.get("error")) for r in rs),
                      "budget_agrees_oracle": agree / known if known else float("nan"),
                      **dict(zip(("paired_wins", "paired_losses", "paired_mcnemar_p"),
                                 paired_success(rows, ctrl, paired_reference, level), strict=True))})
    return table


PAIRED_METRICS = (("rms_post_deg", "RMS post (deg)"), ("max_post_deg", "peak post (deg)"),
                  ("settle_post_s", "recovery (s)"))


def paired_metrics(rows: list[dict], controllers, reference: str = PAIRED_REFERENCE, seed: int = 0) -> list[dict]:
    """Each controller against ``reference`` over the cases both solve (at the campaign's requirement), overall and
    by fault kind: per metric (RMS and peak post-fault error, recovery time), the mean of the case-by-case
    difference (controller - reference) with a bootstrap 95 % interval, and the cases it is lower (wins) or higher
    (losses) in."""
    by = {c: {str(r["case"]): r for r in rows if r["controller"] == c} for c in (*controllers, reference)}
    out = []
    for ctrl in controllers:
        if ctrl == reference or not by[ctrl] or not by[reference]:
            continue
        both = sorted((k for k in by[ctrl].keys() & by[reference].keys()
                       if str(by[ctrl][k].get("success")) == "True" and str(by[reference][k].get("success")) == "True"),
                      key=int)
        kinds = sorted({by[ctrl][k]["fault_kind"] for k in both})
        for kind in ("all", *kinds):
            cases = [k for k in both if kind == "all" or by[ctrl][k]["fault_kind"] == kind]
            for metric, _ in PAIRED_METRICS:
                d = [_f(by[ctrl][k], metric) - _f(by[reference][k], metric) for k in cases]
                d = [x for x in d if math.isfinite(x)]
                mean, lo, hi = bootstrap_mean_ci(d, seed=seed) if d else (float("nan"),) * 3
                out.append({"controller": ctrl, "reference": reference, "fault_kind": kind, "metric": metric,
                            "cases": len(d), "mean_diff": mean, "ci_low": lo, "ci_high": hi,
                            "wins": sum(x < 0 for x in d), "losses": sum(x > 0 for x in d)})
    return out


def write_summary(summary: list[dict], path: Path) -> Path:
    return write_csv_atomic(path, summary)


def plot_campaign(rows: list[dict], controllers, path: Path, success_window_s: float):
    from attitude_rl.analysis.plots import plt

    requirement = requirement_of(rows)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 4.5))
    data = [[max(_f(r, "rms_post_deg"), 1e-5) for r in rows if r["controller"] == c
             and math.isfinite(_f(r, "rms_post_deg"))] for c in controllers]
    a1.boxplot(data, showfliers=True)
    a1.set_xticks(range(1, len(controllers) + 1), controllers)
    for i, d in enumerate(data, start=1):
        a1.scatter(np.full(len(d), i) + np.random.default_rng(i).uniform(-0.15, 0.15, len(d)), d, s=6, alpha=0.5)
    a1.set_yscale("log")
    a1.axhline(requirement, color="gray", ls=":")
    a1.set_ylabel("RMS pointing error after the fault [deg]")
    summ = summarize_campaign(rows, controllers, at=[requirement])
    rate = [s["success_rate"] for s in summ]
    err = np.array([[s["success_rate"] - s["success_ci_low"] for s in summ],
                    [s["success_ci_high"] - s["success_rate"] for s in summ]])
    a2.bar(controllers, rate, yerr=err, capsize=4, color="tab:green")
    a2.set_ylim(0, 1.05)
    a2.set_ylabel(f"success rate (< {requirement:g} deg within {success_window_s:g} s, held)")
    fig.suptitle(f"fault campaign: {len(rows)} runs (95 % intervals)")
    fig.tight_layout()
    savefig_atomic(fig, path, dpi=100)
    plt.close(fig)
    return path
