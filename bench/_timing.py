"""Timing helper shared by the benchmark scripts (run as ``python bench/bench_*.py``)."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import TypeVar

T = TypeVar("T")


def best_of(fn: Callable[[], T], repeat: int, *, warmup: bool = False) -> tuple[float, T]:
    """Smallest wall time (s) of ``repeat`` calls of ``fn`` and the last call's result.

    ``warmup`` makes one untimed call first (caches, lazy allocations).
    """
    if repeat < 1:
        raise ValueError(f"repeat must be >= 1, got {repeat!r}")
    if warmup:
        fn()
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out
