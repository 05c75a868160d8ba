"""Wall time of the main job (``attitude-rl paper``: six controllers on the 8000 s paper scenario and its
32-member ensemble, 13 figures, metrics and report; target: under 60 s on this machine), with its two parts, and
the closed-loop speed of each controller alone and in a batch of 33, medians of ``--repeats`` runs in one
process (numba caches warm after the first).

    .venv/bin/python benchmarks/bench_paper.py [--repeats 3] [--quick]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from attitude_rl.experiments.ensemble import EnsembleSpec, ensemble_scenarios
from attitude_rl.experiments.evaluate import evaluate, make_any_controller
from attitude_rl.experiments.paper import available_controllers, paper_scenario, run_paper, write_outputs
from attitude_rl.experiments.simulate import run_closed_loop_batch


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--ensemble", type=int, default=32)
    args = ap.parse_args()
    sc = paper_scenario(args.quick)
    names, missing = available_controllers()
    print(f"controllers: {', '.join(names)}" + (f" (missing: {', '.join(missing)})" if missing else ""))
    evaluate("pd", sc)  # warm-up: compilation caches, imports
    sims, figs = [], []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        results = run_paper(args.quick, ensemble=EnsembleSpec(size=args.ensemble))
        t1 = time.perf_counter()
        with tempfile.TemporaryDirectory() as d:
            write_outputs(results, Path(d), sc, args.quick)
        sims.append(t1 - t0)
        figs.append(time.perf_counter() - t1)
    total = [a + b for a, b in zip(sims, figs, strict=True)]
    med = statistics.median
    print(f"paper ({sc.simulation.duration_s:g} s horizon), median of {args.repeats}: total {med(total):.1f} s = "
          f"simulations {med(sims):.1f} s (2 processes) + figures/report {med(figs):.1f} s")
    batch = [sc, *ensemble_scenarios(sc, EnsembleSpec(size=32))]
    for n in names:
        t0 = time.perf_counter()
        evaluate(n, sc)
        dt = time.perf_counter() - t0
        t0 = time.perf_counter()
        run_closed_loop_batch(batch, make_any_controller(n, batch))
        db = time.perf_counter() - t0
        print(f"  {n:8s} one closed-loop run: {dt:6.2f} s; a batch of {len(batch)}: {db:6.2f} s "
              f"({len(batch) * dt / db:4.1f}x the throughput)")


if __name__ == "__main__":
    main()
