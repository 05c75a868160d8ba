"""What a parallel run's worker processes inherit from the process that starts them."""

import os
import subprocess
import sys


def test_a_process_that_imported_torch_spawns_its_workers_instead_of_forking():
    import torch  # noqa: F401  (forked children of such a process trained at a third of the speed)

    from attitude_rl.experiments.workers import process_pool

    with process_pool(1) as pool:
        assert pool._mp_context.get_start_method() == "spawn"
        assert pool.submit(os.getpid).result() != os.getpid()


def test_a_process_without_torch_forks_its_workers():
    code = ("import sys; from attitude_rl.experiments.workers import process_pool; p = process_pool(1); "
            "print(p._mp_context.get_start_method(), 'torch' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["fork", "False"]
