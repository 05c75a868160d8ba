"""``attitude-rl campaign``: Monte Carlo fault campaigns on Ray.

A campaign of ``runs`` cases: case ``k`` takes scenario file ``scenarios[k % len(scenarios)]`` and draws, from
``numpy.random.default_rng([seed, k])`` with ``seed = seeds[k % len(seeds)]``, a fault wheel, a fault kind
(unresponsive, degraded, stuck torque, friction) with its parameter, a fault time and an initial attitude (random
axis, up to ``max_initial_angle_deg`` from the target). The scenario's own re-targets move with its fault, so a
mid-slew scenario stays mid-slew. Every controller flies every case (paired comparison); each (case, controller)
is one Ray task. Each finished task is appended to ``campaign.csv`` at once, so an interrupted campaign, rerun
with the same arguments, skips what is there.

Success at a requirement: the error falls below ``requirement_deg`` (default the paper's 0.25 deg) within
``success_window_s`` after the fault and stays below to the end; each case is also judged at the two levels the
summary reports (0.25 and 0.01 deg), with the time to recover and the fraction of post-fault time inside each, and
checked for a momentum budget at the fault (:mod:`attitude_rl.analysis.momentum_budget`).
"""

from __future__ import annotations

import csv
import json
import math
import time
from dataclasses import MISSING, asdict, dataclass, fields
from functools import cache
from pathlib import Path

import numpy as np

from attitude_rl.analysis.campaign_summary import plot_campaign, summarize_campaign, write_summary
from attitude_rl.analysis.statistics import bootstrap_mean_ci, wilson_interval
from attitude_rl.config import load_scenario
from attitude_rl.config.scenario import FAULT_KINDS, FaultConfig, Scenario
from attitude_rl.dynamics.mrp import mrp_add, mrp_from_axis_angle
from attitude_rl.envs.episodes import fault_parameters
from attitude_rl.experiments.checkpoints import RunLock
from attitude_rl.experiments.workers import start_ray
from attitude_rl.files import write_atomic, write_csv_atomic

__all__ = ["CampaignSpec", "bootstrap_mean_ci", "plot_campaign", "run_campaign", "summarize_campaign",
           "wilson_interval", "write_summary"]
COLUMNS = ("case", "seed", "scenario", "controller", "fault_wheel", "fault_kind", "fault_start_s", "fault_param",
           "initial_angle_deg", "duration_s", "rms_pre_deg", "rms_post_deg", "max_post_deg", "settle_post_s",
           "steady_state_deg", "effort_nms", "torque_tv_nm_per_s", "peak_wheel_speed_rpm", "success", "error",
           "requirement_deg", "inside_post_frac", "settle_0p25_s", "inside_0p25_frac", "success_0p25",
           "settle_0p01_s", "inside_0p01_frac", "success_0p01", "momentum_feasible", "momentum_margin",
           "detection_delay_s", "false_alarms", "first_false_alarm_s",
           "wall_s")  # wall_s last: a row cut short by a kill lacks it (read_done)
# the two requirements every campaign reports (the paper's band and a fine-pointing one), as column suffixes
LEVELS = {0.25: "0p25", 0.01: "0p01"}


@dataclass(frozen=True)
class CampaignSpec:
    controllers: tuple[str, ...]
    scenarios: tuple[str, ...]
    seeds: tuple[int, ...]
    runs: int
    duration_s: float | None = None  # None: each scenario's own
    fault_window: tuple[float, float] = (0.3, 0.6)  # fault time as a fraction of the duration
    max_initial_angle_deg: float = 60.0
    success_window_s: float = 300.0
    requirement_deg: float = 0.25  # the pointing requirement of `success` (the paper's band)

    def to_json(self) -> dict:
        return json.loads(json.dumps(asdict(self)))

    @classmethod
    def defaults_json(cls) -> dict:
        """The settings a campaign.json written before a setting existed had implicitly."""
        return json.loads(json.dumps({f.name: f.default for f in fields(cls) if f.default is not MISSING}))


@dataclass(frozen=True)
class Case:
    case: int
    seed: int
    scenario_file: str
    fault: FaultConfig
    sigma_BN: tuple[float, float, float]
    initial_angle_deg: float
    duration_s: float


@cache
def _scenario(file: str) -> Scenario:
    """Each scenario file parsed once per process (scenarios are frozen), not once per case."""
    return load_scenario(file)


