"""Time to the bar of a direct-torque sweep from its own training-time evaluations:
the post-fault RMS on the paper case that ``attitude-rl train`` logs every ``training.eval_every`` env steps
(TensorBoard ``eval/rms_post_fault_deg``), against the PD's own (flown here: 0.267 deg), with the minutes
since the run's first logged scalar. Paper case only (``benchmarks/bench_learn.py`` adds the 16 validation
episodes' mean).

    .venv/bin/python scripts/direct_time_to_bar.py runs/direct/td3hd-s0 runs/direct/td3hd-s1 runs/direct/td3hd-s2
"""

from __future__ import annotations

import glob
import sys

from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

from attitude_rl.experiments.validation import pd_bar_deg  # the bar of bench_learn.py --bar pd


def main() -> None:
    bar_deg = pd_bar_deg()
    for run in sys.argv[1:]:
        f = sorted(glob.glob(f"{run}/tb/*/events*"))[-1]
        ea = EventAccumulator(f)
        ea.Reload()
        first = min(e.wall_time for t in ea.Tags()["scalars"] for e in ea.Scalars(t))
        pts = [(e.step, e.value, (e.wall_time - first) / 60) for e in ea.Scalars("eval/rms_post_fault_deg")]
        hit = next((p for p in pts if p[1] < bar_deg), None)
        curve = ", ".join(f"{st:,}: {v:.3g} deg ({m:.1f} min)" for st, v, m in pts)
        bar = f"{hit[0]:,} steps, {hit[2]:.1f} min" if hit else "not reached"
        print(f"{run}: {curve} | first below the PD: {bar}")


if __name__ == "__main__":
    main()
