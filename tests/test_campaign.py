"""Monte Carlo campaigns: case draws, statistics, Ray execution and resume."""

import csv
import math

import numpy as np
import pytest
from conftest import ROOT, with_updates
from typer.testing import CliRunner

from attitude_rl.cli import app
from attitude_rl.experiments.campaign import (
    CampaignMismatch,
    CampaignSpec,
    bootstrap_mean_ci,
    case_scenario,
    draw_case,
    run_campaign,
    summarize_campaign,
    wilson_interval,
)

SLEW = str(ROOT / "scenarios" / "fault-mid-slew-30.yaml")
RW1 = str(ROOT / "scenarios" / "rw1-fault.yaml")


def test_wilson_interval_known_values():
    lo, hi = wilson_interval(0, 10)
    assert lo == pytest.approx(0.0, abs=1e-12) and hi == pytest.approx(0.2775, abs=1e-4)
    lo, hi = wilson_interval(5, 10)
    assert lo == pytest.approx(0.2366, abs=1e-4) and hi == pytest.approx(0.7634, abs=1e-4)
    assert all(math.isnan(v) for v in wilson_interval(0, 0))


def test_bootstrap_interval_covers_the_mean_and_shrinks():
    rng = np.random.default_rng(0)
    small, big = rng.lognormal(0, 1, 20), rng.lognormal(0, 1, 2000)
    m, lo, hi = bootstrap_mean_ci(small)
    assert lo < m < hi
    m2, lo2, hi2 = bootstrap_mean_ci(big)
    assert hi2 - lo2 < hi - lo and lo2 < np.exp(0.5) < hi2  # true mean of lognormal(0, 1)
    assert bootstrap_mean_ci([float("inf"), 1.0, 3.0])[0] == 2.0


def test_cases_are_deterministic_and_keep_the_slew_at_the_fault():
    spec = CampaignSpec(("pd",), (SLEW, RW1), (0, 1), runs=6, duration_s=1000.0)
    a = [draw_case(spec, k) for k in range(6)]
    assert a == [draw_case(spec, k) for k in range(6)]
    assert len({c.fault.kind for c in a} | {draw_case(spec, k).fault.kind for k in range(6, 40)}) == 4
    c = a[0]
    assert c.scenario_file == SLEW and 300.0 <= c.fault.start_s <= 600.0
    sc = case_scenario(c)
    assert sc.faults == [c.fault] and sc.simulation.duration_s == 1000.0
    assert sc.target.schedule[0].t_s == c.fault.start_s  # the re-target moved with the fault
    angle = np.degrees(4 * np.arctan(np.linalg.norm(sc.initial.sigma_BN)))
    assert angle == pytest.approx(c.initial_angle_deg)


@pytest.mark.usefixtures("local_ray")
def test_campaign_on_ray_resumes_without_recomputing(tmp_path):
    spec = CampaignSpec(("pd", "pd-fdir"), (SLEW, RW1), (0,), runs=3, duration_s=200.0)
    out = tmp_path / "c"
    rows = run_campaign(spec, out)
    assert len(rows) == 6 and {r["controller"] for r in rows} == {"pd", "pd-fdir"}
    path = out / "campaign.csv"

    def without_wall_time(text):
        return [line.rsplit(",", 1)[0] for line in text.splitlines()]

    first_text = path.read_text()
    assert ",None," not in first_text  # an unresponsive fault has no parameter: an empty field, as on a resume
    lines = first_text.splitlines()
    path.write_text("\n".join(lines[:3]) + "\n" + lines[3][:25])  # interrupted after two runs, in a third's row
    calls = []
    rows2 = run_campaign(spec, out, progress=lambda done, total: calls.append((done, total)))
    assert calls[0] == (2, 6) and calls[-1] == (6, 6)  # two were kept, four computed
    with path.open() as fh:
        again = list(csv.DictReader(fh))
    key = lambda r: (r["case"], r["controller"])  # noqa: E731
    first = {key(r): r for r in rows}
    for r in again:  # the recomputed runs equal the first ones (deterministic cases)
        assert r["rms_post_deg"] == str(first[key(r)]["rms_post_deg"])
    assert len(rows2) == 6
    assert without_wall_time(path.read_text()) == without_wall_time(first_text)  # resumed = uninterrupted
    # the finished file is in case order, then controller as listed, whatever order the Ray tasks finished in
    assert [(r["case"], r["controller"]) for r in again] == [(str(k), c) for k in range(3) for c in ("pd", "pd-fdir")]
    table = summarize_campaign(rows2, ["pd", "pd-fdir"])
    assert [(t["requirement_deg"], t["runs"]) for t in table] == [(0.25, 3), (0.25, 3), (0.01, 3), (0.01, 3)]
    assert all(0.0 <= t["success_rate"] <= 1.0 for t in table)
    shuffled = [rows2[i] for i in np.random.default_rng(3).permutation(len(rows2))]
    assert [list(map(str, t.values())) for t in summarize_campaign(shuffled, ["pd", "pd-fdir"])] == [
        list(map(str, t.values())) for t in table]  # means and bootstrap intervals do not depend on row order
    with pytest.raises(CampaignMismatch, match="runs"):
        run_campaign(CampaignSpec(("pd", "pd-fdir"), (SLEW, RW1), (0,), runs=4, duration_s=200.0), out)