def _fault_param(f: FaultConfig):
    return {"degraded": f.factor, "stuck_torque": f.torque_nm, "friction": f.coulomb_nm}.get(f.kind)


def draw_case(spec: CampaignSpec, k: int) -> Case:
    seed = spec.seeds[k % len(spec.seeds)]
    file = spec.scenarios[k % len(spec.scenarios)]
    sc = _scenario(file)
    rng = np.random.default_rng([seed, k])
    duration = spec.duration_s or sc.simulation.duration_s
    nw = sc.wheels.n_wheels
    wheel = int(rng.integers(nw))
    kind = FAULT_KINDS[int(rng.integers(len(FAULT_KINDS)))]
    lo, hi = spec.fault_window
    start = float(np.round(rng.uniform(lo, hi) * duration))
    params = fault_parameters(kind, rng, float(sc.wheels.per_wheel("max_torque_nm")[wheel]))
    fault = FaultConfig(wheel=wheel, kind=kind, start_s=start, **params)
    axis = rng.normal(size=3)
    angle = float(rng.uniform(0.0, spec.max_initial_angle_deg))
    sigma = mrp_add(np.asarray(sc.target.sigma_RN, float), mrp_from_axis_angle(axis / np.linalg.norm(axis),
                                                                                 np.radians(angle)))
    return Case(k, seed, file, fault, tuple(float(x) for x in sigma), angle, float(duration))


def case_scenario(case: Case) -> Scenario:
    """The scenario file with the case's fault, initial attitude and duration; re-targets shifted with the fault."""
    sc = _scenario(case.scenario_file)
    shift = case.fault.start_s - (min(f.start_s for f in sc.faults) if sc.faults else case.fault.start_s)
    schedule = [r.model_copy(update={"t_s": max(r.t_s + shift, 0.0)}) for r in sc.target.schedule]
    return sc.model_copy(update={
        "faults": [case.fault],
        "initial": sc.initial.model_copy(update={"sigma_BN": list(case.sigma_BN)}),
        "target": sc.target.model_copy(update={"schedule": schedule}),
        "simulation": sc.simulation.model_copy(update={"duration_s": case.duration_s}),
    })


def _row(case: Case, sc: Scenario, controller: str) -> dict:
    return {"case": case.case, "seed": case.seed, "scenario": sc.name, "controller": controller,
            "fault_wheel": case.fault.wheel, "fault_kind": case.fault.kind, "fault_start_s": case.fault.start_s,
            "fault_param": _fault_param(case.fault), "initial_angle_deg": case.initial_angle_deg,
            "duration_s": case.duration_s}


def succeeded(settle_s: float, success_window_s: float) -> bool:
    """The campaign's success: inside the requirement within ``success_window_s`` after the fault (the settle
    time at that requirement), held to the end."""
    return bool(math.isfinite(settle_s) and settle_s <= success_window_s)


def _metrics(s, tr, sc: Scenario, fault: FaultConfig, success_window_s: float, requirement_deg: float) -> dict:
    from attitude_rl.analysis.metrics import inside_fraction, settle_time
    from attitude_rl.analysis.momentum_budget import momentum_budget

    t, e, t_f = tr.t_s, tr.err_deg, fault.start_s
    row = dict(rms_pre_deg=s.rms_pre_deg, rms_post_deg=s.rms_post_deg, max_post_deg=s.max_post_deg,
               steady_state_deg=s.steady_state_deg, effort_nms=s.effort_nms, torque_tv_nm_per_s=s.torque_tv_nm_per_s,
               peak_wheel_speed_rpm=s.peak_wheel_speed_rpm, error="", requirement_deg=requirement_deg,
               detection_delay_s=s.detection_delay_s, false_alarms=s.false_alarms,
               first_false_alarm_s=s.first_false_alarm_s)
    for level, suffix in ((requirement_deg, None), *LEVELS.items()):
        settle = settle_time(t, e, t_f, threshold_deg=level)
        inside = inside_fraction(t, e, t_f, level)
        ok = succeeded(settle, success_window_s)
        if suffix is None:
            row.update(settle_post_s=settle, inside_post_frac=inside, success=ok)
        else:
            row.update({f"settle_{suffix}_s": settle, f"inside_{suffix}_frac": inside, f"success_{suffix}": ok})
    budget = momentum_budget(sc, tr, fault)
    row.update(momentum_feasible=budget.feasible, momentum_margin=budget.margin)
    return row


