"""Inference latency of one action at batch 1, side by side in one run: SB3 ``predict``, torch eager (the
policy's forward under ``no_grad``), onnxruntime (the exported ONNX model) and the compiled deterministic
forward pass (:class:`attitude_rl.policy.compiled.CompiledPolicy`), for each shipped policy.

    .venv/bin/python benchmarks/bench_inference.py [--policies td3hd,ppo] [--calls 2000] [--repeats 7]

Prints the median over repeats of the mean time per call (microseconds) and the ratios to the compiled pass.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from attitude_rl.agents.export import export_policy
from attitude_rl.agents.trusted import load_trusted_zip
from attitude_rl.machine import cpu_name
from attitude_rl.policy.compiled import CompiledPolicy
from attitude_rl.resources import POLICY_DIR

REPO_POLICIES = Path(__file__).resolve().parents[1] / "policies"


def per_call_us(fn, calls: int, repeats: int) -> float:
    for _ in range(min(calls, 200)):
        fn()
    samples = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        samples.append((time.perf_counter() - t0) / calls * 1e6)
    return float(np.median(samples))


def main() -> None:
    import onnxruntime as ort
    import torch as th

    ap = argparse.ArgumentParser()
    ap.add_argument("--policies", default="td3hd,td3,ppo")
    ap.add_argument("--calls", type=int, default=2000)
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()
    th.set_num_threads(1)
    print(f"CPU: {cpu_name()}; torch {th.__version__} (1 thread), "
          f"onnxruntime {ort.__version__} (1 thread)")
    so = ort.SessionOptions()
    so.intra_op_num_threads = so.inter_op_num_threads = 1
    print(f"{'policy':8} {'SB3 predict':>12} {'torch eager':>12} {'onnxruntime':>12} {'compiled':>10}  (us per action)")
    for algo in args.policies.split(","):
        model = load_trusted_zip(REPO_POLICIES / f"{algo}.zip", algo)  # the repository's own training artefact
        with tempfile.TemporaryDirectory() as d:
            onnx_path = Path(d) / f"{algo}.onnx"
            src = Path(d) / f"{algo}.zip"
            src.write_bytes((REPO_POLICIES / f"{algo}.zip").read_bytes())
            src.with_suffix(".json").write_text((POLICY_DIR / f"{algo}.json").read_text())
            export_policy(src, onnx=onnx_path)
            sess = ort.InferenceSession(str(onnx_path), so, providers=["CPUExecutionProvider"])
        compiled = CompiledPolicy.from_file(POLICY_DIR / f"{algo}.npz")
        rng = np.random.default_rng(0)
        if compiled.arrays.features == "goal_error":
            obs = {"observation": rng.uniform(-1, 1, (1, 7)).astype(np.float32),
                   "achieved_goal": rng.uniform(-0.3, 0.3, (1, 9)).astype(np.float32),
                   "desired_goal": rng.uniform(-0.3, 0.3, (1, 9)).astype(np.float32)}
            feeds = obs
            t_obs = {k: th.as_tensor(v) for k, v in obs.items()}
        else:
            obs = rng.uniform(-1, 1, (1, 6)).astype(np.float32)
            feeds = {"obs": obs}
            t_obs = th.as_tensor(obs)

        def torch_eager(t_obs=t_obs, policy=model.policy):
            with th.no_grad():
                return policy._predict(t_obs, deterministic=True)

        row = {"SB3 predict": per_call_us(lambda m=model, o=obs: m.predict(o, deterministic=True), args.calls,
                                                 args.repeats),
               "torch eager": per_call_us(torch_eager, args.calls, args.repeats),
               "onnxruntime": per_call_us(lambda sess=sess, feeds=feeds: sess.run(None, feeds), args.calls,
                                          args.repeats),
               "compiled": per_call_us(lambda c=compiled, o=obs: c.act(o), args.calls, args.repeats)}
        c = row["compiled"]
        print(f"{algo:8} " + " ".join(f"{v:10.1f} ({v / c:4.1f}x)" if k != "compiled" else f"{v:8.1f}"
                                      for k, v in row.items()))


if __name__ == "__main__":
    main()
