"""Wall time of ``attitude-rl evaluate`` on a shipped policy over a 20 s case (start-up dominates: imports, the
policy file, the compiled kernels' cache), for this checkout and, side by side, another source tree (an older
commit checked out with ``git worktree add``): runs alternate between the two, so a slow spell of a shared machine
falls on both. Also says whether torch was imported.

    .venv/bin/python benchmarks/bench_evaluate_start.py [--other ../old/src] [--repeats 7] [--controller td3hd-direct]
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
PROBE = ("import runpy, sys, atexit\n"
         "atexit.register(lambda: print('torch loaded:', 'torch' in sys.modules, file=sys.stderr))\n"
         "sys.argv = ['attitude-rl', *sys.argv[1:]]\n"
         "runpy.run_module('attitude_rl.cli', run_name='__main__')\n")


def once(src: Path, args: list[str], cwd: Path) -> tuple[float, bool]:
    env = {**os.environ, "PYTHONPATH": str(src)}
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", PROBE, *args], cwd=cwd, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if out.returncode != 0:
        raise SystemExit(f"{src}: exit {out.returncode}\n{out.stderr[-2000:]}")
    return wall, "torch loaded: True" in out.stderr


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--other", type=Path, default=None, help="another source tree (its src/) to time beside this one")
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--controller", default="td3hd-direct")
    a = ap.parse_args()
    trees = {"this checkout": ROOT / "src"}
    if a.other is not None:
        trees["other"] = a.other.resolve()
    with tempfile.TemporaryDirectory() as tmp:
        data = yaml.safe_load((ROOT / "scenarios" / "paper.yaml").read_text())
        data["simulation"]["duration_s"] = 20.0
        case = Path(tmp) / "short.yaml"
        case.write_text(yaml.safe_dump(data))
        args = ["evaluate", "--controller", a.controller, "--scenario", str(case)]
        for src in trees.values():  # warm the compiled kernels' caches and the file system
            once(src, args, Path(tmp))
        times: dict[str, list[float]] = {k: [] for k in trees}
        torch: dict[str, bool] = {}
        for _ in range(a.repeats):
            for name, src in trees.items():
                wall, torch[name] = once(src, args, Path(tmp))
                times[name].append(wall)
    print(f"CPU: {platform.processor() or platform.machine()}; attitude-rl evaluate --controller {a.controller}, "
          f"20 s case, median of {a.repeats} (alternating)")
    for name in trees:
        print(f"{name:14s} {statistics.median(times[name]):6.2f} s   torch imported: {torch[name]}")
    if len(trees) == 2:
        ratio = statistics.median(times["other"]) / statistics.median(times["this checkout"])
        print(f"ratio other / this: {ratio:.2f}")


if __name__ == "__main__":
    main()
