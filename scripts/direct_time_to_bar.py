"""Time to the bar of a direct-torque sweep from its own training-time evaluations (issue 21, point 5, partial):
the post-fault RMS on the paper case that ``attitude-rl train`` logs every ``training.eval_every`` env steps
(TensorBoard ``eval/rms_post_fault_deg``), against the PD's 0.267 deg, with the minutes since the run's first
logged scalar. Paper case only (``benchmarks/bench_learn.py`` adds the 16 validation episodes' mean).

    .venv/bin/python scripts/direct_time_to_bar.py runs/direct/td3hd-s0 runs/direct/td3hd-s1 runs/direct/td3hd-s2
"""

from __future__ import annotations

import glob
import sys

from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

PD_RMS_POST_DEG = 0.2669986140565897  # the paper PD on the paper case (docs/results/paper/metrics.csv)


def main() -> None:
    for run in sys.argv[1:]:
        f = sorted(glob.glob(f"{run}/tb/*/events*"))[-1]
        ea = EventAccumulator(f)
        ea.Reload()
        first = min(e.wall_time for t in ea.Tags()["scalars"] for e in ea.Scalars(t))
        pts = [(e.step, e.value, (e.wall_time - first) / 60) for e in ea.Scalars("eval/rms_post_fault_deg")]
        hit = next((p for p in pts if p[1] < PD_RMS_POST_DEG), None)
        curve = ", ".join(f"{st:,}: {v:.3g} deg ({m:.1f} min)" for st, v, m in pts)
        bar = f"{hit[0]:,} steps, {hit[2]:.1f} min" if hit else "not reached"
        print(f"{run}: {curve} | first below the PD: {bar}")


if __name__ == "__main__":
    main()
