"""Shared timing helper of the benchmark scripts (medians of repeats: the machines are shared and noisy)."""

from __future__ import annotations

import statistics
import time


def median_rate(fn, n_items: int, repeats: int) -> float:
    """Median over ``repeats`` runs of ``n_items / seconds`` for one call of ``fn()``."""
    rates = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        rates.append(n_items / (time.perf_counter() - t0))
    return statistics.median(rates)
