"""Why flight-mode seeds differ from ``pid-fdir`` after the paper case's fault, and by how much.

In flight mode the residual is gated off below 0.02 deg of measured error, and the paper case's post-fault error
peaks at 0.0015 deg: after the fault every seed flies ``pid-fdir``'s own loop, from the state its slew left. This
script measures (deterministic path, one process):

1. **paired** per-seed differences of post-fault RMS against ``pid-fdir`` over the paper case's 32-member
   ensemble (each member flown by both; mean relative difference with a bootstrap 95 % interval and the count of
   members where the seed is lower), so a seed's sign is not read off one run;
2. the wheel speeds each controller holds at the fault (t = 3000 s of the paper case);
3. ``pid-fdir`` alone, its wheels started with a null-space speed offset ``k (1, -1, 1, -1)`` rpm (no torque on the
   body): how much the post-fault RMS moves with the wheel speeds at the fault, nothing else changed;
4. the paper case with the fault moved to each other wheel (same kind and time): whether the seeds' order holds
   when another wheel fails;
5. with ``--null-space-gain K`` (N m s), each failing wheel again with ``pid-fdir``'s momentum management
   (``controller.pid.null_space_gain_nms``, default 1e-5) set to K, for ``pid-fdir`` and for the seeds flown over
   it: ``--null-space-gain 0`` shows what the differences were before the flight software removed the
   null-space momentum a slew leaves.

    .venv/bin/python scripts/post_fault_by_seed.py runs/flight3/td3hd-s0 runs/flight3/td3hd-s1 runs/flight3/td3hd-s2 \
        [--null-space-gain 0] [--out docs/results/flight/post_fault_by_seed.json]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from attitude_rl.experiments.ensemble import ensemble_scenarios, paired_stats
from attitude_rl.experiments.evaluate import make_any_controller, summarize_run
from attitude_rl.experiments.paper import paper_scenario
from attitude_rl.experiments.simulate import run_closed_loop_batch
from attitude_rl.files import write_atomic

NULL_OFFSETS_RPM = (-200, -100, -50, 0, 50, 100, 200)
FAULT_S = 3000.0


def paired(values: np.ndarray, base: np.ndarray) -> dict:
    """The ensemble comparison of the paper report (:func:`~attitude_rl.experiments.ensemble.paired_stats`)."""
    st = paired_stats({"rms_post_deg": values}, {"rms_post_deg": base})["rms_post_deg"]
    return {"mean_rel": st.mean_rel, "ci95_rel": [st.rel_low, st.rel_high], "members_lower": st.n_lower,
            "members": st.n_paired}


def by_wheel(sc, names: dict[str, str], wheels) -> dict:
    """Post-fault RMS of each controller with the scenario's faults moved to each wheel of ``wheels``."""
    out = {}
    for wheel in wheels:
        s = sc.model_copy(update={"faults": [f.model_copy(update={"wheel": wheel}) for f in sc.faults]})
        rms = {label: summarize_run(run_closed_loop_batch([s], make_any_controller(name, [s]))[0], s).rms_post_deg
               for label, name in names.items()}
        out[f"RW{wheel}"] = {label: {"rms_post_deg": float(v), "rel_to_pid_fdir": float(
            (v - rms["pid-fdir"]) / rms["pid-fdir"])} for label, v in rms.items()}
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("runs", nargs="+", help="training run folders (each with policy.npz)")
    ap.add_argument("--null-space-gain", type=float, default=None)
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    sc = paper_scenario()
    scs = [sc, *ensemble_scenarios(sc)]
    names = {"pid-fdir": "pid-fdir", **{Path(r).name: str(Path(r) / "policy.npz") for r in args.runs}}
    rms, omega_at_fault = {}, {}
    for label, name in names.items():
        trs = run_closed_loop_batch(scs, make_any_controller(name, scs))
        rms[label] = np.array([summarize_run(t, s).rms_post_deg for t, s in zip(trs, scs, strict=True)])
        i = int(np.searchsorted(trs[0].t_s, FAULT_S))
        omega_at_fault[label] = [float(v) for v in trs[0].Omega[i]]
    seeds = {label: {"paper_rms_post_deg": float(rms[label][0]),
                     "paper_rel_to_pid_fdir": float((rms[label][0] - rms["pid-fdir"][0]) / rms["pid-fdir"][0]),
                     "ensemble_paired": paired(rms[label][1:], rms["pid-fdir"][1:]),
                     "Omega_at_fault_rad_s": omega_at_fault[label]}
             for label in names if label != "pid-fdir"}
    offsets = {}
    for k in NULL_OFFSETS_RPM:
        s = sc.model_copy(update={"wheels": sc.wheels.model_copy(update={"initial_speed_rpm": [k, -k, k, -k]})})
        tr = run_closed_loop_batch([s], make_any_controller("pid-fdir", [s]))[0]
        i = int(np.searchsorted(tr.t_s, FAULT_S))
        offsets[str(k)] = {"rms_post_deg": float(summarize_run(tr, s).rms_post_deg),
                           "Omega_at_fault_rad_s": [float(v) for v in tr.Omega[i]]}
    other_wheels = by_wheel(sc, names, range(1, sc.wheels.n_wheels))
    both = {}
    if args.null_space_gain is not None:
        c = sc.controller
        sc_ns = sc.model_copy(update={"controller": c.model_copy(update={"pid": c.pid.model_copy(
            update={"null_space_gain_nms": args.null_space_gain})})})
        both = by_wheel(sc_ns, names, range(sc.wheels.n_wheels))
    result = {"null_space_gain_nms": sc.controller.pid.null_space_gain_nms,
              "pid_fdir": {"paper_rms_post_deg": float(rms["pid-fdir"][0]),
                           "ensemble_rms_post_mean_deg": float(rms["pid-fdir"][1:].mean()),
                           "Omega_at_fault_rad_s": omega_at_fault["pid-fdir"]},
              "seeds": seeds, "pid_fdir_null_space_offset_rpm": offsets, "fault_on_another_wheel": other_wheels,
              "pid_fdir_with_null_space_damping": {"gain_nms": args.null_space_gain, "by_failing_wheel": both}}
    print(f"pid-fdir: paper {rms['pid-fdir'][0]:.6e} deg, Omega at the fault {np.round(omega_at_fault['pid-fdir'], 2)}")
    for label, r in seeds.items():
        p = r["ensemble_paired"]
        print(f"{label}: paper {r['paper_rms_post_deg']:.6e} (relative {r['paper_rel_to_pid_fdir']:+.2e}), ensemble "
              f"paired {p['mean_rel']:+.2e} [{p['ci95_rel'][0]:+.2e}, {p['ci95_rel'][1]:+.2e}], "
              f"lower on {p['members_lower']}/{p['members']}; Omega at the fault "
              f"{np.round(r['Omega_at_fault_rad_s'], 2)}")
    for k, r in offsets.items():
        print(f"pid-fdir, null-space offset {k:>5s} rpm: post-fault RMS {r['rms_post_deg']:.4e} deg, RW0 at the "
              f"fault {r['Omega_at_fault_rad_s'][0]:.2f} rad/s")
    both_title = f" (pid-fdir with controller.pid.null_space_gain_nms {args.null_space_gain}, seeds over it)"
    for title, table in (("", other_wheels), (both_title, both)):
        for wheel, r in table.items():
            print(f"fault on {wheel}{title}: " + ", ".join(f"{label} {v['rel_to_pid_fdir']:+.2e}"
                                                          for label, v in r.items() if label != "pid-fdir")
                  + f" (pid-fdir {r['pid-fdir']['rms_post_deg']:.4e} deg)")
    if args.out:
        write_atomic(Path(args.out), (json.dumps(result, indent=1) + "\n").encode())
        print(f"written: {args.out}")


if __name__ == "__main__":
    main()
