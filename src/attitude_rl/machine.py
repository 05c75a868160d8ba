"""The machine a figure or a training run came from (the brief: quote each figure with its CPU).

Training in torch float32 is not bit-reproducible across CPU kinds (other SIMD kernels), so a run's manifest
records where it ran, next to its library versions; flying a policy is (the deterministic path)."""

from __future__ import annotations

import os
import platform


def _cpuinfo() -> dict[str, str]:
    """The first processor's entries of ``/proc/cpuinfo`` (empty where there is none)."""
    out: dict[str, str] = {}
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if not line.strip():
                    break
                key, _, value = line.partition(":")
                out[key.strip()] = value.strip()
    except OSError:
        pass
    return out


def cpu_name() -> str:
    """The CPU's model name (as ``lscpu`` shows it)."""
    return _cpuinfo().get("model name") or platform.processor() or platform.machine()


def machine_info() -> dict:
    """CPU model name, vendor, family and model numbers, the widest x86 SIMD it has, and the logical CPUs."""
    info = _cpuinfo()
    flags = set(info.get("flags", "").split())
    simd = next((f for f in ("avx512f", "avx2", "avx", "sse2") if f in flags), None)
    return {"cpu": cpu_name(), "vendor": info.get("vendor_id"), "family": info.get("cpu family"),
            "model": info.get("model"), "simd": simd, "fma": "fma" in flags if flags else None,
            "logical_cpus": os.cpu_count(), "arch": platform.machine()}