def run_cases(cases: list[Case], controller: str, success_window_s: float,
              controller_settings: dict | None = None, requirement_deg: float = 0.25) -> list[dict]:
    """One controller on a batch of cases of one scenario file, flown as one batch (the batched closed loop):
    a Ray task of the campaign. If a simulation diverges, each case of a batch is flown alone so the others keep
    their results; a diverged case alone is a failed run with its message. ``wall_s`` is the batch's wall time
    shared out over its cases."""
    from attitude_rl.dynamics.plant import SimulationDiverged
    from attitude_rl.experiments.evaluate import make_any_controller, summarize_run
    from attitude_rl.experiments.simulate import run_closed_loop_batch
    from attitude_rl.experiments.workers import use_one_core

    use_one_core()
    t0 = time.perf_counter()
    scs = [_with_controller_settings(case_scenario(c), controller_settings) for c in cases]
    rows = [_row(c, sc, controller) for c, sc in zip(cases, scs, strict=True)]
    try:
        trs = run_closed_loop_batch(scs, make_any_controller(controller, scs))
        for row, tr, sc, c in zip(rows, trs, scs, cases, strict=True):
            row.update(_metrics(summarize_run(tr, sc), tr, sc, c.fault, success_window_s, requirement_deg))
    except SimulationDiverged as exc:
        if len(cases) > 1:
            return [run_cases([c], controller, success_window_s, controller_settings, requirement_deg)[0]
                    for c in cases]
        rows[0].update(success=False, success_0p25=False, success_0p01=False, requirement_deg=requirement_deg,
                       error=str(exc).splitlines()[0], wall_s=time.perf_counter() - t0)
        return rows
    wall = (time.perf_counter() - t0) / len(cases)
    for row in rows:
        row["wall_s"] = wall
    return rows


# The nine scenario files of the reported campaign (README, docs/results/campaign/) and of the tuning. Seeds 0 and 1
# are the reported campaign's; the tuning seeds are never reported: gains (scripts/tune_pid.py) and a flight seed
# (`ship --select validation`) are chosen on them.
CAMPAIGN_SCENARIOS = ("fault-mid-slew-30", "fault-mid-slew-90", "rw1-fault", "rw2-fault", "rw3-fault",
                      "rw0-degraded-50", "rw0-stuck-torque", "disturbances-x3", "sensor-noise")
TUNING_SEEDS = (100, 101, 102)


def tuning_spec(runs: int = 54) -> CampaignSpec:
    """The tuning campaign: the nine files, seeds 100-102, 1500 s per case (54 cases in docs/controllers.md)."""
    from attitude_rl.resources import SCENARIO_DIR

    return CampaignSpec(controllers=(), seeds=TUNING_SEEDS, runs=runs, duration_s=1500.0,
                        scenarios=tuple(str(SCENARIO_DIR / f"{s}.yaml") for s in CAMPAIGN_SCENARIOS))


def fly_cases(spec: CampaignSpec, controller: str, controller_settings: dict | None = None) -> list[dict]:
    """Every case of ``spec`` flown by ``controller`` in this process, one batch per scenario file; rows in case
    order (the columns of ``campaign.csv``). ``controller_settings``: updates of each case's ``controller``
    section, e.g. ``{"pid": {"Ki": 0.3}}`` (a candidate of a tuning)."""
    groups: dict[str, list[Case]] = {}
    for k in range(spec.runs):
        c = draw_case(spec, k)
        groups.setdefault(c.scenario_file, []).append(c)
    rows = [r for g in groups.values()
            for r in run_cases(g, controller, spec.success_window_s, controller_settings, spec.requirement_deg)]
    return sorted(rows, key=lambda r: r["case"])


def _with_controller_settings(sc: Scenario, settings: dict | None) -> Scenario:
    if not settings:
        return sc
    c = sc.controller
    update = {k: getattr(c, k).model_copy(update=v) if isinstance(v, dict) else v for k, v in settings.items()}
    return sc.model_copy(update={"controller": c.model_copy(update=update)})


def run_case(case: Case, controller: str, success_window_s: float, requirement_deg: float = 0.25) -> dict:
    """One (case, controller) simulation; a diverged simulation is a failed run with its message."""
    return run_cases([case], controller, success_window_s, requirement_deg=requirement_deg)[0]


