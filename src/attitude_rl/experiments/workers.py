"""What a worker process of ``sweep``, ``campaign`` or ``paper`` does first: use one core.

Each of those runs one task per core (Ray tasks of one CPU, or a process pool); a library that starts its own
thread pool per process then oversubscribes the machine. Two do: torch (intra-op threads) and numba (the
batched plant's ``prange`` kernel, ``NUMBA_NUM_THREADS`` = all cores by default). Measured here (2 cores, two
TD3-HD training tasks at once, each with numba's two threads): 230-290 env-steps/s per task, against 1,240 for a
task beside a TD3 task (fewer plant calls per second to contend on).
"""

from __future__ import annotations

import os


def use_one_core() -> None:
    """One intra-op thread for torch and one thread for numba's parallel kernels, in this process."""
    os.environ["OMP_NUM_THREADS"] = "1"
    import numba
    import torch

    torch.set_num_threads(1)
    numba.set_num_threads(1)
