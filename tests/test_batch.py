"""The batched closed loop: one code path for n >= 1; each spacecraft of a batch flies exactly as alone."""

import numpy as np
import pytest
from conftest import ROOT, with_updates

from attitude_rl.config import load_scenario
from attitude_rl.control.classical import FlightController, as_scenarios
from attitude_rl.experiments.campaign import CampaignSpec, draw_case, run_case, run_cases
from attitude_rl.experiments.ensemble import EnsembleSpec, ensemble_scenarios, ensemble_stats, paired_stats
from attitude_rl.experiments.evaluate import make_any_controller, summarize_run
from attitude_rl.experiments.simulate import run_closed_loop, run_closed_loop_batch

PAPER = ROOT / "scenarios" / "paper.yaml"
FIELDS = ("t_s", "sigma_BR", "omega_BR_B", "u_cmd", "u_app", "Omega")


def _short(sc, duration_s):
    return with_updates(sc, simulation={"duration_s": duration_s})


@pytest.mark.parametrize("controller", ["pd", "pd-fdir", "pd-oracle", "td3hd", "ppo"])
def test_batch_equals_each_spacecraft_alone(controller):
    base = _short(load_scenario(PAPER), 700.0)
    base = base.model_copy(update={"faults": [base.faults[0].model_copy(update={"start_s": 300.0})]})
    scs = ensemble_scenarios(base, EnsembleSpec(size=5, fault_window_s=150.0))
    noisy = scs[2].sensors.model_copy(update={"star_tracker_noise_arcsec": 5.0, "gyro_noise_rad_s": 1e-6})
    scs[2] = scs[2].model_copy(update={"sensors": noisy})
    ctrl = make_any_controller(controller, scs)
    assert isinstance(ctrl, FlightController) and ctrl.n == 5
    batch = run_closed_loop_batch(scs, ctrl)
    for sc, tr in zip(scs, batch, strict=True):
        alone = run_closed_loop(sc, make_any_controller(controller, sc))
        for f in FIELDS:
            np.testing.assert_array_equal(getattr(tr, f), getattr(alone, f), err_msg=f"{sc.name}: {f}")
        assert tr.events == alone.events
    assert not np.array_equal(batch[0].sigma_BR, batch[1].sigma_BR)  # the members differ


def test_campaign_batch_rows_equal_single_case_rows():
    """Campaign cases (other fault kinds, wheels, times, re-target schedules) in one batch."""
    spec = CampaignSpec(("pd-fdir",), (str(ROOT / "scenarios" / "fault-mid-slew-30.yaml"),), (0,), 4, 400.0)
    cases = [draw_case(spec, k) for k in range(4)]
    batch = run_cases(cases, "pd-fdir", 300.0)
    for case, row in zip(cases, batch, strict=True):
        alone = run_case(case, "pd-fdir", 300.0)
        for key in ("rms_pre_deg", "rms_post_deg", "max_post_deg", "effort_nms", "success"):
            assert row[key] == alone[key], key


def test_a_batch_must_share_the_plant():
    sc = load_scenario(PAPER)
    other = sc.model_copy(update={"spacecraft": sc.spacecraft.model_copy(update={"mass_kg": 99.0})})
    with pytest.raises(ValueError, match="another batch"):
        as_scenarios([sc, other])


def test_ensemble_is_seeded_and_prefix_stable():
    sc = load_scenario(PAPER)
    a = ensemble_scenarios(sc, EnsembleSpec(size=4))
    b = ensemble_scenarios(sc, EnsembleSpec(size=8))
    assert [s.model_dump() for s in a] == [s.model_dump() for s in b[:4]]
    starts = [s.faults[0].start_s for s in b]
    assert all(2700 <= t <= 3300 for t in starts) and len(set(starts)) == 8
    assert all(s.faults[0].wheel == 0 for s in b)


def test_ensemble_stats_skip_non_finite():
    sc = _short(load_scenario(PAPER), 3400.0)
    scs = ensemble_scenarios(sc, EnsembleSpec(size=3))
    trs = run_closed_loop_batch(scs, "pd")
    st = ensemble_stats([summarize_run(t, s) for t, s in zip(trs, scs, strict=True)])
    assert st["detection_delay_s"].n_finite == 0  # the fault-unaware PD never detects
    r = st["rms_post_deg"]
    assert r.n_finite == 3 and r.low <= r.mean <= r.high


def test_paired_stats_see_a_difference_that_overlapping_intervals_hide():
    """Members that vary a lot but differ by +1 % each: the two means' intervals overlap, the paired interval
    excludes zero, every member is higher; non-finite members and zero references are left out."""
    rng = np.random.default_rng(3)
    ref = rng.uniform(1.0, 3.0, 40)
    x = ref * 1.01
    x[0], ref[1] = np.nan, 0.0
    st = paired_stats({"m": x}, {"m": ref, "other": ref})["m"]
    a, b = ensemble_stats({"m": x})["m"], ensemble_stats({"m": ref})["m"]
    assert a.low < b.high  # the ensemble intervals overlap
    assert st.n_paired == 39 and st.n_higher == 39 and st.n_lower == 0  # member 0 (NaN) out; member 1 counted
    assert 0 < st.low <= st.mean_diff <= st.high
    assert st.mean_rel == pytest.approx(0.01, rel=1e-9) and st.rel_low == pytest.approx(0.01, rel=1e-6)
    assert set(paired_stats({"m": x, "z": x}, {"m": ref})) == {"m"}