def test_campaign_cli_bad_input():
    res = CliRunner().invoke(app, ["campaign", "--controllers", "pd,lqr", "--scenarios", SLEW])
    assert res.exit_code == 2 and "lqr" in res.output
    res = CliRunner().invoke(app, ["campaign", "--controllers", "pd", "--scenarios", str(ROOT / "nope.yaml")])
    assert res.exit_code == 2 and "nope.yaml" in res.output


def test_campaign_cli_unreachable_ray_address_is_refused_fast(tmp_path):
    """An address where nothing listens (Ray itself would wait minutes) or that is no HOST:PORT: exit 2 with
    the address named, before any run."""
    import socket
    import time

    with socket.socket() as s:  # a free port: nothing listens there once closed
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    for address, words in ((f"127.0.0.1:{port}", "cannot reach"), ("nonsense", "HOST:PORT")):
        t0 = time.perf_counter()
        res = CliRunner().invoke(app, ["campaign", "--controllers", "pd", "--scenarios", SLEW, "--runs", "1",
                                       "--out", str(tmp_path / "c"), "--address", address])
        assert res.exit_code == 2 and words in res.output and address in res.output, res.output
        assert time.perf_counter() - t0 < 20


@pytest.mark.usefixtures("local_ray")
def test_campaign_scenario_by_bare_name(tmp_path, monkeypatch):
    """A shipped scenario's bare name, from a directory without it: the cases read the shipped file."""
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "c"
    res = CliRunner().invoke(app, ["campaign", "--controllers", "pd", "--scenarios", SLEW.rsplit("/", 1)[1], "--runs",
                                   "1", "--duration-s", "300", "--out", str(out)])
    assert res.exit_code == 0, res.output
    rows = list(csv.DictReader((out / "campaign.csv").open()))
    assert len(rows) == 1 and rows[0]["error"] == ""


def test_campaign_with_an_unreadable_description_is_refused(tmp_path):
    """A campaign.json that is not the JSON object the command writes (truncated, binary, a list): refused with
    the file named, before any run (it is written atomically, so a kill cannot leave it so)."""
    spec = CampaignSpec(("pd",), (SLEW,), (0,), runs=1, duration_s=300.0)
    for content in (b'{"controllers": ["pd"', bytes(range(256)), b"[1, 2]"):
        out = tmp_path / f"c{len(content)}"
        out.mkdir()
        (out / "campaign.json").write_bytes(content)
        with pytest.raises(CampaignMismatch, match="not a campaign description"):
            run_campaign(spec, out)


def test_paired_success_counts_cases_won_and_lost():
    from attitude_rl.analysis.campaign_summary import paired_success
    from attitude_rl.analysis.statistics import mcnemar_exact_p

    ref = [True] * 10 + [False] * 10
    new = [True] * 8 + [False] * 2 + [True] * 9 + [False]  # loses 2 cases, wins 9
    rows = [{"case": k, "controller": c, "success": str(v)} for c, vals in (("pid-fdir", ref), ("x", new))
            for k, v in enumerate(vals)]
    wins, losses, p = paired_success(rows, "x")
    assert (wins, losses) == (9, 2)
    assert p == pytest.approx(2 * sum(math.comb(11, i) for i in range(3)) / 2**11)  # 0.0654
    assert mcnemar_exact_p(0, 0) == 1.0 and mcnemar_exact_p(5, 5) == 1.0 and mcnemar_exact_p(0, 19) < 1e-5
    assert math.isnan(paired_success(rows, "pid-fdir")[2])  # against itself
    assert math.isnan(paired_success(rows, "x", reference="pid-oracle")[2])  # reference not flown
    table = summarize_campaign([{**r, "rms_post_deg": 1.0} for r in rows], ["x"])
    assert (table[0]["paired_wins"], table[0]["paired_losses"]) == (9, 2)