def batches(todo: list[tuple[Case, str]], size: int) -> list[tuple[list[Case], str]]:
    """The (case, controller) runs to do, grouped per controller and scenario file into batches of ``size``."""
    groups: dict[tuple[str, str, float], list[Case]] = {}
    for case, ctrl in todo:
        groups.setdefault((ctrl, case.scenario_file, case.duration_s), []).append(case)
    return [(cs[i:i + size], ctrl) for (ctrl, _, _), cs in groups.items() for i in range(0, len(cs), size)]


def read_done(path: Path) -> list[dict]:
    """The finished rows of ``campaign.csv``; a row cut short by an interruption is dropped (and the file
    rewritten without it), so that run is computed again."""
    if not path.exists():
        return []
    with path.open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    complete = [r for r in rows if r.get("wall_s") not in (None, "") and None not in r]
    if len(complete) != len(rows):
        _write_rows(path, complete)
    return complete


def _write_rows(path: Path, rows: list[dict]) -> None:
    """``campaign.csv`` with exactly ``rows``, atomically."""
    write_csv_atomic(path, rows, COLUMNS)


class CampaignMismatch(ValueError):
    pass


def input_hashes(spec: CampaignSpec) -> dict[str, str]:
    """SHA-256 of every file the campaign's rows are computed from: each scenario file and each policy file flown
    (a shipped name's file, or a NAME.npz given), keyed by the name the campaign gives it."""
    import hashlib

    from attitude_rl.experiments.registry import SHIPPED, policy_file

    files = {f: Path(f) for f in spec.scenarios}
    for c in spec.controllers:
        path = policy_file(c) if c in SHIPPED else Path(c) if c.endswith(".npz") else None
        if path is not None and path.is_file():
            files[c] = path
    return {k: hashlib.sha256(p.read_bytes()).hexdigest() for k, p in files.items() if p.is_file()}


BATCH_SIZE = 8  # cases per Ray task: the batched loop's gain with tasks enough for every worker


def run_campaign(spec: CampaignSpec, out: Path, address: str | None = None, progress=None,
                 batch_size: int = BATCH_SIZE) -> list[dict]:
    """Run (or resume) the campaign into ``out``; returns every row of ``campaign.csv``. Each Ray task flies
    one controller on a batch of cases (:func:`run_cases`); each batch's rows are appended as it finishes. The
    finished campaign's summary is written beside its rows (:func:`write_report`: ``campaign_summary.csv``,
    ``campaign_paired.csv``, ``campaign.png``), what ``attitude-rl campaign`` prints."""
    return run_campaign_with_report(spec, out, address, progress, batch_size)[0]


def run_campaign_with_report(spec: CampaignSpec, out: Path, address: str | None = None, progress=None,
                             batch_size: int = BATCH_SIZE) -> tuple[list[dict], CampaignReport, list[Path]]:
    """:func:`run_campaign`, and the :class:`CampaignReport` it wrote beside the rows, and the files written."""
    out.mkdir(parents=True, exist_ok=True)
    with RunLock(out, "a campaign"):  # two processes appending to one campaign.csv would run every case twice
        rows = _run_campaign(spec, out, address, progress, batch_size)
        report = campaign_report(rows, spec)
        return rows, report, write_report(report, rows, spec, out)


@dataclass(frozen=True)
class CampaignReport:
    """A finished campaign's summary: one row per requirement and controller (success with Wilson intervals,
    paired McNemar tests against ``pid-fdir``, feasibility), and the paired differences with ``pid-fdir`` over the
    cases both solve (bootstrap intervals), as :mod:`attitude_rl.analysis.campaign_summary` computes them."""

    summary: list[dict]
    paired: list[dict]


def campaign_report(rows: list[dict], spec: CampaignSpec) -> CampaignReport:
    from attitude_rl.analysis.campaign_summary import paired_metrics, summarize_campaign

    ctrls = list(spec.controllers)
    return CampaignReport(summarize_campaign(rows, ctrls), paired_metrics(rows, ctrls))


