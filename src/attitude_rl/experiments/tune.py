"""``attitude-rl tune``: tune a classical controller's gains for one vehicle on fault cases sampled around it.

Method (docs/controllers.md, "Tuning a vehicle"): the campaign's case generator
(:func:`attitude_rl.experiments.campaign.draw_case`: random wheel, fault kind and parameter, fault time, initial
attitude up to 60 deg) on the one scenario file, with tuning seeds that no report uses (100-102 by default). The
candidates are the vehicle-derived defaults (:mod:`attitude_rl.config.vehicle`) and a grid around them: the
attitude loop's bandwidth scaled by 1/2 to 2 at the derived damping (``K`` by ``s^2``, ``P`` by ``s``), each with
the integral gain ``Ki`` at 1/3, 1 and 3 times its derived value (the integral limit follows ``P Ki``, the rule's).
Every candidate flies every tuning case; the score is the success rate at the requirement (0.25 deg within
300 s of the fault, held), ties broken by the mean post-fault RMS over the cases every candidate solves (the
method of ``scripts/tune_pid.py``); a candidate that loses a tuning case the derived gains hold ranks below them.
The winner and the derived defaults then fly check cases drawn with other seeds (200-201 by default); the winner is
written only if it holds every check case the derived defaults hold and does at least as well overall (success, then
mean RMS), else the derived numbers are written (and the command says so).

The work is kept beside the output (``<out>.tune/``: ``tune.json`` the settings, ``tuning.csv`` one row per
candidate and case, appended as each batch finishes), so an interrupted tuning rerun with the same arguments
skips what is done, as ``campaign`` does.
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from attitude_rl.config.vehicle import pid_defaults
from attitude_rl.experiments.campaign import CampaignMismatch, CampaignSpec, draw_case, run_cases
from attitude_rl.experiments.checkpoints import RunLock
from attitude_rl.files import write_atomic, write_csv_atomic

TUNING_SEEDS = (100, 101, 102)  # the campaign's tuning seeds: never reported
CHECK_SEEDS = (200, 201)  # the check of the winner against the derived defaults: neither tuned on nor reported
BANDWIDTH_FACTORS = (0.5, 0.707, 1.0, 1.414, 2.0)
KI_FACTORS = (1 / 3, 1.0, 3.0)
TUNED_KEYS = ("K_nm", "P_nms", "Ki", "integral_limit")
TUNABLE = ("pid-fdir", "pid-oracle")


@dataclass(frozen=True)
class TuneSpec:
    scenario: str  # the file as given (tune.json names no machine's path); its content is scenario_sha256
    scenario_sha256: str = ""
    controller: str = "pid-fdir"
    seeds: tuple[int, ...] = TUNING_SEEDS
    cases: int = 24
    check_seeds: tuple[int, ...] = CHECK_SEEDS
    check_cases: int = 16
    duration_s: float | None = None  # None: the scenario's own
    success_window_s: float = 300.0
    requirement_deg: float = 0.25

    def campaign(self, check: bool = False) -> CampaignSpec:
        return CampaignSpec(controllers=(self.controller,), scenarios=(self.scenario,),
                            seeds=self.check_seeds if check else self.seeds,
                            runs=self.check_cases if check else self.cases, duration_s=self.duration_s,
                            success_window_s=self.success_window_s, requirement_deg=self.requirement_deg)


@dataclass
class TuneResult:
    """What ``tune`` found: the derived and the written gains, their scores on the tuning and the check cases."""

    derived: dict
    tuned: dict
    written: dict
    ranking: list[tuple[float, float, dict]]  # (success, mean RMS over the cases all solve, candidate)
    check: dict[str, dict]  # "derived" / "tuned" -> {"success": ..., "rms_post_deg": ..., "success_0p01": ...}
    kept_derived: bool


def candidates(sc) -> list[dict]:
    """The scenario's own gains (derived or given) first, then the grid around them (see the module docstring)."""
    pid = sc.controller.pid
    v = sc.vehicle
    out = [{k: getattr(pid, k) for k in TUNED_KEYS}]
    for s in BANDWIDTH_FACTORS:
        for f in KI_FACTORS:
            if s == 1.0 and f == 1.0:
                continue
            K, P, Ki = pid.K_nm * s * s, pid.P_nms * s, pid.Ki * f
            out.append({"K_nm": K, "P_nms": P, "Ki": Ki, "integral_limit": pid_defaults(v, K, P, Ki)["integral_limit"]})
    return out


def _cases_by_file(spec: CampaignSpec):
    return [draw_case(spec, k) for k in range(spec.runs)]


def _score(rows: list[dict]) -> tuple[float, float]:
    return float(np.mean([r["success"] for r in rows])), float(np.mean([r["rms_post_deg"] for r in rows]))


def _truthy(v) -> bool:
    return v is True or v == "True"


def rank(rows: list[dict], cands: list[dict]) -> list[tuple[float, float, dict]]:
    """Success, then the mean post-fault RMS over the cases every candidate solves (paired). A candidate that loses
    a case the first one (the derived gains) holds ranks below it whatever its score: a tuning never trades a case
    the vehicle's own defaults hold for others."""
    solved = {r["case"] for r in rows} - {r["case"] for r in rows if not _truthy(r["success"])}
    held = {r["case"] for r in rows if int(r["candidate"]) == 0 and _truthy(r["success"])}
    out = []
    for i, cand in enumerate(cands):
        mine = [r for r in rows if int(r["candidate"]) == i]
        succ = float(np.mean([_truthy(r["success"]) for r in mine]))
        if i > 0 and not held <= {r["case"] for r in mine if _truthy(r["success"])}:
            succ = -1.0 + succ  # a regression: below every candidate that keeps the derived gains' cases
        rms = [float(r["rms_post_deg"]) for r in mine if r["case"] in solved]
        out.append((succ, float(np.mean(rms)) if rms else math.inf, cand))
    return sorted(out, key=lambda r: (-r[0], r[1]))