@pytest.mark.usefixtures("local_ray")
def test_campaign_folder_in_use_is_refused(tmp_path):
    """A second campaign into the same folder (both would append every case to one campaign.csv): refused."""
    from attitude_rl.experiments.checkpoints import RunLock, RunLocked

    out = tmp_path / "c"
    spec = CampaignSpec(("pd",), (SLEW,), (0,), runs=1, duration_s=300.0)
    with RunLock(out, "a campaign"), pytest.raises(RunLocked, match="a campaign is already using"):
        run_campaign(spec, out)
    res = CliRunner().invoke(app, ["campaign", "--controllers", "pd", "--scenarios", SLEW, "--runs", "1",
                                   "--duration-s", "300", "--out", str(out)])
    assert res.exit_code == 0, res.output  # free again once the first is done


@pytest.mark.usefixtures("local_ray")
def test_campaign_at_a_requirement_reports_it_and_the_two_levels(tmp_path):
    """--requirement-deg: success at it, the requirement_deg column; the summary at it, 0.25 and 0.01 deg; the
    paired differences with pid-fdir written beside."""
    out = tmp_path / "c"
    res = CliRunner().invoke(app, ["campaign", "--controllers", "pd,pid-fdir", "--scenarios", RW1, "--runs", "2",
                                   "--duration-s", "300", "--requirement-deg", "0.05", "--out", str(out)])
    assert res.exit_code == 0, res.output
    with (out / "campaign.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert {r["requirement_deg"] for r in rows} == {"0.05"}
    for r in rows:  # success at the requirement is the settle time at it within the window, held
        settle = float(r["settle_post_s"])
        assert (r["success"] == "True") == (settle <= 300.0)
        assert float(r["settle_0p01_s"]) >= settle >= float(r["settle_0p25_s"])  # a finer band takes longer
    with (out / "campaign_summary.csv").open() as fh:
        summary = list(csv.DictReader(fh))
    assert [(s["requirement_deg"], s["controller"]) for s in summary] == [
        (lvl, c) for lvl in ("0.25", "0.05", "0.01") for c in ("pd", "pid-fdir")]
    assert (out / "campaign_paired.csv").exists()
    res = CliRunner().invoke(app, ["campaign", "--controllers", "pd", "--scenarios", RW1, "--requirement-deg", "0",
                                   "--out", str(tmp_path / "d")])
    assert res.exit_code == 2 and "--requirement-deg" in res.output


def test_momentum_budget_separates_a_saturating_stuck_wheel():
    """At rest with idle wheels a stuck wheel's momentum fits in the other three (the pyramid takes each of them
    to its limit, less nothing); with the others already spinning against it, it does not."""
    from types import SimpleNamespace

    from attitude_rl.analysis.momentum_budget import momentum_budget
    from attitude_rl.config import load_scenario
    from attitude_rl.config.scenario import FaultConfig

    sc = with_updates(load_scenario(RW1), disturbances={"constant_torque_nm": [0.0, 0.0, 0.0]})
    z = np.zeros((3, 3))

    def traj(Omega):  # the stuck wheel (1 mN m) reaches its limit 73 s after the fault at 10 s
        return SimpleNamespace(t_s=np.array([0.0, 10.0, 400.0]), omega_BR_B=z, sigma_BR=z, sigma_BN=z, sigma_RN=z,
                               Omega=np.tile(Omega, (3, 1)))

    stuck = FaultConfig(wheel=0, kind="stuck_torque", torque_nm=0.001, start_s=10.0)
    at_rest = momentum_budget(sc, traj(np.zeros(4)), stuck)
    assert at_rest.feasible and at_rest.margin == pytest.approx(0.0, abs=1e-9)  # exactly at the limit
    against = momentum_budget(sc, traj(np.array([0.0, -20.0, 20.0, -20.0])), stuck)
    assert not against.feasible and against.margin < 0
    coast = momentum_budget(sc, traj(np.array([50.0, 0, 0, 0])), FaultConfig(wheel=0, kind="unresponsive",
                                                                              start_s=10.0))
    assert coast.feasible and coast.margin > 0.5
    # a constant disturbance over the rest of the run is the others' to hold too
    windy = with_updates(sc, disturbances={"constant_torque_nm": [-3e-5, -3e-5, -3e-5]})
    assert not momentum_budget(windy, traj(np.zeros(4)), stuck).feasible