def write_report(report: CampaignReport, rows: list[dict], spec: CampaignSpec, out: Path) -> list[Path]:
    """``campaign_summary.csv``, ``campaign_paired.csv`` (when there are paired rows) and ``campaign.png`` in
    ``out``; returns the files written, ``campaign.csv`` first."""
    from attitude_rl.analysis.campaign_summary import plot_campaign, write_summary

    files = [out / "campaign.csv", out / "campaign_summary.csv"]
    write_summary(report.summary, files[1])
    if report.paired:
        files.append(out / "campaign_paired.csv")
        write_summary(report.paired, files[-1])
    files.append(plot_campaign(rows, list(spec.controllers), out / "campaign.png", spec.success_window_s))
    return files


def _check_spec_file(spec_file: Path, spec: CampaignSpec, inputs: dict, out: Path) -> None:
    """:class:`CampaignMismatch` unless ``spec_file`` (if there) describes this campaign: its settings and the
    contents of the files it was computed from."""
    if not spec_file.exists():
        return
    try:
        old = json.loads(spec_file.read_bytes().decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError, RecursionError):
        old = None
    if not isinstance(old, dict):
        raise CampaignMismatch(f"{spec_file} is not a campaign description (not the JSON object this command "
                               "writes): use another --out, or remove it to take the rows in campaign.csv "
                               "as this campaign's")
    old_inputs = old.pop("inputs", None)
    old = {**CampaignSpec.defaults_json(), **old}  # a setting added since: the value it had implicitly
    if old != spec.to_json():
        diff = [k for k in old if old[k] != spec.to_json().get(k)]
        raise CampaignMismatch(f"{out} holds a campaign with other settings ({', '.join(diff)}); resume it "
                               "with the same arguments or use another --out")
    if old_inputs is not None and old_inputs != inputs:
        changed = sorted(k for k in set(inputs) | set(old_inputs) if inputs.get(k) != old_inputs.get(k))
        raise CampaignMismatch(f"{out} holds a campaign computed from other file contents ({', '.join(changed)} "
                               "changed since its rows were written): its rows are not this campaign's; use "
                               "another --out, or remove the folder to compute them again")


def _run_campaign(spec: CampaignSpec, out: Path, address: str | None, progress, batch_size: int) -> list[dict]:
    import ray

    spec_file, csv_file = out / "campaign.json", out / "campaign.csv"
    inputs = input_hashes(spec)
    _check_spec_file(spec_file, spec, inputs, out)
    write_atomic(spec_file, json.dumps({**spec.to_json(), "inputs": inputs}, indent=2).encode())
    rows = read_done(csv_file)
    done = {(int(r["case"]), r["controller"]) for r in rows}
    cases = [draw_case(spec, k) for k in range(spec.runs)]
    todo = [(c, ctrl) for c in cases for ctrl in spec.controllers if (c.case, ctrl) not in done]
    if progress is not None:
        progress(len(done), len(done) + len(todo))
    if not todo:
        return _in_case_order(rows, spec, csv_file)
    started = start_ray(address)
    try:
        task = ray.remote(run_cases)
        pending = [task.remote(cs, ctrl, spec.success_window_s, None, spec.requirement_deg)
                   for cs, ctrl in batches(todo, batch_size)]
        new_file = not csv_file.exists()
        with csv_file.open("a", newline="") as fh:
            writer = csv.DictWriter(fh, fieldnames=COLUMNS)
            if new_file:
                writer.writeheader()
            while pending:
                ready, pending = ray.wait(pending, num_returns=1)
                for row in ray.get(ready[0]):
                    writer.writerow(row)
                    rows.append({k: "" if v is None else str(v) for k, v in row.items()})  # as csv writes it
                fh.flush()
                if progress is not None:
                    progress(len(rows), len(done) + len(todo))
    finally:
        if started:
            ray.shutdown()
    return _in_case_order(rows, spec, csv_file)


def _in_case_order(rows: list[dict], spec: CampaignSpec, csv_file: Path) -> list[dict]:
    """The finished campaign's rows by case, then controller as listed, and ``campaign.csv`` rewritten so
    (atomically: :func:`~attitude_rl.files.write_atomic`). Rows are appended in the order Ray tasks finish, which
    differs between runs and machines; the finished file does not."""
    order = {c: i for i, c in enumerate(spec.controllers)}
    rows = sorted(rows, key=lambda r: (int(r["case"]), order.get(r["controller"], len(order)), r["controller"]))
    _write_rows(csv_file, rows)
    return rows
