"""Task functions for the cluster tests (importable by the workers, which unpickle them by
reference)."""

import os
import time
from pathlib import Path


def square(x: int) -> int:
    time.sleep(0.02)
    return x * x


def fail_once(marker: str) -> str:
    """Raise on the first call (which leaves ``marker``), succeed on the next: a worker's
    transient failure."""
    path = Path(marker)
    if not path.exists():
        path.write_text(str(os.getpid()))
        raise OSError("a transient failure")
    return "second try"


def always_fail(x: int) -> int:
    raise ValueError(f"bad sample {x}")


def slow(x: int) -> int:
    time.sleep(0.4)
    return x
