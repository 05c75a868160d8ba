"""What a worker process of ``sweep``, ``campaign`` or ``paper`` does first: use one core.

Each of those runs one task per core (Ray tasks of one CPU, or a process pool); a library that starts its own
thread pool per process then oversubscribes the machine. Two do: torch (intra-op threads) and numba (the
batched plant's ``prange`` kernel, ``NUMBA_NUM_THREADS`` = all cores by default). Measured here (2 cores, two
TD3-HD training tasks at once, each with numba's two threads): 230-290 env-steps/s per task, against 1,240 for a
task beside a TD3 task (fewer plant calls per second to contend on).
"""

from __future__ import annotations

import os
import sys


def process_pool(workers: int):
    """A ``ProcessPoolExecutor`` of ``workers`` processes that do not inherit this process's thread pools.

    Forked (workers start at once and share the kernels this process compiled) unless this process has imported
    torch, spawned (fresh interpreters) if it has: forked children of a process that had imported torch trained
    at a third of the speed even after :func:`use_one_core` (measured, ``benchmarks/bench_learn.py``, two TD3-HD
    runs side by side, AMD EPYC 2 cores: 570 env-steps/s each forked after ``import torch``, 620 forked after
    flying the PD's bar, 1,810-1,879 forked from a process without torch or spawned)."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    method = "spawn" if "torch" in sys.modules else "fork"
    return ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context(method))


def use_one_core() -> None:
    """One intra-op thread for torch and one thread for numba's parallel kernels, in this process."""
    os.environ["OMP_NUM_THREADS"] = "1"
    import numba
    import torch

    torch.set_num_threads(1)
    numba.set_num_threads(1)


class RayUnavailable(RuntimeError):
    """Ray could not be started or reached (``--address`` of a cluster that does not answer)."""


def start_ray(address: str | None) -> bool:
    """``ray.init`` for a sweep or a campaign: local Ray (``address`` None) or the cluster at ``address``;
    :class:`RayUnavailable` naming the address when that fails. An address where nothing listens, or where
    something that does not speak gRPC (Ray's protocol) listens, is refused within ``CONNECT_TIMEOUT_S`` (Ray
    itself retries for ever against an HTTP server). Returns whether it started Ray: a caller that did not (a
    program that had connected to Ray already, the test session) leaves it running when done."""
    import ray

    if ray.is_initialized() and address in (None, "auto", "local"):
        return False
    if address not in (None, "auto", "local"):
        _check_reachable(address)
    try:
        ray.init(address=address, include_dashboard=False, log_to_driver=False, ignore_reinit_error=True)
    except (ConnectionError, ValueError, RuntimeError) as exc:
        where = f"the Ray cluster at --address {address}" if address else "local Ray"
        raise RayUnavailable(f"cannot start or reach {where}: {' '.join(str(exc).split())}") from None
    return True


CONNECT_TIMEOUT_S = 10.0


def _check_reachable(address: str) -> None:
    """Open (and close) a TCP connection to ``host:port`` of ``address`` (``ray://`` prefix allowed)."""
    import socket

    hostport = address.removeprefix("ray://")
    host, sep, port = hostport.rpartition(":")
    if not sep or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise RayUnavailable(f"--address {address}: expected HOST:PORT (or ray://HOST:PORT) of a Ray cluster")
    try:
        sock = socket.create_connection((host.strip("[]"), int(port)), timeout=CONNECT_TIMEOUT_S)
    except OSError as exc:
        raise RayUnavailable(f"cannot reach the Ray cluster at --address {address}: {exc.strerror or exc}") from None
    with sock:
        if not _speaks_grpc(sock):
            raise RayUnavailable(f"--address {address}: something listens there, but not a Ray cluster (it does "
                                 "not answer gRPC, Ray's protocol)")


# the HTTP/2 client connection preface and an empty SETTINGS frame (RFC 9113, 3.4 and 6.5)
_H2_PREFACE = b"PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n" + b"\x00\x00\x00\x04\x00\x00\x00\x00\x00"


def _speaks_grpc(sock) -> bool:
    """Whether the peer answers the HTTP/2 preface with a SETTINGS frame, as every gRPC server (Ray's GCS, the Ray
    client server) does at once; an HTTP/1 server answers with text or closes, a silent one times out."""
    try:
        sock.sendall(_H2_PREFACE)
        head = b""
        while len(head) < 9:
            chunk = sock.recv(9 - len(head))
            if not chunk:
                return False
            head += chunk
    except OSError:
        return False
    return head[3] == 0x04  # the frame type of the server's first frame: SETTINGS
