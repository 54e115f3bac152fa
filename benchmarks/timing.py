"""What the benchmark scripts share: the best wall time of repeated calls."""

from __future__ import annotations

import time
from collections.abc import Callable


def best(fn: Callable[[], object], repeat: int = 5) -> float:
    """Best wall time (s) of ``repeat`` calls of ``fn``: the least disturbed by a shared machine."""
    out = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        out = min(out, time.perf_counter() - t)
    return out
