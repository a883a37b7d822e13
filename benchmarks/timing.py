"""Best-of timing of Python callables measured side by side (the NumPy benchmarks' clock).

``best_times`` runs every case in rounds that alternate between the cases, so a slow spell of
the machine (it is small and shared) falls on all of them alike, and keeps each case's best
round: the ratios of one call are measured in one run.
"""

from __future__ import annotations

import gc
import math
import time
from collections.abc import Callable, Mapping

__all__ = ["best_times"]


def best_times(cases: Mapping[str, Callable[[], object]], rounds: int = 5,
               round_seconds: float = 0.05) -> dict[str, float]:
    """Seconds per call of each case: the best of ``rounds`` rounds (alternating between the
    cases), each of as many calls as take about ``round_seconds`` s (at least one). Every
    case is called once before, untimed (warm-up and calibration). The garbage collector is
    off while timing, as in ``timeit``."""
    numbers = {}
    for name, fn in cases.items():
        start = time.perf_counter()
        fn()
        elapsed = time.perf_counter() - start
        numbers[name] = max(1, int(round_seconds / max(elapsed, 1e-9)))
    best = {name: math.inf for name in cases}
    enabled = gc.isenabled()
    gc.disable()
    try:
        for _ in range(rounds):
            for name, fn in cases.items():
                number = numbers[name]
                start = time.perf_counter()
                for _ in range(number):
                    fn()
                best[name] = min(best[name], (time.perf_counter() - start) / number)
    finally:
        if enabled:
            gc.enable()
    return best
