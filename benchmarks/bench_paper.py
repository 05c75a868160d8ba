"""Wall time of the main job (``attitude-rl paper``: six controllers on the 8000 s paper scenario, 13 figures,
metrics and report; target: under 2 minutes on this machine), with its two parts, and the closed-loop speed of
each controller, medians of ``--repeats`` runs in one process (numba caches warm after the first).

    .venv/bin/python benchmarks/bench_paper.py [--repeats 3] [--quick]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from attitude_rl.experiments.evaluate import evaluate
from attitude_rl.experiments.paper import available_controllers, paper_scenario, run_paper, write_outputs


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    sc = paper_scenario(args.quick)
    names, missing = available_controllers()
    print(f"controllers: {', '.join(names)}" + (f" (missing: {', '.join(missing)})" if missing else ""))
    evaluate("pd", sc)  # warm-up: compilation caches, imports
    sims, figs = [], []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        results = run_paper(args.quick)
        t1 = time.perf_counter()
        with tempfile.TemporaryDirectory() as d:
            write_outputs(results, Path(d), sc, args.quick)
        sims.append(t1 - t0)
        figs.append(time.perf_counter() - t1)
    total = [a + b for a, b in zip(sims, figs, strict=True)]
    med = statistics.median
    print(f"paper ({sc.simulation.duration_s:g} s horizon), median of {args.repeats}: total {med(total):.1f} s = "
          f"simulations {med(sims):.1f} s (2 processes) + figures/report {med(figs):.1f} s")
    for n in names:
        t0 = time.perf_counter()
        evaluate(n, sc)
        dt = time.perf_counter() - t0
        print(f"  {n:8s} one closed-loop run: {dt:6.2f} s ({sc.simulation.duration_s / dt:,.0f} simulated s per s)")


if __name__ == "__main__":
    main()
