"""Timing helpers shared by the benchmarks (run as scripts: `python benchmarks/NAME.py` finds this module)."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import TypeVar

T = TypeVar("T")


def best_of(repeat: int, call: Callable[[], T]) -> tuple[float, T]:
    """The shortest wall time [s] of `repeat` calls of `call`, and what the last call returned."""
    times, result = [], None
    for _ in range(max(1, repeat)):
        began = time.perf_counter()
        result = call()
        times.append(time.perf_counter() - began)
    return min(times), result