def _fly(cases, spec: TuneSpec, cand: dict) -> list[dict]:
    return run_cases(cases, spec.controller, spec.success_window_s, {"pid": cand}, spec.requirement_deg)


COLUMNS = ("candidate", "case", "seed", "fault_wheel", "fault_kind", "success", "success_0p01", "rms_post_deg",
           "max_post_deg", "error", *TUNED_KEYS)


def _row(i: int, cand: dict, r: dict) -> dict:
    return {"candidate": i, **{k: r.get(k) for k in COLUMNS if k in r}, **cand}


def run_tune(spec: TuneSpec, work: Path, scenario, address: str | None = None, progress=None) -> TuneResult:
    """Tune (or resume tuning) into the folder ``work``; ``scenario`` is the loaded ``spec.scenario``."""
    work.mkdir(parents=True, exist_ok=True)
    with RunLock(work, "a tuning"):
        return _run_tune(spec, work, scenario, address, progress)


def _check_spec(work: Path, spec: TuneSpec) -> None:
    spec_file = work / "tune.json"
    mine = json.loads(json.dumps(asdict(spec)))
    if spec_file.exists():
        try:
            old = json.loads(spec_file.read_bytes().decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError, RecursionError):
            old = None
        if old != mine:
            diff = sorted(k for k in mine if not isinstance(old, dict) or old.get(k) != mine[k])
            raise CampaignMismatch(f"{work} holds a tuning with other settings ({', '.join(diff) or 'unreadable'}); "
                                   "rerun with the same arguments or remove it")
    write_atomic(spec_file, json.dumps(mine, indent=2).encode())


def _read_rows(path: Path) -> list[dict]:
    if not path.exists():
        return []
    with path.open(newline="") as fh:
        rows = [r for r in csv.DictReader(fh) if None not in r and r.get("rms_post_deg") not in (None, "")]
    write_csv_atomic(path, rows, COLUMNS)
    return rows


def _run_tune(spec: TuneSpec, work: Path, sc, address, progress) -> TuneResult:
    _check_spec(work, spec)
    cands = candidates(sc)
    csv_file = work / "tuning.csv"
    rows = _read_rows(csv_file)
    done = {int(r["candidate"]) for r in rows}
    cases = _cases_by_file(spec.campaign())
    todo = [i for i in range(len(cands)) if i not in done]
    total = len(cands) + 2
    if progress is not None:
        progress(len(done), total)
    for i, result in _map(todo, cases, spec, cands, address):
        new = [_row(i, cands[i], r) for r in result]
        rows += [{k: "" if v is None else str(v) for k, v in r.items()} for r in new]
        write_csv_atomic(csv_file, rows, COLUMNS)
        if progress is not None:
            progress(len({int(r["candidate"]) for r in rows}), total)
    ranking = rank(rows, cands)
    best = ranking[0][2]
    derived = cands[0]
    check_cases = _cases_by_file(spec.campaign(check=True))
    check, solved = {}, {}
    for name, cand in (("derived", derived), ("tuned", best)):
        r = _fly(check_cases, spec, cand)
        check[name] = {"success": float(np.mean([x["success"] for x in r])),
                       "success_0p01": float(np.mean([x["success_0p01"] for x in r])),
                       "rms_post_deg": float(np.mean([x["rms_post_deg"] for x in r]))}
        solved[name] = {x["case"] for x in r if x["success"]}
        if progress is not None:
            progress(len(cands) + (1 if name == "derived" else 2), total)
    d, t = check["derived"], check["tuned"]
    # written only if it holds every check case the derived gains hold and does at least as well overall
    keep_derived = (not solved["derived"] <= solved["tuned"]
                    or (t["success"], -t["rms_post_deg"]) < (d["success"], -d["rms_post_deg"]))
    return TuneResult(derived=derived, tuned=best, written=derived if keep_derived else best, ranking=ranking,
                      check=check, kept_derived=keep_derived)


def _map(todo: list[int], cases, spec: TuneSpec, cands: list[dict], address: str | None):
    """``(candidate index, rows)`` of each candidate still to fly: in this process, or as Ray tasks on the cluster
    at ``address``."""
    if address is None:
        for i in todo:
            yield i, _fly(cases, spec, cands[i])
        return
    import ray

    from attitude_rl.experiments.workers import start_ray

    started = start_ray(address)
    try:
        task = ray.remote(run_cases)
        pending = {task.remote(cases, spec.controller, spec.success_window_s, {"pid": cands[i]},
                               spec.requirement_deg): i for i in todo}
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            yield pending.pop(ready[0]), ray.get(ready[0])
    finally:
        if started:
            ray.shutdown()


def tuned_yaml(source_text: str, pid: dict, command: str) -> str:
    """The scenario file's YAML with ``controller.pid`` set to ``pid`` (other keys kept), under a header saying
    how it was made."""
    import yaml

    data = yaml.safe_load(source_text)
    controller = dict(data.get("controller") or {})
    controller["pid"] = {**dict(controller.get("pid") or {}), **{k: float(pid[k]) for k in TUNED_KEYS}}
    data["controller"] = controller
    comments = [line for line in source_text.splitlines() if line.startswith("#")]
    header = [*comments, f"# controller.pid: tuned by `{command}` (attitude_rl.experiments.tune)."]
    return "\n".join(header) + "\n" + yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=120)


__all__ = ["CHECK_SEEDS", "TUNABLE", "TUNING_SEEDS", "TuneResult", "TuneSpec", "candidates", "rank",
           "run_tune", "tuned_yaml"]
