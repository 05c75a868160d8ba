"""A self-contained HTML report (figures embedded as base64 PNG, no external file or script)."""

from __future__ import annotations

import base64
import html
import json
import math
from pathlib import Path

import yaml

from attitude_rl.files import write_text_atomic

_CSS = """body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}
table{border-collapse:collapse;font-size:13px}td,th{border:1px solid #bbb;padding:3px 7px;text-align:right}
th{background:#eee}td:first-child{text-align:left}img{max-width:100%}pre{background:#f6f6f6;padding:8px;
font-size:12px;overflow-x:auto}h2{border-bottom:1px solid #ccc}"""

_HEAD = {"controller": "controller", "rms_pre_deg": "RMS pre (deg)", "max_pre_deg": "max pre (deg)",
         "rms_post_deg": "RMS post (deg)", "max_post_deg": "max post (deg)", "t_acquire_s": "acquire (s)",
         "settle_post_s": "settle post (s)", "steady_state_deg": "steady state (deg)",
         "rate_rms_deg_s": "rate RMS (deg/s)", "effort_nms": "effort (N m s)",
         "torque_tv_nm_per_s": "torque TV (N m/s)",
         "peak_wheel_speed_rpm": "peak wheel (rpm)", "saturated_fraction": "saturated (frac)",
         "detection_delay_s": "detection delay (s)", "seeds_rms_post_mean_deg": "seeds: RMS post mean (deg)",
         "seeds_rms_post_std_deg": "seeds: RMS post std (deg)", "n_seeds": "seeds"}


def _img(path: Path) -> str:
    data = base64.b64encode(Path(path).read_bytes()).decode("ascii")
    return f'<img alt="{html.escape(Path(path).stem)}" src="data:image/png;base64,{data}">'


def _cell(v) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        if math.isnan(v):
            return "-"
        if math.isinf(v):
            return "not settled"
        return f"{v:.4g}"
    return html.escape(str(v))


def _ensemble_table(results) -> str:
    keys = list(next(r.ensemble for r in results if r.ensemble))
    n = next(r.ensemble for r in results if r.ensemble)[keys[0]].n
    out = [f"<h2>Ensemble: {n} variations of the paper case</h2><p>Initial attitude and rate around the paper's, "
           "fault time in a window around it, same wheel (docs/metrics.md, \"The paper ensemble\"); each cell: "
           "mean [95 % bootstrap interval] over the members where the metric is finite (count when not all)."
           "</p><table><tr><th>controller</th>" + "".join(f"<th>{html.escape(_HEAD.get(k, k))}</th>" for k in keys)
           + "</tr>"]
    for r in results:
        cells = []
        for k in keys:
            st = r.ensemble.get(k)
            if st is None or st.n_finite == 0:
                cells.append("-" if st is None else "never")
                continue
            count = "" if st.n_finite == st.n else f" ({st.n_finite}/{st.n})"
            cells.append(f"{_cell(st.mean)} [{_cell(st.low)}, {_cell(st.high)}]{count}")
        out.append(f"<tr><td>{html.escape(r.name)}</td>" + "".join(f"<td>{c}</td>" for c in cells) + "</tr>")
    out.append("</table>")
    return "".join(out)


PAIRED_METRICS = ("rms_pre_deg", "rms_post_deg", "max_post_deg", "effort_nms", "torque_tv_nm_per_s")


def relative_difference(mean: float, low: float, high: float) -> str:
    """A mean relative difference and its interval: in percent, or as a ratio (``x12.3``) where the controller is
    at least twice the reference."""
    if mean >= 1.0:
        return f"x{1 + mean:.3g} [x{1 + low:.3g}, x{1 + high:.3g}]"
    return f"{100 * mean:+.3g} % [{100 * low:+.3g}, {100 * high:+.3g}]"


def paired_cell(st) -> str:
    """A :class:`~attitude_rl.experiments.ensemble.PairedStats` as text: :func:`relative_difference`, then the
    members lower out of those paired."""
    if st is None or st.n_paired == 0 or math.isnan(st.mean_rel):
        return "-"
    return f"{relative_difference(st.mean_rel, st.rel_low, st.rel_high)}, lower {st.n_lower}/{st.n_paired}"


def _paired_table(results, reference: str) -> str:
    rows = [r for r in results if r.paired]
    out = [f"<h2>Ensemble, member by member against {html.escape(reference)}</h2><p>Each member flown by both; "
           "each cell: the mean relative difference (controller - reference) / |reference| [95 % bootstrap "
           "interval] (as a ratio, x, where it is +100 % or more), and on how many members the controller is "
           "lower. Pairing removes what a member's runs share (initial state, fault time, sensor noise): two "
           "ensemble means whose intervals overlap can still differ on every member.</p><table><tr><th>controller</th>"
           + "".join(f"<th>{html.escape(_HEAD.get(k, k))}</th>" for k in PAIRED_METRICS) + "</tr>"]
    for r in rows:
        cells = [html.escape(paired_cell(r.paired.get(k))) for k in PAIRED_METRICS]
        out.append(f"<tr><td>{html.escape(r.name)}</td>" + "".join(f"<td>{c}</td>" for c in cells) + "</tr>")
    out.append("</table>")
    return "".join(out)


def write_report(path: Path, results, comparison: Path, sc, rows: list[dict], quick: bool,
                 paired_reference: str | None = None) -> Path:
    parts = [f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>attitude_rl paper report</title>"
             f"<style>{_CSS}</style></head><body>",
             "<h1>Fault-tolerant attitude control: the TD3-HD paper's comparison</h1>",
             f"<p>Scenario <b>{html.escape(sc.name)}</b>, {sc.simulation.duration_s:g} s"
             + (" (<b>--quick</b>: shortened horizon)" if quick else "")
             + ". Metric definitions: docs/metrics.md. Learned controllers: the shipped best seed's run; the seed "
               "columns are every training seed's RMS post-fault error on the full 8000 s paper scenario "
               "(from the policy manifest).</p>",
             "<h2>Metrics</h2><table><tr>" + "".join(f"<th>{html.escape(_HEAD.get(k, k))}</th>" for k in rows[0])
             + "</tr>"]
    for row in rows:
        parts.append("<tr>" + "".join(f"<td>{_cell(v)}</td>" for v in row.values()) + "</tr>")
    parts.append("</table>")
    if any(r.ensemble for r in results):
        parts.append(_ensemble_table(results))
    if paired_reference is not None and any(r.paired for r in results):
        parts.append(_paired_table(results, paired_reference))
    parts.append("<h2>Error angle, all controllers</h2>" + _img(comparison))
    for r in results:
        parts.append(f"<h2>{html.escape(r.name)}</h2>")
        for title, fig in r.figures.items():
            parts.append(f"<h3>{html.escape(title)}</h3>{_img(fig)}")
    parts.append("<h2>Scenario</h2><pre>" + html.escape(yaml.safe_dump(sc.model_dump(mode="json", derived=True),
                                                                       sort_keys=False)) + "</pre>")
    parts.append("<h2>Policy manifests</h2>")
    for r in results:
        if r.manifest is not None:
            parts.append(f"<h3>{html.escape(r.name)}</h3><pre>"
                         + html.escape(json.dumps(r.manifest, indent=1, default=str)) + "</pre>")
    parts.append("</body></html>")
    path = Path(path)
    write_text_atomic(path, "\n".join(parts))
    return path
